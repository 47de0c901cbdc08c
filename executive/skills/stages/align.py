"""Align graspable cylinder: stand the cylinder over the grasp, look again from close and
refine the grasp on the close view."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ...robot.contract import RobotInterface
from .. import control
from ..classify import AppearanceClassifier
from ..control import GraspPose
from ..failures import SkillFailure
from ..grasping import GraspCandidate, GraspPlanner
from ..perception import Detection, nearest, top_centre
from ..signals import DISCARD, Signals
from ..tracking import TrackBook
from .perceive import CLOSE_TILT_DEG, look
from .plan import plan

RELOCATE_TOLERANCE_M = 0.06
"""The close view must find the object this near where the survey saw it."""
AMBIGUOUS_RATIO = 0.5
"""A pooled posterior whose runner-up class has at least this fraction of the winner's
probability decides nothing: the robot looks again rather than guess a bin."""


DECIDE_AFTER_VIEWS = 4
"""A track with this many class views takes its pooled winner, however close the runner-up:
more views of the same kind will not settle it, and a guess beats leaving the object."""


def ambiguous(posterior: np.ndarray | None) -> bool:
    """Return True when the pooled class probabilities have no clear winner (None: False)."""
    if posterior is None or len(posterior) < 2:
        return False
    first, second = np.sort(posterior)[::-1][:2]
    return bool(second >= AMBIGUOUS_RATIO * first)


def align(robot: RobotInterface, candidate: GraspCandidate, detection: Detection,
          planner: GraspPlanner, classifier: AppearanceClassifier, rng: np.random.Generator,
          exclude: Sequence[GraspPose] = (), check_class: bool = True,
          signals: Signals = DISCARD, tracks: TrackBook | None = None
          ) -> tuple[GraspCandidate, Detection]:
    """Stand the graspable cylinder over the grasp, look again from close and refine it.

    Returns the refined grasp and the close-up detection. With ``tracks`` and a tracked
    ``detection``, the close view's class probabilities are pooled with the earlier views'
    (``TrackBook.relabel``) and the close-up detection carries the pooled class. Raises
    SkillFailure control.base_error when the object is not near where it should be after the
    move, perceive.misclassify (if ``check_class``) when the pooled class is ambiguous
    (``ambiguous``) with fewer than DECIDE_AFTER_VIEWS views of the object or, untracked,
    when the close view disagrees with the first class, and
    control.ik_fail when the grasp height is outside the arm lift's range. Notes the close
    view's floor and depth (``look``), ``close_offset_mm`` (where the close view sees the
    object's top against where the survey saw it, ``perception.top_centre``, base frame), and
    the refined grasp's ``quality`` and ``planned_height_mm``.
    """
    robot.move_joints(control.LOOK)
    control.align_cylinder(robot, candidate.pose.position[:2])
    scene = look(robot, classifier, rng, tilt_deg=CLOSE_TILT_DEG, signals=signals,
                 around=candidate.pose.position[:2])
    close = nearest(list(scene.detections), candidate.pose.position[:2])
    seen = top_centre(close) - top_centre(detection)
    c, s = np.cos(robot.base_pose()[2]), np.sin(robot.base_pose()[2])
    signals.note("close_offset_mm", 1e3 * np.array([c * seen[0] + s * seen[1],
                                                    -s * seen[0] + c * seen[1]]), 2)
    offset = float(np.hypot(*seen))
    if offset > RELOCATE_TOLERANCE_M:
        raise SkillFailure("control.base_error", f"after the base move the object is "
                           f"{offset * 1e3:.0f} mm from where it was seen")
    if check_class and tracks is not None and detection.track is not None:
        fused = tracks.relabel(detection.track, close)
        track = tracks.get(detection.track)
        if ambiguous(track.posterior()) and len(track.weights) < DECIDE_AFTER_VIEWS:
            raise SkillFailure("perceive.misclassify", f"close view says {close.label} "
                               f"({close.confidence:.0%}), first view said {detection.label}; "
                               f"pooled, {fused.label} is no clear winner")
        close = fused
    elif check_class and close.label != detection.label:
        raise SkillFailure("perceive.misclassify", f"close view says {close.label} "
                           f"({close.confidence:.0%}), first view said {detection.label}")
    refined = plan(planner, close, scene.observation, exclude)
    signals.note("quality", refined.quality)
    signals.note("planned_height_mm", 1e3 * refined.pose.z, 2)
    lift = control.cylinder_lift(robot, refined.pose.z)
    if not 0.0 <= lift <= 0.69:
        raise SkillFailure("control.ik_fail", f"grasp height {refined.pose.z * 1e3:.0f} mm "
                           f"needs arm lift {lift:.3f} m, outside [0, 0.69]")
    control.align_cylinder(robot, refined.pose.position[:2])
    return refined, close
