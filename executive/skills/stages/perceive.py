"""Perceive: survey the workspace from home and label every object standing on its floor."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from ...geometry import apply
from ...robot.camera import project
from ...robot.contract import RobotInterface
from ...robot.observation import Observation
from ...robot.site import workspace_bounds
from .. import control
from ..classify import AppearanceClassifier
from ..failures import SkillFailure
from ..perception import ROBOT_CLEARANCE_M, Detection, missing_fraction, segment
from ..signals import DISCARD, Signals

SURVEY_TILT_DEG = 34.0
"""Optical axis from vertical for the survey view from home: the whole workspace in view."""
DEPTH_HOLE_FRACTION = 0.2
"""A frame missing depth over more of its centre than this is unusable."""
SKIPPED_RADIUS_M = 0.1
"""Without tracks, detections this close to an object given up on are that object."""
CLOSE_TILT_DEG = 14.0
"""Optical axis from vertical for a close view down past the graspable cylinder."""
SWEEP_POSES = ((0.0, -0.95, 1.0, -0.95, np.pi / 2), (0.0, 0.95, 1.0, 0.95, -np.pi / 2))
"""The final sweep's viewpoints, as (waypoint x, y, then pose x, y, yaw): beside the workspace,
0.35 m out from its edge, facing across it, reached around its near edge so the base drives
over no part of it."""
IN_VIEW_MARGIN_PX = 12
"""A point this near the image's edge may show only part of an object: not counted as seen."""


@dataclass(frozen=True)
class Scene:
    """What a survey found: labelled detections and the frame they came from."""

    detections: tuple[Detection, ...]
    observation: Observation


def survey_posture(tilt_deg: float = SURVEY_TILT_DEG) -> dict[str, float]:
    """Return the arm-up, head-down posture for a view ``tilt_deg`` from vertical."""
    return {**control.LOOK, "head_tilt": -np.deg2rad(90.0 - tilt_deg)}


def survey(robot: RobotInterface, classifier: AppearanceClassifier, rng: np.random.Generator,
           tilt_deg: float = SURVEY_TILT_DEG, signals: Signals = DISCARD) -> Scene:
    """Capture a frame from the posture ``tilt_deg`` from vertical and return every labelled
    object in it (perhaps none). Notes the frame's missing depth (``central_hole_fraction``,
    ``invalid_depth_fraction``) and the floor (``perception.note_floor``) in ``signals``.

    Raises SkillFailure camera.depth_hole when the frame is missing depth in its centre.
    """
    robot.move_joints(survey_posture(tilt_deg))
    obs = robot.capture()
    hole = missing_fraction(obs)
    signals.note("central_hole_fraction", hole)
    signals.note("invalid_depth_fraction", float(np.mean(obs.depth_m <= 0)))
    if hole > DEPTH_HOLE_FRACTION:
        raise SkillFailure("camera.depth_hole",
                           f"{hole:.0%} of the central image has no depth")
    found = segment(obs, workspace_bounds(), robot.base_pose()[:2], rng, signals)
    return Scene(tuple(classifier.label(d, obs.rgb) for d in found), obs)


def look(robot: RobotInterface, classifier: AppearanceClassifier, rng: np.random.Generator,
         ignore: Sequence[np.ndarray] = (), tilt_deg: float = SURVEY_TILT_DEG,
         signals: Signals = DISCARD) -> Scene:
    """Return the labelled objects of a ``survey``, less those near ``ignore``.

    Raises SkillFailure camera.depth_hole when the frame is missing depth in its centre, and
    perceive.empty when no object is seen.
    """
    scene = survey(robot, classifier, rng, tilt_deg, signals)
    found = [d for d in scene.detections
             if all(np.hypot(*(d.centroid[:2] - p[:2])) > SKIPPED_RADIUS_M for p in ignore)]
    if not found:
        raise SkillFailure("perceive.empty", "no object stands on the workspace floor")
    return Scene(tuple(found), scene.observation)


def look_closer(robot: RobotInterface, classifier: AppearanceClassifier,
                rng: np.random.Generator, xy: np.ndarray, signals: Signals = DISCARD) -> Scene:
    """Stand the graspable cylinder over ``xy`` and look down at it from close: a second
    viewpoint on a place the survey should have seen something at. Returns the labelled
    objects in view (perhaps none); raises SkillFailure camera.depth_hole as ``survey``."""
    robot.move_joints(control.LOOK)
    control.align_cylinder(robot, np.asarray(xy, dtype=float)[:2])
    return survey(robot, classifier, rng, CLOSE_TILT_DEG, signals)


def sweep_views(robot: RobotInterface) -> Iterator[None]:
    """Drive the base to each viewpoint of SWEEP_POSES in turn, yielding at each: the
    workspace seen across, from its sides, nearer than from home. Raises MotionTimeout."""
    for wx, wy, x, y, yaw in SWEEP_POSES:
        robot.move_joints(control.LOOK)
        control.go_to(robot, np.array([wx, wy, 0.0]))
        control.go_to(robot, np.array([x, y, yaw]))
        robot.localise()  # two metres from the last fix: see the objects where they are
        yield
        control.go_to(robot, np.array([wx, wy, 0.0]))


def in_view(obs: Observation, base_xy: np.ndarray) -> Callable[[np.ndarray], bool]:
    """Return a test of whether a world point lies where ``obs`` could show an object: in
    the image (with a margin), in front of the camera, on the workspace and outside the
    robot's own footprint."""
    camera_from_world = np.linalg.inv(obs.T_world_camera)
    (x0, x1), (y0, y1) = workspace_bounds()
    h, w = obs.depth_m.shape

    def visible(p: np.ndarray) -> bool:
        if not (x0 < p[0] < x1 and y0 < p[1] < y1):
            return False
        if np.hypot(p[0] - base_xy[0], p[1] - base_xy[1]) < ROBOT_CLEARANCE_M + 0.05:
            return False
        pc = apply(camera_from_world, np.asarray(p, dtype=float)[None])[0]
        if pc[2] <= 0.05:
            return False
        u, v = project(pc[None], obs.intrinsics)[0]
        return IN_VIEW_MARGIN_PX <= u < w - IN_VIEW_MARGIN_PX and \
            IN_VIEW_MARGIN_PX <= v < h - IN_VIEW_MARGIN_PX

    return visible
