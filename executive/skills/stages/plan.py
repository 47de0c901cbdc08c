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
from .grasp import FLOOR_GRASP_MAX_HEIGHT_M, FLOOR_GRASP_TCP_M

LOW_PART_M = FLOOR_GRASP_MAX_HEIGHT_M
"""An object seen lower than this is a low part (a sheet offcut, a wrench lying flat, a
drill-bit case): the jaws take it from the floor and their pads meet only the lowest
millimetres of its sides, which resist little torque about the jaw axis."""
ELONGATED_SHARE = 0.8
"""A footprint whose narrow side is at most this share of its long side has a narrow side."""
ACROSS_NARROW_RAD = np.deg2rad(30.0)
"""Jaws whose axis lies within this of the footprint's narrow direction close across it."""
MIDDLE_SHARE = 0.2
"""A grasp centred within this share of a compact low part's narrow side from its footprint's
middle goes through the middle: on a 54 mm gear, 11 mm, where the rim's contact normals lean
24 degrees from the jaw line, the friction cone of a 0.45 contact."""


def low_part_order(candidates: Sequence[GraspCandidate], detection: Detection
                   ) -> list[GraspCandidate]:
    """Return ``candidates`` reordered for a low part: for an elongated one, those that close
    across its narrow side first, nearest the footprint's middle first, then the rest in the
    planner's order (``_across_narrow_side_first``); for a compact one (a gear, a round or
    square plate), those centred on the footprint's middle first (``_through_middle_first``).
    Any other object's grasps come as they are.

    Taken from the floor, a low part is held by the lowest millimetres of its sides, which
    resist little torque about the jaw axis. Pads closing across the narrow side near the
    middle meet the long sides close to the centre of mass; pads on the short ends, on two
    corners, or a few centimetres from the middle hold it by a few millimetres of side, and
    it swings out on the way to the bin (single-part missions of the sheet-metal offcut and
    the drill-bit case, docs/declutter.md). On a round part a jaw line off its middle meets
    the rim on a chord, where the contact normals lean out of the jaws' line.
    """
    xy = detection.footprint
    if detection.height_m >= LOW_PART_M or len(xy) < 3 or len(candidates) < 2:
        return list(candidates)
    centre = xy.mean(axis=0)
    centred = xy - centre
    axes = np.linalg.svd(centred, full_matrices=False)[2]
    long_side, narrow_side = (float(np.ptp(np.percentile(centred @ a, (2, 98)))) for a in axes)
    if narrow_side > ELONGATED_SHARE * long_side:
        return _through_middle_first(candidates, centre, MIDDLE_SHARE * narrow_side)
    return _across_narrow_side_first(candidates, centre, axes)


def _across_narrow_side_first(candidates: Sequence[GraspCandidate], centre: np.ndarray,
                              axes: np.ndarray) -> list[GraspCandidate]:
    """Return the grasps whose jaws close within ACROSS_NARROW_RAD of the narrow direction
    (``axes[1]``), nearest ``centre`` along the long one first, then the rest as they came."""
    narrow = np.arctan2(axes[1][1], axes[1][0])
    off = [abs((c.pose.theta - narrow + np.pi / 2) % np.pi - np.pi / 2) for c in candidates]
    across = [c for c, a in zip(candidates, off, strict=True) if a <= ACROSS_NARROW_RAD]
    # Rounded to 0.1 mm, so that grasps the planner placed symmetrically about the middle
    # (the PCA planner's alternatives) keep its order.
    across.sort(key=lambda c: round(abs(float((c.pose.position[:2] - centre) @ axes[0])), 4))
    return across + [c for c, a in zip(candidates, off, strict=True) if a > ACROSS_NARROW_RAD]


def _through_middle_first(candidates: Sequence[GraspCandidate], centre: np.ndarray,
                          radius_m: float) -> list[GraspCandidate]:
    """Return the grasps centred within ``radius_m`` of ``centre`` first, as they came, then
    the rest nearest ``centre`` first."""
    def off_middle(c: GraspCandidate) -> float:
        distance = float(np.linalg.norm(c.pose.position[:2] - centre))
        return 0.0 if distance <= radius_m else round(distance, 4)
    return sorted(candidates, key=off_middle)


def palm_clear(candidates: Sequence[GraspCandidate], detection: Detection
               ) -> list[GraspCandidate]:
    """Return ``candidates``, each grasp raised where needed so that the palm stays clear of
    the object's seen top (``pca.palm_limit``, the PCA planner's own lowest grasp).

    A tall object seen from the close, steep view shows antipodal edges low on its sides:
    Dex-Net MM's grasps on the 177 mm lubricant can came 76-82 mm up, and the palm met its top
    on the way down.
    """
    return _raised_to(candidates, palm_limit(detection.height_m))


def tips_clear(candidates: Sequence[GraspCandidate], detection: Detection
               ) -> list[GraspCandidate]:
    """Return ``candidates``, on an object too tall to be taken from the floor, each grasp
    raised to at least FLOOR_GRASP_TCP_M, so that the tips stay above the floor by more than
    the arm lift's error; on a lower object, as they are (those grasps are taken from the
    floor, ``grasp.takes_from_floor``).

    Planned at the planners' lowest (11 mm, the tips 6 mm up), a grasp on a screwdriver's hex
    handle (26-28 mm high) put the tips on the floor whenever the lift settled 6 mm or more
    low, and the jaws, pressed on the floor, stayed open.
    """
    if detection.height_m < FLOOR_GRASP_MAX_HEIGHT_M:
        return list(candidates)
    return _raised_to(candidates, FLOOR_GRASP_TCP_M)


def _raised_to(candidates: Sequence[GraspCandidate], lowest_m: float) -> list[GraspCandidate]:
    """Return ``candidates``, any grasp below ``lowest_m`` raised to it, its place and angle
    kept."""
    return [c if c.pose.z >= lowest_m else replace(c, pose=replace(c.pose, z=lowest_m))
            for c in candidates]


def plan_all(planner: GraspPlanner, detection: Detection, obs: Observation,
             exclude: Sequence[GraspPose] = ()) -> list[GraspCandidate]:
    """Return the planner's grasps, best first, each with the palm clear of the object's top
    (``palm_clear``) and the tips clear of the floor (``tips_clear``), a low part's in the
    order that holds it (``low_part_order``). Raises
    SkillFailure plan.no_grasp when it has none."""
    try:
        ranked = planner.plan(detection, obs, exclude)
    except NoGrasp as err:
        raise SkillFailure("plan.no_grasp", str(err)) from None
    return low_part_order(tips_clear(palm_clear(ranked, detection), detection), detection)


def plan(planner: GraspPlanner, detection: Detection, obs: Observation,
         exclude: Sequence[GraspPose] = ()) -> GraspCandidate:
    """Return the planner's best grasp. Raises SkillFailure plan.no_grasp when it has none."""
    return plan_all(planner, detection, obs, exclude)[0]
