"""The camera model: pinhole intrinsics (the HSR's Xtion Pro Live) and the geometry of pixels
and points, with no renderer behind it (``world/camera.py`` renders; a physical robot's frames
use the same model).

Frames: the optical frame has z along the viewing ray, x to the right of the image and y down.
``T_world_camera`` maps optical-frame points into the world frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics in pixels for an image of ``width`` x ``height``."""

    width: int = 640
    height: int = 480
    fx: float = 537.49
    fy: float = 536.60
    cx: float = 319.97
    cy: float = 244.55

    def scaled(self, factor: float) -> Intrinsics:
        """Return the intrinsics of the same camera with images resized by ``factor``."""
        return Intrinsics(
            round(self.width * factor), round(self.height * factor),
            self.fx * factor, self.fy * factor, self.cx * factor, self.cy * factor,
        )

    @property
    def matrix(self) -> np.ndarray:
        """Return the 3x3 camera matrix K."""
        return np.array([[self.fx, 0, self.cx], [0, self.fy, self.cy], [0, 0, 1.0]])


XTION = Intrinsics()


def deproject(depth_m: np.ndarray, k: Intrinsics, pixels: np.ndarray | None = None) -> np.ndarray:
    """Return optical-frame 3D points (N, 3) for ``pixels`` (N, 2 as u, v) or the whole image.

    Pixels without depth give points with z = 0.
    """
    if pixels is None:
        v, u = np.mgrid[0 : k.height, 0 : k.width]
        pixels = np.stack([u.ravel(), v.ravel()], axis=-1)
        z = depth_m.ravel()
    else:
        z = depth_m[np.round(pixels[:, 1]).astype(int), np.round(pixels[:, 0]).astype(int)]
    return deproject_at(pixels, z, k)


def deproject_at(pixels: np.ndarray, z: np.ndarray, k: Intrinsics) -> np.ndarray:
    """Return optical-frame 3D points (N, 3) of ``pixels`` (N, 2 as u, v) at depths ``z`` (N,)."""
    x = (pixels[:, 0] - k.cx) * z / k.fx
    y = (pixels[:, 1] - k.cy) * z / k.fy
    return np.stack([x, y, z], axis=-1)


def project(points_camera: np.ndarray, k: Intrinsics) -> np.ndarray:
    """Return pixel coordinates (N, 2) of optical-frame points (N, 3) in front of the camera."""
    z = points_camera[:, 2]
    return np.stack([k.fx * points_camera[:, 0] / z + k.cx,
                     k.fy * points_camera[:, 1] / z + k.cy], axis=-1)
