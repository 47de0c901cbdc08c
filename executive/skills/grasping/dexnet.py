"""Dex-Net planners: the cross-entropy policy over a sampler and a trained GQ-CNN.

``dexnet_mm`` samples with the world-frame height offset and a 3 mm edge threshold, and scores
with a network trained on tilted cameras and perturbed labels; ``dexnet4`` is the Dex-Net 4.0
baseline: the camera-ray depth offset, a 5 mm threshold, a network trained on a vertical camera
with exact labels.

The networks were trained on labels with the jaws open fully (135 mm), the most cautious
opening; planners open them only as far as the object needs about the grasp (as the PCA planner
does), which never collides where the full opening would not.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ...robot.hsr import MAX_THROW_M
from ...robot.observation import Observation
from ..control import GraspPose
from ..perception import Detection
from .cem import CemSettings, CrossEntropyPolicy
from .depth_frame import DepthFrame, fill_holes, sampling_region
from .gqcnn import TrainedGQCNN
from .planner import GraspCandidate, NoGrasp, filter_excluded, opening_for
from .sampler import AntipodalSampler

JAW_HALF_WIDTH_M = 0.0125
"""Half a finger's width: object points this close to the jaw axis are between the pads."""
MIN_OPENING_M = 0.06
"""Never open less: the grasp lands a few millimetres off, and a thin part of an object seen
from above can look thinner than it is."""


def opening_about(grasp: GraspPose, points: np.ndarray) -> float:
    """Return how wide to open the jaws for ``grasp`` on an object of world ``points`` (N, 3):
    twice the farthest point from the grasp centre along the jaw axis, among the points
    between the pads, plus the margin ``opening_for`` adds, and at least MIN_OPENING_M; the
    full throw when no point is between the pads."""
    axis = np.array([np.cos(grasp.theta), np.sin(grasp.theta)])
    offset = points[:, :2] - (grasp.x, grasp.y)
    between = np.abs(offset @ (-axis[1], axis[0])) < JAW_HALF_WIDTH_M
    if not between.any():
        return MAX_THROW_M
    return max(opening_for(2.0 * float(np.abs(offset[between] @ axis).max())), MIN_OPENING_M)


class DexNetPlanner:
    """A Dex-Net policy behind the GraspPlanner interface."""

    def __init__(self, name: str, sampler: AntipodalSampler, model: Path,
                 settings: CemSettings | None = None, seed: int = 0) -> None:
        """Plan as policy ``name``: grasps from ``sampler`` scored by the GQ-CNN in ``model``
        (``policies.PolicySpec.planner`` builds one). Raises ModelFileError for weights that
        cannot be read."""
        self.name = name
        self.trained = TrainedGQCNN.load(model)
        self.policy = CrossEntropyPolicy(sampler, self.trained.network,
                                         settings or CemSettings())
        self._rng = np.random.default_rng(seed)

    def plan_frame(self, frame: DepthFrame, region: np.ndarray | None = None,
                   exclude: Sequence[GraspPose] = (),
                   object_points: np.ndarray | None = None,
                   outline: np.ndarray | None = None) -> list[GraspCandidate]:
        """Return the grasps on a depth frame (inside ``region`` if given), best first, each
        opening as far as ``object_points`` (world, N x 3) need, or fully without them.
        ``outline``, an object's mask, gives edges where the depth has none (a flat object).
        Raises NoGrasp when there is no antipodal pair, or all repeat excluded grasps."""
        result = self.policy.plan(frame, self._rng, region, outline)
        if not result.grasps:
            raise NoGrasp("no antipodal pair of edges on the object")
        ranked = [GraspCandidate(g, MAX_THROW_M if object_points is None
                                 else opening_about(g, object_points), float(q), self.name)
                  for g, q in zip(result.grasps, result.quality, strict=True)]
        return filter_excluded(ranked, exclude)

    def plan(self, detection: Detection, obs: Observation,
             exclude: Sequence[GraspPose] = ()) -> list[GraspCandidate]:
        """Return the grasps on a detected object, best first. Raises NoGrasp when there is
        none."""
        frame = DepthFrame(fill_holes(obs.depth_m), obs.intrinsics, obs.T_world_camera)
        return self.plan_frame(frame, sampling_region(detection.mask), exclude,
                               detection.points, detection.mask)
