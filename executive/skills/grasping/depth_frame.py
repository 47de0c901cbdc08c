"""The depth frame the grasp planners work on, and what they read off it: its edges (where the
depth gradient exceeds a threshold, with the edge's outward normal in the image), the outline of
an object's mask where depth has no edge, the local top of the surface under a grasp, and a
grasp's coordinates as the frame sees it (``image_grasps``: pixel, axis angle in the image,
depth, as the GQ-CNN scores it; ``encode``/``decode``: the vectors a policy refits in)."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ...geometry import apply
from ...robot.camera import Intrinsics, deproject_at, project
from ..control import GraspPose
from .planner import MIN_TCP_HEIGHT_M

REGION_GROW_PX = 6
"""A mask is grown this much before sampling in it: an object's rim edges lie just outside."""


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


AXIS_PROBE_M = 0.02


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
