"""Plan grasp: the grasp policy's ranked grasps on the chosen object."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from ...robot.observation import Observation
from ..control import GraspPose
from ..failures import SkillFailure
from ..grasping import GraspCandidate, GraspPlanner, NoGrasp
from ..grasping.pca import palm_limit
from ..perception import Detection
from .grasp import FLOOR_GRASP_MAX_HEIGHT_M

LOW_PART_M = FLOOR_GRASP_MAX_HEIGHT_M
"""An object seen lower than this is a low part (a sheet offcut, a wrench lying flat, a
drill-bit case): the jaws take it from the floor and their pads meet only the lowest
millimetres of its sides, which resist little torque about the jaw axis."""
ELONGATED_SHARE = 0.8
"""A footprint whose narrow side is at most this share of its long side has a narrow side."""
ACROSS_NARROW_RAD = np.deg2rad(30.0)
"""Jaws whose axis lies within this of the footprint's narrow direction close across it."""


def narrow_side_first(candidates: Sequence[GraspCandidate], detection: Detection
                      ) -> list[GraspCandidate]:
    """Return ``candidates`` with, for a low, elongated object, those that close across its
    narrow side first, nearest the footprint's middle first, then the rest in the planner's
    order; for any other object, as they are.

    Pads closing across the narrow side near the middle meet the long sides, whose contact
    lines resist the part turning about the jaw axis, close to its centre of mass; pads on the
    short ends, on two corners, or a few centimetres from the middle hold a low part by a few
    millimetres of side, and it swings out on the way to the bin (single-part missions of the
    sheet-metal offcut and the drill-bit case, docs/declutter.md).
    """
    xy = detection.footprint
    if detection.height_m >= LOW_PART_M or len(xy) < 3 or len(candidates) < 2:
        return list(candidates)
    centre = xy.mean(axis=0)
    centred = xy - centre
    axes = np.linalg.svd(centred, full_matrices=False)[2]
    long_side, narrow_side = (float(np.ptp(np.percentile(centred @ a, (2, 98)))) for a in axes)
    if narrow_side > ELONGATED_SHARE * long_side:
        return list(candidates)
    narrow = np.arctan2(axes[1][1], axes[1][0])
    off = [abs((c.pose.theta - narrow + np.pi / 2) % np.pi - np.pi / 2) for c in candidates]
    across = [c for c, a in zip(candidates, off, strict=True) if a <= ACROSS_NARROW_RAD]
    # Rounded to 0.1 mm, so that grasps the planner placed symmetrically about the middle
    # (the PCA planner's alternatives) keep its order.
    across.sort(key=lambda c: round(abs(float((np.array([c.pose.x, c.pose.y]) - centre)
                                              @ axes[0])), 4))
    return across + [c for c, a in zip(candidates, off, strict=True) if a > ACROSS_NARROW_RAD]


def palm_clear(candidates: Sequence[GraspCandidate], detection: Detection
               ) -> list[GraspCandidate]:
    """Return ``candidates``, each grasp raised where needed so that the palm stays clear of
    the object's seen top (``pca.palm_limit``, the PCA planner's own lowest grasp).

    A tall object seen from the close, steep view shows antipodal edges low on its sides:
    Dex-Net MM's grasps on the 177 mm lubricant can came 76-82 mm up, and the palm met its top
    on the way down.
    """
    lowest = palm_limit(detection.height_m)
    return [c if c.pose.z >= lowest else replace(c, pose=replace(c.pose, z=lowest))
            for c in candidates]


def plan_all(planner: GraspPlanner, detection: Detection, obs: Observation,
             exclude: Sequence[GraspPose] = ()) -> list[GraspCandidate]:
    """Return the planner's grasps, best first, each clear of the palm (``palm_clear``), those
    across a low part's narrow side ahead of the rest (``narrow_side_first``). Raises
    SkillFailure plan.no_grasp when it has none."""
    try:
        return narrow_side_first(palm_clear(planner.plan(detection, obs, exclude), detection),
                                 detection)
    except NoGrasp as err:
        raise SkillFailure("plan.no_grasp", str(err)) from None


def plan(planner: GraspPlanner, detection: Detection, obs: Observation,
         exclude: Sequence[GraspPose] = ()) -> GraspCandidate:
    """Return the planner's best grasp. Raises SkillFailure plan.no_grasp when it has none."""
    return plan_all(planner, detection, obs, exclude)[0]
