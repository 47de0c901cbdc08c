"""The cross-entropy grasping policy: sample, score with the GQ-CNN, refit on the best, repeat.

Seeds come from the antipodal sampler; each iteration keeps the top fraction (the elites) and
draws new grasps from a Gaussian mixture over them, one component per elite with a shared
diagonal covariance (the elites' spread, shrunk and kept local), in the sampler's own parameter
space. Every set of grasps is cropped and scored in one batch. The answer is the best grasp
scored in any iteration, with the runners-up that are not near-duplicates of a better one.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..control import GraspPose
from .depth_frame import DepthFrame, decode, encode, image_grasps
from .gqcnn import GQCNN, crops
from .sampler import AntipodalSampler

MIN_SPREAD = np.array([0.002, 0.002, 0.002, 0.002, 0.002])
"""Smallest refit spread per parameter (world: metres; image spaces scale below)."""
MAX_SPREAD = np.array([0.006, 0.006, 0.005, 0.006, 0.006])
"""Largest: elites on different objects spread widely, but each component stays local (the
angle terms: about 10 degrees)."""
DUPLICATE_RADIUS = 0.01


@dataclass(frozen=True)
class CemSettings:
    """Dex-Net 4.0's policy settings: 128 seeds, 64 samples, 3 refits on the top 25 %."""

    seeds: int = 128
    samples: int = 64
    iterations: int = 3
    elite_fraction: float = 0.25
    shrink: float = 0.3


@dataclass
class CemResult:
    """Grasps best first with their qualities, and the mean elite quality per iteration (the
    seeds' first)."""

    grasps: list[GraspPose]
    quality: np.ndarray
    elite_history: list[float] = field(default_factory=list)


class CrossEntropyPolicy:
    """Cross-entropy search over one sampler's grasps, scored by one GQ-CNN."""

    def __init__(self, sampler: AntipodalSampler, network: GQCNN,
                 settings: CemSettings = CemSettings()) -> None:
        self.sampler = sampler
        self.network = network
        self.settings = settings

    def score(self, frame: DepthFrame, grasps: list[GraspPose],
              region: np.ndarray | None = None) -> np.ndarray:
        """Return the GQ-CNN quality of each grasp (N,); grasps whose centre falls outside the
        image (or ``region``) score 0."""
        if not grasps:
            return np.zeros(0)
        image = image_grasps(frame, grasps)
        k = frame.intrinsics
        u, v = np.round(image[:, 0]).astype(int), np.round(image[:, 1]).astype(int)
        inside = (u >= 0) & (u < k.width) & (v >= 0) & (v < k.height) & (image[:, 3] > 0)
        if region is not None:
            inside[inside] &= region[v[inside], u[inside]]
        quality = np.zeros(len(grasps))
        if inside.any():
            quality[inside] = self.network.quality(crops(frame.depth_m, image[inside]),
                                                   image[inside, 3])
        return quality

    def plan(self, frame: DepthFrame, rng: np.random.Generator,
             region: np.ndarray | None = None, outline: np.ndarray | None = None) -> CemResult:
        """Return the grasps found, best first. An empty result means the sampler found no
        antipodal pair in ``region`` (nor on ``outline``, an object mask, when given)."""
        s = self.settings
        grasps = self.sampler.sample(frame, s.seeds, rng, region, outline)
        if not grasps:
            return CemResult([], np.zeros(0))
        space = self.sampler.space
        quality = self.score(frame, grasps, region)
        seen_grasps, seen_quality = list(grasps), [quality]
        history = []
        scale = self._scale(frame, space)
        min_spread, max_spread = MIN_SPREAD * scale, MAX_SPREAD * scale
        for _ in range(s.iterations):
            elite = self._elite(quality)
            history.append(float(quality[elite].mean()))
            vectors = encode(frame, [grasps[i] for i in elite], space)
            spread = np.clip(vectors.std(axis=0) * s.shrink, min_spread, max_spread)
            parents = vectors[rng.integers(len(vectors), size=s.samples)]
            grasps = self.sampler.constrain(
                frame, decode(frame, parents + rng.normal(0.0, 1.0, parents.shape) * spread,
                              space))
            quality = self.score(frame, grasps, region)
            seen_grasps += grasps
            seen_quality.append(quality)
        history.append(float(quality[self._elite(quality)].mean()))
        return self._ranked(seen_grasps, np.concatenate(seen_quality), history)

    def _elite(self, quality: np.ndarray) -> np.ndarray:
        """Return the indices of the top ``elite_fraction`` of grasps (at least two)."""
        count = max(2, int(np.ceil(self.settings.elite_fraction * len(quality))))
        return np.argsort(-quality)[:count]

    @staticmethod
    def _scale(frame: DepthFrame, space: str) -> np.ndarray:
        if space == "world":
            return np.ones(5)
        fx = frame.intrinsics.fx
        return np.array([fx, fx, 1.0, fx, fx])

    @staticmethod
    def _ranked(grasps: list[GraspPose], quality: np.ndarray, history: list[float]) -> CemResult:
        """Return the grasps best first, each at least DUPLICATE_RADIUS from a better one or
        turned from it by more than 15 degrees."""
        kept: list[int] = []
        for i in np.argsort(-quality, kind="stable"):
            g = grasps[i]
            if all(np.hypot(g.x - grasps[j].x, g.y - grasps[j].y) > DUPLICATE_RADIUS
                   or abs((g.theta - grasps[j].theta + np.pi / 2) % np.pi - np.pi / 2)
                   > np.deg2rad(15.0) for j in kept):
                kept.append(int(i))
            if len(kept) >= 10:
                break
        return CemResult([grasps[i] for i in kept], quality[kept], history)
