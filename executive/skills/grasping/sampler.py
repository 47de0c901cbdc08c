"""Antipodal grasp sampling on a depth image, with the two ways of lowering a grasp.

Edge pixels are where the depth gradient exceeds a threshold (3 mm a pixel for Dex-Net MM,
5 mm for Dex-Net 4.0); the gradient's direction is the edge's outward normal in the image. Two
edge pixels form an antipodal pair when the line between them lies inside both friction cones
and their 3D distance fits the jaws. The pair's centre is the reference pose above the object,
and each sampler lowers it its own way:

- ``HeightOffsetSampler`` (Dex-Net MM): down by U[15, 25] mm in the world frame;
- ``DepthOffsetSampler`` (Dex-Net 4.0): along the camera ray by U[5, 40] mm, which on a tilted
  camera also pushes the grasp away from the camera and lowers it less than it says.

Every grasp is a world-frame top-down ``GraspPose``; ``depth_frame`` holds the frame, its edges
and the image-frame view of a grasp that the GQ-CNN scores.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from ...robot.hsr import MAX_THROW_M
from ..control import GraspPose
from .depth_frame import DepthFrame, Edges, find_edges, local_top, outline_edges
from .planner import MIN_TCP_HEIGHT_M

FRICTION_COEFFICIENT = 0.5
"""The friction cone the sampler assumes (half-angle atan 0.5 = 26.6 deg)."""
MIN_PAIR_WIDTH_M = 0.004
MAX_PAIR_WIDTH_M = MAX_THROW_M - 0.02
MAX_EDGE_PIXELS = 1000
"""Edge pixels drawn per image before pairing (pairing is quadratic in them)."""


def antipodal_pairs(frame: DepthFrame, edges: Edges, rng: np.random.Generator,
                    friction: float = FRICTION_COEFFICIENT) -> tuple[np.ndarray, np.ndarray]:
    """Return the antipodal pairs among the edges as (first, second) index arrays.

    A pair qualifies when the line between them lies inside both friction cones in the image
    and the 3D distance between the contacts is within the jaws' range.
    """
    count = len(edges.pixels)
    if count > MAX_EDGE_PIXELS:
        keep = rng.choice(count, MAX_EDGE_PIXELS, replace=False)
        pick = np.sort(keep)
    else:
        pick = np.arange(count)
    px, normals = edges.pixels[pick], edges.normals[pick]
    points = frame.world_points(px, edges.depth_m[pick])
    dx = px[None, :, 0] - px[:, None, 0]
    dy = px[None, :, 1] - px[:, None, 1]
    length = np.sqrt(dx * dx + dy * dy)
    with np.errstate(invalid="ignore", divide="ignore"):
        ux, uy = dx / length, dy / length
    cos_cone = 1.0 / np.sqrt(1.0 + friction**2)
    # Outward normals: the first contact's points away from the second, and the reverse.
    ok = (normals[:, None, 0] * ux + normals[:, None, 1] * uy) <= -cos_cone
    ok &= (normals[None, :, 0] * ux + normals[None, :, 1] * uy) >= cos_cone
    ok &= length > 2.0
    first, second = np.nonzero(np.triu(ok))  # ok is symmetric: each pair once
    # The 3D span only for the pairs the cones let through: a tenth of them or fewer.
    span = np.linalg.norm(points[second] - points[first], axis=-1)
    keep = (span > MIN_PAIR_WIDTH_M) & (span < MAX_PAIR_WIDTH_M)
    return pick[first[keep]], pick[second[keep]]


class AntipodalSampler(ABC):
    """Antipodal pairs from depth edges, lowered from the reference pose by the subclass.

    ``space`` is where the policy refits its grasps: the world frame for Dex-Net MM, the image
    (pixel, angle, depth) for Dex-Net 4.0.
    """

    name = "antipodal"
    space = "world"

    def __init__(self, edge_threshold_m: float) -> None:
        self.edge_threshold_m = edge_threshold_m

    def sample(self, frame: DepthFrame, count: int, rng: np.random.Generator,
               region: np.ndarray | None = None,
               outline: np.ndarray | None = None) -> list[GraspPose]:
        """Return up to ``count`` grasps from distinct antipodal pairs with edges inside
        ``region`` (a boolean mask; default the whole image): fewer when there are fewer pairs,
        none on a flat floor. When the depth edges hold no pair, the boundary of ``outline``
        (an object's mask), if given, stands in for them."""
        edges = find_edges(frame, self.edge_threshold_m, region)
        first, second = antipodal_pairs(frame, edges, rng)
        if len(first) == 0 and outline is not None:
            edges = outline_edges(frame, outline)
            first, second = antipodal_pairs(frame, edges, rng)
        if len(first) == 0:
            return []
        order = rng.permutation(len(first))[:count]
        return [self.lower(frame, edges, int(first[i]), int(second[i]), rng) for i in order]

    @abstractmethod
    def lower(self, frame: DepthFrame, edges: Edges, i: int, j: int,
              rng: np.random.Generator) -> GraspPose:
        """Return the grasp for the pair (i, j), lowered from its reference pose."""

    def constrain(self, frame: DepthFrame, grasps: list[GraspPose]) -> list[GraspPose]:
        """Return the grasps a policy's refit produced, moved back inside what this sampler
        would have proposed (by default, as they are)."""
        return grasps

    @staticmethod
    def _axis(frame: DepthFrame, edges: Edges, i: int, j: int) -> tuple[np.ndarray, float]:
        """Return the pair's world contacts (2, 3) and the jaw axis angle on the floor."""
        contacts = frame.world_points(edges.pixels[[i, j]], edges.depth_m[[i, j]])
        dx, dy = contacts[1, :2] - contacts[0, :2]
        return contacts, float(np.arctan2(dy, dx))


class HeightOffsetSampler(AntipodalSampler):
    """Dex-Net MM: lower the pair's centre by a height offset in the world frame."""

    name = "height_offset"

    def __init__(self, edge_threshold_m: float = 0.003,
                 offset_m: tuple[float, float] = (0.015, 0.025)) -> None:
        super().__init__(edge_threshold_m)
        self.offset_m = offset_m

    def lower(self, frame: DepthFrame, edges: Edges, i: int, j: int,
              rng: np.random.Generator) -> GraspPose:
        contacts, theta = self._axis(frame, edges, i, j)
        centre = contacts.mean(axis=0)
        z = contacts[:, 2].max() - rng.uniform(*self.offset_m)
        return GraspPose(float(centre[0]), float(centre[1]), float(max(z, MIN_TCP_HEIGHT_M)),
                         theta)

    def constrain(self, frame: DepthFrame, grasps: list[GraspPose]) -> list[GraspPose]:
        """Return the grasps with each at least the smallest offset below the local top (and
        no lower than MIN_TCP_HEIGHT_M): a refit that drifts upwards would grasp a thin
        object above it."""
        if not grasps:
            return grasps
        highest = np.maximum(local_top(frame, grasps) - self.offset_m[0], MIN_TCP_HEIGHT_M)
        return [GraspPose(g.x, g.y, float(min(g.z, top)), g.theta)
                for g, top in zip(grasps, highest, strict=True)]


class DepthOffsetSampler(AntipodalSampler):
    """Dex-Net 4.0: push the pair's centre pixel deeper along its camera ray."""

    name = "depth_offset"
    space = "image"

    def __init__(self, edge_threshold_m: float = 0.005,
                 offset_m: tuple[float, float] = (0.005, 0.040)) -> None:
        super().__init__(edge_threshold_m)
        self.offset_m = offset_m

    def lower(self, frame: DepthFrame, edges: Edges, i: int, j: int,
              rng: np.random.Generator) -> GraspPose:
        contacts, theta = self._axis(frame, edges, i, j)
        pixel = edges.pixels[[i, j]].mean(axis=0, keepdims=True)
        depth = edges.depth_m[[i, j]].min() + rng.uniform(*self.offset_m)
        centre = frame.world_points(pixel, np.array([depth]))[0]
        return GraspPose(float(centre[0]), float(centre[1]),
                         float(max(centre[2], MIN_TCP_HEIGHT_M)), theta)
