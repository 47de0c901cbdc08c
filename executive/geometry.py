"""Rigid transforms as 4x4 matrices, and planar (x, y, yaw) poses.

Names follow frames: ``T_a_b`` maps points in frame b into frame a.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.spatial.transform import Rotation


def transform(position: Sequence[float], quaternion_xyzw: Sequence[float]) -> np.ndarray:
    """Return the 4x4 transform of a position and an (x, y, z, w) quaternion."""
    T = np.eye(4)
    T[:3, :3] = Rotation.from_quat(quaternion_xyzw).as_matrix()
    T[:3, 3] = position
    return T


def planar(x: float, y: float, yaw: float, z: float = 0.0) -> np.ndarray:
    """Return the 4x4 transform of a planar pose (rotation about z by ``yaw``)."""
    T = np.eye(4)
    c, s = np.cos(yaw), np.sin(yaw)
    T[:2, :2] = [[c, -s], [s, c]]
    T[:3, 3] = (x, y, z)
    return T


def apply(T: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Return ``points`` (N, 3) or (3,) mapped through the transform ``T``."""
    pts = np.atleast_2d(points)
    out = pts @ T[:3, :3].T + T[:3, 3]
    return out if np.ndim(points) == 2 else out[0]


def wrap_angle(angle: float | np.ndarray) -> float | np.ndarray:
    """Return ``angle`` (radians; a number or an array) wrapped to [-pi, pi): a float for a
    number, an array for an array."""
    wrapped = (np.asarray(angle, dtype=float) + np.pi) % (2 * np.pi) - np.pi
    return float(wrapped) if np.ndim(wrapped) == 0 else wrapped


def compose_planar(pose: Sequence[float], delta: Sequence[float]) -> np.ndarray:
    """Return pose (x, y, yaw) moved by ``delta`` expressed in the pose's own frame."""
    x, y, yaw = pose
    dx, dy, dyaw = delta
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([x + c * dx - s * dy, y + s * dx + c * dy, float(wrap_angle(yaw + dyaw))])


def between_planar(pose_from: Sequence[float], pose_to: Sequence[float]) -> np.ndarray:
    """Return the delta, in ``pose_from``'s frame, that moves ``pose_from`` onto ``pose_to``."""
    x, y, yaw = pose_from
    c, s = np.cos(yaw), np.sin(yaw)
    dx, dy = pose_to[0] - x, pose_to[1] - y
    return np.array([c * dx + s * dy, -s * dx + c * dy, float(wrap_angle(pose_to[2] - yaw))])
