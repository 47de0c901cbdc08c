"""The grasp crop: a grasp as the preference models see it.

A crop is a (4, size, size) float32 array centred on the grasp and turned so that the jaw axis
runs along the crop's rows (left to right): channels R, G, B in [0, 1] and depth relative to
the surface at the grasp centre, divided by ``DEPTH_SCALE_M`` (5 cm) and clipped to [-1, 1]
(positive: farther from the camera than the centre, such as the floor beside a handle). The
crop spans ``width_px`` image pixels; ``crop_width_px`` gives the pixels a fixed metric width
(``CROP_WIDTH_M``, 0.20 m) covers at the grasp's depth, so every crop shows the same floor area.
Beyond the image's border the nearest border pixel is repeated; holes in the depth (0 or NaN)
read as the centre's depth.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np

CROP_SIZE = 100
"""Pixels along each side of a crop."""
CROP_WIDTH_M = 0.20
"""The floor width a crop spans at the grasp's depth."""
DEPTH_SCALE_M = 0.05
"""Relative depth is divided by this (then clipped to [-1, 1])."""
CENTRE_WINDOW_PX = 2
"""The centre's depth is the median of the valid depths within this many pixels of it."""


def crop_width_px(fx: float, depth_m: float, metres: float = CROP_WIDTH_M) -> float:
    """Return how many image pixels ``metres`` spans at ``depth_m`` for focal length ``fx``
    (pixels). Raises ValueError for a non-positive focal length, depth or width."""
    if fx <= 0 or depth_m <= 0 or metres <= 0:
        raise ValueError(f"fx, depth and width must be positive, got {fx}, {depth_m}, {metres}")
    return fx * metres / depth_m


def _valid(depth: np.ndarray) -> np.ndarray:
    return np.isfinite(depth) & (depth > 0)


def centre_depth(depth: np.ndarray, centre_px: tuple[float, float]) -> float:
    """Return the depth (metres) of the surface at ``centre_px`` (u, v): the median of the
    valid depths near it. Raises ValueError when there is none within CENTRE_WINDOW_PX."""
    h, w = depth.shape
    u, v = int(round(centre_px[0])), int(round(centre_px[1]))
    r = CENTRE_WINDOW_PX
    window = depth[max(v - r, 0):max(min(v + r + 1, h), 0), max(u - r, 0):max(min(u + r + 1, w), 0)]
    values = window[_valid(window)]
    if values.size == 0:
        raise ValueError(f"no depth near the grasp centre {centre_px}")
    return float(np.median(values))


def _checked(rgb: np.ndarray, depth: np.ndarray, size: int) -> tuple[np.ndarray, np.ndarray]:
    """Return the images as arrays. Raises ValueError for a wrong shape, type or size."""
    rgb, depth = np.asarray(rgb), np.asarray(depth)
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise ValueError(f"rgb must be (H, W, 3) uint8, got {rgb.shape} {rgb.dtype}")
    if depth.shape != rgb.shape[:2]:
        raise ValueError(f"depth must be {rgb.shape[:2]}, got {depth.shape}")
    if size <= 0:
        raise ValueError(f"size must be positive, got {size}")
    return rgb, depth


def _check_grasp(u: float, v: float, angle: float, width_px: float) -> None:
    """Raises ValueError for a centre or angle that is not finite or a non-positive width."""
    if not all(math.isfinite(float(x)) for x in (u, v, angle)):
        raise ValueError(f"centre ({u}, {v}) and angle {angle} must be finite")
    if not width_px > 0:
        raise ValueError(f"width_px must be positive, got {width_px}")


def _inverse_map(centre_px: tuple[float, float], angle: float, width_px: float,
                 size: int) -> np.ndarray:
    """Return the affine map from crop pixels to image pixels: the crop's x axis along the jaw
    axis, its centre on the grasp centre, ``width_px / size`` image pixels a crop pixel."""
    scale = width_px / size
    c, s = scale * math.cos(angle), scale * math.sin(angle)
    half = (size - 1) / 2
    u, v = centre_px
    return np.array([[c, -s, u - c * half + s * half],
                     [s, c, v - s * half - c * half]], dtype=np.float64)


