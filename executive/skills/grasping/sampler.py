"""Antipodal grasp sampling on a depth image, with the two ways of lowering a grasp.

Edge pixels are where the depth gradient exceeds a threshold (3 mm a pixel for Dex-Net MM,
5 mm for Dex-Net 4.0); the gradient's direction is the edge's outward normal in the image. Two
edge pixels form an antipodal pair when the line between them lies inside both friction cones
and their 3D distance fits the jaws. The pair's centre is the reference pose above the object,
and each sampler lowers it its own way:

- ``HeightOffsetSampler`` (Dex-Net MM): down by U[15, 25] mm in the world frame;
- ``DepthOffsetSampler`` (Dex-Net 4.0): along the camera ray by U[5, 40] mm, which on a tilted
  camera also pushes the grasp away from the camera and lowers it less than it says.

Every grasp is a world-frame top-down ``GraspPose``; ``image_grasps`` gives the image-frame
view of it (pixel, axis angle in the image, depth) that the GQ-CNN scores.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import cv2
import numpy as np

from ...geometry import apply
from ...robot.camera import Intrinsics, deproject_at, project
from ...robot.hsr import MAX_THROW_M
from ..control import GraspPose
from .planner import MIN_TCP_HEIGHT_M

FRICTION_COEFFICIENT = 0.5
"""The friction cone the sampler assumes (half-angle atan 0.5 = 26.6 deg)."""
MIN_PAIR_WIDTH_M = 0.004
MAX_PAIR_WIDTH_M = MAX_THROW_M - 0.02
REGION_GROW_PX = 6
"""A mask is grown this much before sampling in it: an object's rim edges lie just outside."""
MAX_EDGE_PIXELS = 1000
"""Edge pixels drawn per image before pairing (pairing is quadratic in them)."""
AXIS_PROBE_M = 0.02


@dataclass(frozen=True)
class DepthFrame:
    """A depth frame and where its camera is: what every sampler and policy works on.

    ``depth_m`` has holes filled (see ``fill_holes``); ``T_world_camera`` is the optical frame's
    pose in the world frame the grasps are planned in.
    """

    depth_m: np.ndarray
    intrinsics: Intrinsics
    T_world_camera: np.ndarray

    def world_points(self, pixels: np.ndarray, depth_m: np.ndarray) -> np.ndarray:
        """Return the world points (N, 3) of ``pixels`` (N, 2 as u, v) at depths ``depth_m``."""
        return apply(self.T_world_camera, deproject_at(pixels, depth_m, self.intrinsics))

    def camera_points(self, world: np.ndarray) -> np.ndarray:
        """Return world points (N, 3) in the optical frame."""
        return apply(np.linalg.inv(self.T_world_camera), world)


def fill_holes(depth_m: np.ndarray) -> np.ndarray:
    """Return a copy of ``depth_m`` with holes (0, negative or NaN) filled from their
    neighbours. Raises ValueError when the image has no depth at all."""
    depth = np.nan_to_num(np.asarray(depth_m, dtype=np.float32), nan=0.0)
    holes = depth <= 0
    if holes.all():
        raise ValueError("the depth image has no valid pixel")
    if not holes.any():
        return depth
    far = float(depth[~holes].max())
    scaled = np.where(holes, 0.0, depth / far * 65535.0).astype(np.uint16)
    filled = cv2.inpaint(scaled, holes.astype(np.uint8), 3, cv2.INPAINT_NS).astype(np.float32)
    return np.where(holes, filled / 65535.0 * far, depth)


def sampling_region(mask: np.ndarray) -> np.ndarray:
    """Return where to sample for an object mask (a detection's, or a segmentation's): the
    mask grown by REGION_GROW_PX."""
    size = 2 * REGION_GROW_PX + 1
    return cv2.dilate(mask.astype(np.uint8), np.ones((size, size), np.uint8)).astype(bool)


