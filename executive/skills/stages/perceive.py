"""Perceive: survey the workspace from home and label every object standing on its floor."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ...robot.contract import RobotInterface
from ...robot.observation import Observation
from ...robot.site import workspace_bounds
from .. import control
from ..classify import AppearanceClassifier
from ..failures import SkillFailure
from ..perception import Detection, missing_fraction, segment
from ..signals import DISCARD, Signals

SURVEY_TILT_DEG = 34.0
"""Optical axis from vertical for the survey view from home: the whole workspace in view."""
DEPTH_HOLE_FRACTION = 0.2
"""A frame missing depth over more of its centre than this is unusable."""
SKIPPED_RADIUS_M = 0.1
"""Detections this close to an object given up on are that object (perhaps nudged)."""


@dataclass(frozen=True)
class Scene:
    """What a survey found: labelled detections and the frame they came from."""

    detections: tuple[Detection, ...]
    observation: Observation


def survey_posture(tilt_deg: float = SURVEY_TILT_DEG) -> dict[str, float]:
    """Return the arm-up, head-down posture for a view ``tilt_deg`` from vertical."""
    return {**control.LOOK, "head_tilt": -np.deg2rad(90.0 - tilt_deg)}


def look(robot: RobotInterface, classifier: AppearanceClassifier, rng: np.random.Generator,
         ignore: Sequence[np.ndarray] = (), tilt_deg: float = SURVEY_TILT_DEG,
         signals: Signals = DISCARD) -> Scene:
    """Capture a frame and return the labelled objects in it, less those near ``ignore``.
    Notes the frame's missing depth (``central_hole_fraction``, ``invalid_depth_fraction``) and
    the floor (``perception.note_floor``) in ``signals``.

    Raises SkillFailure camera.depth_hole when the frame is missing depth in its centre, and
    perceive.empty when no object is seen.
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
    found = [d for d in found
             if all(np.hypot(*(d.centroid[:2] - p[:2])) > SKIPPED_RADIUS_M for p in ignore)]
    if not found:
        raise SkillFailure("perceive.empty", "no object stands on the workspace floor")
    return Scene(tuple(classifier.label(d, obs.rgb) for d in found), obs)