def grasp_crop(rgb: np.ndarray, depth: np.ndarray, centre_px: tuple[float, float],
               axis_angle_px: float, width_px: float, size: int = CROP_SIZE) -> np.ndarray:
    """Return the (4, size, size) float32 crop of a grasp at ``centre_px`` (u, v) whose jaw axis
    points at ``axis_angle_px`` (radians, image x towards image y) in an RGB (H, W, 3) uint8 and
    depth (H, W, metres) frame, spanning ``width_px`` image pixels (see the module docstring).

    Raises ValueError for images of the wrong shape or type, a non-positive width or size, a
    centre or angle that is not finite, or no depth near the grasp centre.
    """
    rgb, depth = _checked(rgb, depth, size)
    _check_grasp(centre_px[0], centre_px[1], axis_angle_px, width_px)
    valid = _valid(depth)
    return _warp(rgb, np.where(valid, depth, 0.0).astype(np.float32), valid.astype(np.float32),
                 depth, (float(centre_px[0]), float(centre_px[1])), float(axis_angle_px),
                 float(width_px), size)


def _warp(rgb: np.ndarray, raw: np.ndarray, weight: np.ndarray, depth: np.ndarray,
          centre: tuple[float, float], angle: float, width_px: float, size: int) -> np.ndarray:
    """Return one crop from an image whose depth holes are zero in ``raw`` and in ``weight``
    (1 where valid)."""
    reference = centre_depth(depth, centre)
    M = _inverse_map(centre, angle, width_px, size)
    flags = cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP
    border = cv2.BORDER_REPLICATE
    colour = cv2.warpAffine(rgb, M, (size, size), flags=flags, borderMode=border)
    warped = cv2.warpAffine(raw, M, (size, size), flags=flags, borderMode=border)
    share = cv2.warpAffine(weight, M, (size, size), flags=flags, borderMode=border)
    metric = np.where(share > 0.5, warped / np.maximum(share, 1e-6), reference)
    out = np.empty((4, size, size), np.float32)
    out[:3] = np.moveaxis(colour, -1, 0).astype(np.float32) / 255.0
    out[3] = np.clip((metric - reference) / DEPTH_SCALE_M, -1.0, 1.0)
    return out


def grasp_crops(rgb: np.ndarray, depth: np.ndarray, grasps_px: np.ndarray,
                widths_px: Sequence[float] | np.ndarray, size: int = CROP_SIZE) -> np.ndarray:
    """Return the crops (N, 4, size, size) float32 of grasps ``grasps_px`` (N, >= 3 as u, v,
    axis angle) spanning ``widths_px`` (N,) each. Raises ValueError as ``grasp_crop`` does,
    and when the two counts differ."""
    grasps_px = np.asarray(grasps_px, dtype=float).reshape(-1, np.shape(grasps_px)[-1])
    widths = np.broadcast_to(np.asarray(widths_px, dtype=float), (len(grasps_px),))
    out = np.empty((len(grasps_px), 4, size, size), np.float32)
    if len(grasps_px) == 0:
        return out
    rgb, depth = _checked(rgb, depth, size)
    valid = _valid(depth)
    raw, weight = np.where(valid, depth, 0.0).astype(np.float32), valid.astype(np.float32)
    for n, (g, w) in enumerate(zip(grasps_px, widths, strict=True)):
        _check_grasp(g[0], g[1], g[2], w)
        out[n] = _warp(rgb, raw, weight, depth, (g[0], g[1]), g[2], w, size)
    return out


def rotate_crop(crop: np.ndarray, quarter_turns: int = 1) -> np.ndarray:
    """Return ``crop`` (..., C, H, W) turned by ``quarter_turns`` times 90 degrees (counter-
    clockwise as an image is shown, rows down) about its centre: one turn makes a jaw axis along
    the rows run along the columns, the VAE-ic's negative of a grasp."""
    return np.ascontiguousarray(np.rot90(crop, k=quarter_turns, axes=(-2, -1)))