@dataclass(frozen=True)
class Edges:
    """Edge pixels (N, 2 as u, v), their outward unit normals in the image (N, 2), and the
    depth of the object side of each edge (N,)."""

    pixels: np.ndarray
    normals: np.ndarray
    depth_m: np.ndarray


def find_edges(frame: DepthFrame, threshold_m: float, region: np.ndarray | None = None) -> Edges:
    """Return the pixels (inside ``region``, a boolean mask, if given) where the depth changes
    by more than ``threshold_m`` a pixel."""
    v0, u0 = 0, 0
    depth = frame.depth_m.astype(np.float32)
    if region is not None:
        rows, cols = np.nonzero(region.any(axis=1))[0], np.nonzero(region.any(axis=0))[0]
        if len(rows) == 0:
            return Edges(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0))
        # Only the region's bounding box (and a margin for the filters) is worked on.
        v0, u0 = max(rows[0] - 3, 0), max(cols[0] - 3, 0)
        v1, u1 = rows[-1] + 4, cols[-1] + 4
        depth, region = depth[v0:v1, u0:u1], region[v0:v1, u0:u1]
    depth = cv2.medianBlur(depth, 3)
    gy, gx = np.gradient(depth)
    magnitude = np.hypot(gx, gy)
    mask = magnitude > threshold_m
    if region is not None:
        mask &= region
    v, u = np.nonzero(mask)
    # Depth grows away from an object: the gradient points out of it. The object side's depth
    # is the nearest within a pixel.
    near = cv2.erode(depth, np.ones((3, 3), np.uint8))
    normals = np.stack([gx[v, u], gy[v, u]], axis=-1) / magnitude[v, u, None]
    pixels = np.stack([u + u0, v + v0], axis=-1).astype(np.float64)
    return Edges(pixels, normals, near[v, u])


TOP_WINDOW_PX = 6
"""Half the window (pixels, about 11 mm at 1 m) in which ``local_top`` looks for the top."""


def local_top(frame: DepthFrame, grasps: list[GraspPose]) -> np.ndarray:
    """Return the height (N,) of the highest surface near each grasp centre: the 90th
    percentile of the world heights seen in a window about the centre's pixel."""
    centres = np.array([[g.x, g.y, 0.0] for g in grasps])
    pixels = np.rint(project(frame.camera_points(centres), frame.intrinsics)).astype(int)
    r = np.arange(-TOP_WINDOW_PX, TOP_WINDOW_PX + 1)
    du, dv = (a.ravel() for a in np.meshgrid(r, r))
    h, w = frame.depth_m.shape
    u = np.clip(pixels[:, :1] + du, 0, w - 1)
    v = np.clip(pixels[:, 1:] + dv, 0, h - 1)
    points = frame.world_points(np.stack([u.ravel(), v.ravel()], axis=-1).astype(np.float64),
                                frame.depth_m[v.ravel(), u.ravel()])
    return np.percentile(points[:, 2].reshape(len(grasps), -1), 90, axis=1)


