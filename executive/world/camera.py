"""The head camera rendered with pybullet's TinyRenderer, through the camera model of
``robot/camera.py`` (intrinsics, optical frame)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as p

from ..robot.camera import Intrinsics

NEAR_M = 0.05
FAR_M = 5.0


@dataclass(frozen=True)
class Frame:
    """One rendered camera frame.

    ``depth_m`` is metric depth along the optical axis (0 where nothing was measured);
    ``segmentation`` holds pybullet body ids (-1 for background) and is ground truth: only code
    inside ``executive/world`` may read it.
    """

    rgb: np.ndarray
    depth_m: np.ndarray
    segmentation: np.ndarray
    intrinsics: Intrinsics
    T_world_camera: np.ndarray
    time_s: float


def projection_matrix(k: Intrinsics) -> list[float]:
    """Return the OpenGL projection matrix (column-major, as pybullet takes it) for ``k``."""
    w, h = k.width, k.height
    n, f = NEAR_M, FAR_M
    # Image rows grow downwards while OpenGL's y grows upwards.
    m = np.array([
        [2 * k.fx / w, 0, 1 - 2 * k.cx / w, 0],
        [0, 2 * k.fy / h, 2 * k.cy / h - 1, 0],
        [0, 0, -(f + n) / (f - n), -2 * f * n / (f - n)],
        [0, 0, -1, 0],
    ])
    return m.T.reshape(-1).tolist()


def view_matrix(T_world_camera: np.ndarray) -> list[float]:
    """Return the OpenGL view matrix (column-major) for an optical-frame camera pose."""
    # OpenGL's camera looks along -z with y up; the optical frame looks along +z with y down.
    gl_from_optical = np.diag([1.0, -1.0, -1.0, 1.0])
    T_camera_world = np.linalg.inv(T_world_camera)
    return (gl_from_optical @ T_camera_world).T.reshape(-1).tolist()


def linearise_depth(buffer: np.ndarray) -> np.ndarray:
    """Return metric depth from an OpenGL depth buffer; the far plane becomes 0 (no return)."""
    depth = FAR_M * NEAR_M / (FAR_M - (FAR_M - NEAR_M) * buffer)
    depth[buffer >= 1.0 - 1e-7] = 0.0
    return depth


def render(client: int, k: Intrinsics, T_world_camera: np.ndarray, time_s: float,
           light_direction: tuple[float, float, float] = (0.4, -0.3, 1.0)) -> Frame:
    """Render RGB, metric depth and segmentation from ``T_world_camera``; return a Frame."""
    _, _, rgba, depth_buffer, seg = p.getCameraImage(
        k.width, k.height, view_matrix(T_world_camera), projection_matrix(k),
        renderer=p.ER_TINY_RENDERER, lightDirection=light_direction, shadow=0,
        physicsClientId=client,
    )
    rgb = np.asarray(rgba, dtype=np.uint8).reshape(k.height, k.width, 4)[..., :3].copy()
    depth = linearise_depth(np.asarray(depth_buffer, dtype=np.float64).reshape(k.height, k.width))
    seg = np.asarray(seg, dtype=np.int32).reshape(k.height, k.width)
    return Frame(rgb, depth, seg, k, T_world_camera.copy(), time_s)
