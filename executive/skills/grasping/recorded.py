"""Recorded frames from any camera: reading them for planning, and drawing grasps on them.

A frame is a depth image in metres (``.npy``; holes as 0 or NaN), optionally a colour image and
an object mask of the same size, the pinhole intrinsics, and optionally the camera's pose in a
world frame with z up (a 4 x 4 matrix in a ``.json`` or ``.npy`` file). Without a pose the
camera is taken to look straight down at a floor at the median depth.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from ...configfile import shown
from ...robot.camera import Intrinsics, project
from ...robot.hsr import MAX_THROW_M
from .depth_frame import DepthFrame, fill_holes, image_grasps
from .planner import GraspCandidate

MAX_DEPTH_M = 10.0
"""Depths beyond this are taken for millimetres, not metres."""


class FrameError(Exception):
    """A recorded frame cannot be used; ``problems`` says why, each naming its file."""

    def __init__(self, problems: list[str]) -> None:
        self.problems = problems
        super().__init__("\n".join(problems))


@dataclass(frozen=True)
class RecordedFrame:
    """A frame read from files: the depth frame to plan on, the picture to draw on and the
    region to plan in (None: the whole image)."""

    frame: DepthFrame
    picture: np.ndarray
    region: np.ndarray | None


def parse_intrinsics(text: str, width: int, height: int) -> Intrinsics:
    """Return intrinsics from "fx,fy,cx,cy" for a ``width`` x ``height`` image.

    Raises ValueError, its message starting ``--intrinsics:``, unless ``text`` is four finite
    numbers with positive focal lengths and the principal point inside the image.
    """
    try:
        fx, fy, cx, cy = (float(v) for v in text.split(","))
    except ValueError:
        raise ValueError(f"--intrinsics: expected fx,fy,cx,cy in pixels, got "
                         f"{shown(text)}") from None
    if not all(np.isfinite((fx, fy, cx, cy))):
        raise ValueError(f"--intrinsics: expected finite numbers, got {shown(text)}")
    if fx <= 0 or fy <= 0:
        raise ValueError(f"--intrinsics: focal lengths must be positive, got {fx}, {fy}")
    if not (0 <= cx < width and 0 <= cy < height):
        raise ValueError(f"--intrinsics: the principal point ({cx:g}, {cy:g}) lies outside the "
                         f"{width} x {height} depth image")
    return Intrinsics(width, height, fx, fy, cx, cy)


def _read_pose(path: Path) -> np.ndarray:
    try:
        if path.suffix == ".npy":
            pose = np.asarray(np.load(path), dtype=float)
        else:
            pose = np.asarray(json.loads(path.read_text()), dtype=float)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{path}: expected a 4 x 4 matrix of numbers ({err})") from None
    if pose.shape != (4, 4) or not np.all(np.isfinite(pose)) \
            or not np.allclose(pose[3], (0, 0, 0, 1)):
        raise ValueError(f"{path}: expected a 4 x 4 homogeneous transform, got shape "
                         f"{pose.shape}")
    R = pose[:3, :3]
    if not np.allclose(R @ R.T, np.eye(3), atol=1e-3):
        raise ValueError(f"{path}: the rotation part is not orthonormal")
    return pose


def looking_down(depth_m: np.ndarray) -> np.ndarray:
    """Return T_world_camera for a camera looking straight down at a floor (z = 0) at the
    median valid depth."""
    valid = depth_m[np.isfinite(depth_m) & (depth_m > 0)]
    T = np.diag([1.0, -1.0, -1.0, 1.0])
    T[2, 3] = float(np.median(valid))
    return T


_KINDS = {"b": "true/false", "c": "complex", "U": "text", "S": "bytes", "M": "date",
          "m": "duration", "V": "record", "O": "Python object"}
"""What a message calls the array kinds that are no depths (all but integers and floats)."""


def _read_depth(path: Path, problems: list[str]) -> np.ndarray | None:
    """Return the depth image (H x W metres, float64) in the .npy file ``path``, or None after
    adding why it cannot be used to ``problems``: the file is no .npy of one array (empty, cut
    short, an .npz archive, a pickle), its values are no real numbers (complex, true/false,
    text, dates), it is not H x W or H x W x 1, no pixel has depth, some are infinite, or they
    look like millimetres. Never raises."""
    try:
        # mapped, not read: a header promising more than the file holds is refused here
        # rather than allocated, and the dtype is checked before any value is converted
        stored = np.load(path, mmap_mode="r")
    except EOFError:
        problems.append(f"{path}: the file is empty, not a .npy depth image")
        return None
    except (OSError, ValueError, TypeError) as err:
        problems.append(f"{path}: not a readable .npy depth image ({err})")
        return None
    if not isinstance(stored, np.ndarray):  # an .npz archive of named arrays
        stored.close()
        problems.append(f"{path}: an .npz archive, not a .npy depth image: save the depth "
                        "array alone with numpy.save")
        return None
    if stored.dtype.kind not in "iuf":
        problems.append(f"{path}: expected depths in metres as real numbers, got "
                        f"{_KINDS.get(stored.dtype.kind, 'other')} values ({stored.dtype})")
        return None
    shape = stored.shape
    if stored.ndim == 3 and shape[2] == 1:  # (H, W, 1), as some drivers save it
        stored = stored[..., 0]
    if stored.ndim != 2:
        problems.append(f"{path}: expected a 2-D depth image, got shape {shape}")
        return None
    try:
        with np.errstate(over="ignore"):  # a long double past float64's range: infinite
            depth_m = np.array(stored, dtype=np.float64)
    except MemoryError:
        problems.append(f"{path}: the depth image ({shape[1]} x {shape[0]}) is too large to "
                        "load")
        return None
    with np.errstate(over="ignore"):  # past float32's range: refused below as millimetres
        readable = np.isfinite(depth_m) & (depth_m.astype(np.float32) > 0)  # as planning reads
    if not readable.any():
        problems.append(f"{path}: no pixel has depth (all 0, negative, NaN or too small to "
                        "tell from 0)")
    elif np.isinf(depth_m).any():
        problems.append(f"{path}: holds infinite depths: give 0 or NaN where a pixel has no "
                        "depth")
    elif np.nanmax(depth_m) > MAX_DEPTH_M:
        problems.append(f"{path}: depths up to {np.nanmax(depth_m):.6g}: give metres, not "
                        "millimetres")
    else:
        return np.where(readable, depth_m, 0.0)  # every hole as 0, however it was written
    return None


def read_frame(depth: Path, intrinsics: str, rgb: Path | None = None,
               mask: Path | None = None, camera_pose: Path | None = None) -> RecordedFrame:
    """Return the frame stored in the given files.

    Raises FrameError listing every problem found, each naming its file (or --intrinsics):
    for any depth file and intrinsics text, never another exception
    (``tests/test_recorded_frame_properties.py``).
    """
    problems: list[str] = []
    depth_m = _read_depth(depth, problems)
    shape = depth_m.shape if depth_m is not None else None
    k = None
    try:
        h, w = shape or (480, 640)
        k = parse_intrinsics(intrinsics, w, h)
    except ValueError as err:
        problems.append(str(err))
    picture = _read_image(rgb, shape, problems, cv2.IMREAD_COLOR) if rgb else None
    region = _read_image(mask, shape, problems, cv2.IMREAD_GRAYSCALE) if mask else None
    pose = None
    if camera_pose is not None:
        try:
            pose = _read_pose(camera_pose)
        except (OSError, ValueError) as err:
            problems.append(str(err) if str(camera_pose) in str(err)
                            else f"{camera_pose}: {err}")
    if problems:
        raise FrameError(problems)
    assert depth_m is not None and k is not None
    if region is not None and not region.any():
        raise FrameError([f"{mask}: the mask marks no pixel"])
    frame = DepthFrame(fill_holes(depth_m), k, pose if pose is not None else looking_down(depth_m))
    if picture is None:
        picture = _depth_picture(frame.depth_m)
    return RecordedFrame(frame, picture, None if region is None else region > 0)


def _read_image(path: Path, shape, problems: list[str], flags: int) -> np.ndarray | None:
    image = cv2.imread(str(path), flags)
    if image is None:
        problems.append(f"{path}: not a readable image")
        return None
    if shape is not None and image.shape[:2] != shape:
        problems.append(f"{path}: image is {image.shape[1]} x {image.shape[0]}, the depth "
                        f"image {shape[1]} x {shape[0]}")
        return None
    return image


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