def outline_edges(frame: DepthFrame, mask: np.ndarray) -> Edges:
    """Return the boundary pixels of an object ``mask`` as edges, their normals pointing out
    of it: for an object too flat for any depth threshold (a sheet), whose mask perception
    found by colour."""
    inside = mask.astype(np.uint8)
    boundary = inside.astype(bool) & ~cv2.erode(inside, np.ones((3, 3), np.uint8)).astype(bool)
    v, u = np.nonzero(boundary)
    smooth = cv2.GaussianBlur(inside.astype(np.float32), (7, 7), 0)
    gy, gx = np.gradient(smooth)
    magnitude = np.hypot(gx[v, u], gy[v, u])
    keep = magnitude > 1e-6
    v, u = v[keep], u[keep]
    normals = -np.stack([gx[v, u], gy[v, u]], axis=-1) / magnitude[keep, None]
    pixels = np.stack([u, v], axis=-1).astype(np.float64)
    return Edges(pixels, normals, frame.depth_m[v, u].astype(np.float64))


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
    line = px[None, :, :] - px[:, None, :]
    length = np.linalg.norm(line, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        direction = line / length[..., None]
    cos_cone = 1.0 / np.sqrt(1.0 + friction**2)
    # Outward normals: the first contact's points away from the second, and the reverse.
    ok1 = np.einsum("ik,ijk->ij", normals, direction) <= -cos_cone
    ok2 = np.einsum("jk,ijk->ij", normals, direction) >= cos_cone
    span = np.linalg.norm(points[None, :, :] - points[:, None, :], axis=-1)
    ok = ok1 & ok2 & (span > MIN_PAIR_WIDTH_M) & (span < MAX_PAIR_WIDTH_M) & (length > 2.0)
    first, second = np.nonzero(np.triu(ok))  # ok is symmetric: each pair once
    return pick[first], pick[second]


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


def image_grasps(frame: DepthFrame, grasps: list[GraspPose]) -> np.ndarray:
    """Return each grasp as the GQ-CNN sees it: (u, v, axis angle in the image, depth), (N, 4).

    The angle is that of the jaw axis projected into the image; the depth is the grasp point's
    distance along the optical axis.
    """
    if not grasps:
        return np.zeros((0, 4))
    centre = np.array([g.position for g in grasps])
    axis = np.array([[np.cos(g.theta), np.sin(g.theta), 0.0] for g in grasps])
    cam = frame.camera_points(np.concatenate([centre, centre + AXIS_PROBE_M * axis]))
    uv = project(cam, frame.intrinsics)
    n = len(grasps)
    d_uv = uv[n:] - uv[:n]
    angle = np.arctan2(d_uv[:, 1], d_uv[:, 0])
    return np.column_stack([uv[:n], angle, cam[:n, 2]])


ANGLE_SCALE_M = 0.02
"""How far a jaw-angle change counts against a position change when grasps are compared and
refitted: a quarter turn of the jaws is as different as about 3 cm."""


def encode(frame: DepthFrame, grasps: list[GraspPose], space: str) -> np.ndarray:
    """Return grasps as vectors in a policy's own parameter space, (N, 5): ``world`` is
    (x, y, z, c, s), ``image`` is (u, v, depth, c, s), where (c, s) is the doubled jaw angle
    on a circle (a grasp turned by pi is the same grasp)."""
    if space == "world":
        base = np.array([[g.x, g.y, g.z] for g in grasps]).reshape(-1, 3)
        angle = np.array([g.theta for g in grasps])
        scale = ANGLE_SCALE_M
    else:
        image = image_grasps(frame, grasps)
        base = image[:, [0, 1, 3]]
        angle = image[:, 2]
        scale = ANGLE_SCALE_M * frame.intrinsics.fx
    return np.column_stack([base, scale * np.cos(2 * angle), scale * np.sin(2 * angle)])


def decode(frame: DepthFrame, vectors: np.ndarray, space: str) -> list[GraspPose]:
    """Return the grasps of vectors made by ``encode`` (heights kept above MIN_TCP_HEIGHT_M)."""
    angle = 0.5 * np.arctan2(vectors[:, 4], vectors[:, 3])
    if space == "world":
        centre, theta = vectors[:, :3], angle
    else:
        pixels, depth = vectors[:, :2], vectors[:, 2]
        centre = frame.world_points(pixels, depth)
        step = np.column_stack([np.cos(angle), np.sin(angle)]) * 5.0
        ahead = frame.world_points(pixels + step, depth)
        theta = np.arctan2(ahead[:, 1] - centre[:, 1], ahead[:, 0] - centre[:, 0])
    return [GraspPose(float(c[0]), float(c[1]), float(max(c[2], MIN_TCP_HEIGHT_M)), float(t))
            for c, t in zip(centre, theta, strict=True)]
