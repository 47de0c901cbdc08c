"""Recorded frames from any camera: reading them for planning and perception, and drawing grasps
on them.

A frame is a depth image in metres (``.npy``, H x W or H x W x 1; holes as 0 or NaN), optionally
a colour image (at the depth's size, or at another size of the same aspect, registered by
scaling) and an object mask of the depth's size, the pinhole intrinsics (``fx,fy,cx,cy`` or a
gqcnn ``.intr`` file), and optionally the camera's pose in a world frame with z up (a 4 x 4
matrix in a ``.json`` or ``.npy`` file, or a gqcnn ``.tf`` file): ``frame_files`` reads them.
Without a pose, the world is levelled on the support plane fitted to the depth
(``perception.levelled_pose``): z along its normal, the plane at z = 0 beneath the camera; where
no plane holds enough of the points, the camera is taken to look straight down at a floor at the
median depth.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from ...robot.camera import project
from ...robot.hsr import MAX_THROW_M
from ..frame_files import (
    MAX_DEPTH_M,
    FrameError,
    parse_intrinsics,
    read_depth,
    read_image,
    read_intrinsics,
    read_pose,
)
from ..perception import levelled_pose
from .depth_frame import DepthFrame, fill_holes, image_grasps
from .planner import GraspCandidate

__all__ = ["MAX_DEPTH_M", "FrameError", "RecordedFrame", "describe", "draw", "looking_down",
           "parse_intrinsics", "read_frame"]


@dataclass(frozen=True)
class RecordedFrame:
    """A frame read from files: the depth frame to plan on, the picture to draw on and the
    region to plan in (None: the whole image), with what perception reads."""

    frame: DepthFrame
    picture: np.ndarray
    region: np.ndarray | None
    rgb: np.ndarray | None = None
    """The colour image as RGB at the depth's size; None when none was given."""
    depth_m: np.ndarray | None = None
    """The depth as recorded (metres, holes as 0), before ``frame``'s hole filling."""
    pose_given: bool = False
    """Whether ``frame.T_world_camera`` came from a file rather than the fitted plane."""


def looking_down(depth_m: np.ndarray) -> np.ndarray:
    """Return T_world_camera for a camera looking straight down at a floor (z = 0) at the
    median valid depth."""
    valid = depth_m[np.isfinite(depth_m) & (depth_m > 0)]
    T = np.diag([1.0, -1.0, -1.0, 1.0])
    T[2, 3] = float(np.median(valid))
    return T


def read_frame(depth: Path, intrinsics: str, rgb: Path | None = None,
               mask: Path | None = None, camera_pose: Path | None = None) -> RecordedFrame:
    """Return the frame stored in the given files (``intrinsics``: "fx,fy,cx,cy" or an
    ``.intr`` file's name).

    Raises FrameError listing every problem found, each naming its file (or --intrinsics):
    for any depth file and intrinsics text, never another exception
    (``tests/test_recorded_frame_properties.py``).
    """
    problems: list[str] = []
    depth_m = read_depth(depth, problems)
    shape = depth_m.shape if depth_m is not None else None
    h, w = shape or (480, 640)
    k = read_intrinsics(intrinsics, w, h, problems)
    picture = read_image(rgb, shape, problems, cv2.IMREAD_COLOR, scale=True) if rgb else None
    region = read_image(mask, shape, problems, cv2.IMREAD_GRAYSCALE) if mask else None
    pose = None
    if camera_pose is not None:
        try:
            pose = read_pose(camera_pose)
        except (OSError, ValueError) as err:
            problems.append(str(err) if str(camera_pose) in str(err)
                            else f"{camera_pose}: {err}")
    if problems:
        raise FrameError(problems)
    assert depth_m is not None and k is not None
    if region is not None and not region.any():
        raise FrameError([f"{mask}: the mask marks no pixel"])
    pose_given = pose is not None
    if pose is None:
        pose = levelled_pose(depth_m, k, np.random.default_rng(0))
    if pose is None:
        pose = looking_down(depth_m)
    frame = DepthFrame(fill_holes(depth_m), k, pose)
    colour = None if picture is None else cv2.cvtColor(picture, cv2.COLOR_BGR2RGB)
    if picture is None:
        picture = _depth_picture(frame.depth_m)
    return RecordedFrame(frame, picture, None if region is None else region > 0, colour,
                         depth_m, pose_given)


def _depth_picture(depth_m: np.ndarray) -> np.ndarray:
    lo, hi = np.percentile(depth_m, (1, 99))
    grey = np.clip((depth_m - lo) / max(hi - lo, 1e-6) * 255, 0, 255).astype(np.uint8)
    return cv2.applyColorMap(255 - grey, cv2.COLORMAP_VIRIDIS)


def describe(frame: DepthFrame, candidates: list[GraspCandidate]) -> list[dict]:
    """Return each candidate as the command prints it: pixel, 3D point, angles, width,
    quality."""
    image = image_grasps(frame, [c.pose for c in candidates])
    return [{"pixel": [round(float(u), 1), round(float(v), 1)],
             "point_m": [round(c.pose.x, 4), round(c.pose.y, 4), round(c.pose.z, 4)],
             "theta_rad": round(c.pose.theta, 4), "image_angle_rad": round(float(a), 4),
             "depth_m": round(float(d), 4), "width_m": c.width_m,
             "quality": round(c.quality, 4)}
            for c, (u, v, a, d) in zip(candidates, image, strict=True)]


def draw(picture: np.ndarray, frame: DepthFrame, candidates: list[GraspCandidate]) -> np.ndarray:
    """Return ``picture`` (BGR) with the candidates drawn as jaw lines, the chosen one thick
    and green, the others thin and coloured by quality."""
    out = picture.copy()
    for rank in reversed(range(len(candidates))):
        c = candidates[rank]
        p = c.pose
        axis = np.array([np.cos(p.theta), np.sin(p.theta), 0.0])
        ends = np.array([p.position - axis * MAX_THROW_M / 2, p.position + axis * MAX_THROW_M / 2,
                         p.position])
        uv = project(frame.camera_points(ends), frame.intrinsics).round().astype(int)
        colour = (0, 220, 0) if rank == 0 else (0, int(255 * c.quality), int(255 * (1 - c.quality)))
        thick = 3 if rank == 0 else 1
        cv2.line(out, tuple(uv[0]), tuple(uv[1]), colour, thick)
        cv2.circle(out, tuple(uv[2]), 4 if rank == 0 else 2, colour, -1)
    return out
