"""The PCA grasp planner of Dex-Net MM's baseline: grasp at the centroid, jaws closing across
the footprint's principal axis, at half the object's height (higher on a tall object, so the
palm clears its top).

Alternatives, for re-planning after a failure, slide the grasp along the principal axis and,
where the object is narrow enough, turn the jaws to close along it instead.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ...robot.hsr import MAX_THROW_M, TCP_FROM_PALM_M
from ...robot.observation import Observation
from ..control import GraspPose
from ..perception import Detection
from .planner import MIN_TCP_HEIGHT_M, GraspCandidate, NoGrasp, filter_excluded, opening_for

PALM_CLEARANCE_M = 0.015
"""The grasp point goes down to half the object's height, but no lower than keeps the palm (85 mm
above it) this far above the object's top: on a 177 mm can half height put the palm on it."""


def palm_limit(top_m: float) -> float:
    """Return the lowest grasp point that keeps the palm PALM_CLEARANCE_M above an object's
    top ``top_m`` (world height)."""
    return top_m - TCP_FROM_PALM_M + PALM_CLEARANCE_M


def _span(centred: np.ndarray, axis: np.ndarray) -> float:
    """Return the object's extent along ``axis``, robust to the few flying pixels that depth
    noise leaves at an object's edge."""
    lo, hi = np.percentile(centred @ axis, (1.0, 99.0))
    return float(hi - lo)


class PcaPlanner:
    """Centroid grasps orthogonal to the principal axis of the object's footprint."""

    name = "pca"

    def plan(self, detection: Detection, obs: Observation,
             exclude: Sequence[GraspPose] = ()) -> list[GraspCandidate]:
        """Return the centroid grasp first, then its alternatives. Raises NoGrasp when the
        object is wider than the jaws' throw along every candidate axis, or all repeat
        excluded grasps."""
        xy = detection.footprint
        if len(xy) < 3:
            raise NoGrasp("too few points on the object to find its axis")
        centre = xy.mean(axis=0)
        axes = np.linalg.svd(xy - centre, full_matrices=False)[2]
        along, across = axes[0], axes[1]
        length, width = _span(xy - centre, along), _span(xy - centre, across)
        z = max(0.5 * detection.height_m, palm_limit(detection.height_m), MIN_TCP_HEIGHT_M)
        theta_across = float(np.arctan2(across[1], across[0]))
        candidates = []
        for shift, quality in ((0.0, 1.0), (0.2, 0.8), (-0.2, 0.8), (0.35, 0.6), (-0.35, 0.6)):
            point = centre + shift * length * along
            candidates.append((point, theta_across, width, quality))
        candidates.append((centre, theta_across + np.pi / 2, length, 0.5))
        ranked = [GraspCandidate(GraspPose(float(p[0]), float(p[1]), z, float(t)),
                                 opening_for(span), q, self.name)
                  for p, t, span, q in candidates if span < MAX_THROW_M - 0.01]
        if not ranked:
            raise NoGrasp(f"object {width * 1e3:.0f} x {length * 1e3:.0f} mm is wider than "
                          f"the {MAX_THROW_M * 1e3:.0f} mm throw")
        return filter_excluded(ranked, exclude)
