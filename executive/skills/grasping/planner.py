"""The grasp-planner interface and what every planner shares."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ...robot.hsr import MAX_THROW_M
from ...robot.observation import Observation
from ..control import GraspPose
from ..perception import Detection

MIN_TCP_HEIGHT_M = 0.011
"""The grasp point stays this high so the finger tips (5 mm below it) clear the floor."""
EXCLUSION_RADIUS_M = 0.01
EXCLUSION_ANGLE_RAD = np.deg2rad(15.0)


@dataclass(frozen=True)
class GraspCandidate:
    """A planned top-down grasp: where, how wide to open, and the planner's quality in [0, 1]."""

    pose: GraspPose
    width_m: float
    quality: float
    planner: str

    def as_dict(self) -> dict:
        """Return the candidate as plain numbers, for logs and reports."""
        p = self.pose
        return {"x": p.x, "y": p.y, "z": p.z, "theta": p.theta, "width_m": self.width_m,
                "quality": self.quality, "planner": self.planner}


class NoGrasp(Exception):
    """A planner found no grasp; the message says why."""


class GraspPlanner(Protocol):
    """Anything that ranks grasps on a detected object."""

    name: str

    def plan(self, detection: Detection, obs: Observation,
             exclude: Sequence[GraspPose] = ()) -> list[GraspCandidate]:
        """Return candidates best first, none closer to an excluded grasp than the exclusion
        radius and angle. Raises NoGrasp when there is none."""
        ...


def is_excluded(pose: GraspPose, exclude: Sequence[GraspPose]) -> bool:
    """Return True when ``pose`` repeats an excluded grasp (same place, same jaw axis)."""
    for other in exclude:
        d_angle = abs((pose.theta - other.theta + np.pi / 2) % np.pi - np.pi / 2)
        near = np.hypot(pose.x - other.x, pose.y - other.y) < EXCLUSION_RADIUS_M
        if near and d_angle < EXCLUSION_ANGLE_RAD:
            return True
    return False


def filter_excluded(candidates: list[GraspCandidate],
                    exclude: Sequence[GraspPose]) -> list[GraspCandidate]:
    """Return ``candidates`` without those that repeat an excluded grasp. Raises NoGrasp when
    none is left."""
    kept = [c for c in candidates if not is_excluded(c.pose, exclude)]
    if not kept:
        raise NoGrasp(f"all {len(candidates)} candidates repeat grasps that already failed")
    return kept


def opening_for(span_m: float) -> float:
    """Return how wide to open the jaws for an object ``span_m`` across."""
    return float(min(span_m + 0.03, MAX_THROW_M))

