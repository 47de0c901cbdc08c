"""The site map the robot is given: the workspace it clears and the class bins it sorts into.

Frame: the world origin is the robot's start, x forward, y to the left, z up.
"""

from __future__ import annotations

import numpy as np

WORKSPACE_CENTER_XY = (1.0, 0.0)
WORKSPACE_SIZE_M = 1.2
CLASSES = ("tool", "tube", "box", "3d_print", "scrap")
"""The object classes, each with its bin (Dex-Net MM Sect. V-B)."""
BIN_INNER_M = 0.30
"""The inside of a bin, square."""
BIN_WALL_M = 0.01
BIN_HEIGHT_M = 0.18


def workspace_bounds() -> tuple[tuple[float, float], tuple[float, float]]:
    """Return ((x_min, x_max), (y_min, y_max)) of the workspace on the floor."""
    cx, cy = WORKSPACE_CENTER_XY
    h = WORKSPACE_SIZE_M / 2
    return (cx - h, cx + h), (cy - h, cy + h)


def in_workspace(xy: np.ndarray) -> np.ndarray:
    """Return, for each floor point of ``xy`` (N, 2), whether it lies inside the workspace."""
    xy = np.atleast_2d(xy)
    (x0, x1), (y0, y1) = workspace_bounds()
    return (xy[:, 0] >= x0) & (xy[:, 0] <= x1) & (xy[:, 1] >= y0) & (xy[:, 1] <= y1)


def on_workspace(xy: np.ndarray) -> bool:
    """Return True when the floor point ``xy`` lies inside the workspace."""
    return bool(in_workspace(np.asarray(xy, dtype=float)[:2])[0])


def bin_centres() -> dict[str, tuple[float, float]]:
    """Return the floor position of each class's bin: a row behind the robot's start."""
    return {cls: (-0.75, (i - 2) * 0.45) for i, cls in enumerate(CLASSES)}


def in_a_bin_footprint(xy: np.ndarray, margin_m: float = 0.01) -> np.ndarray:
    """Return, for each floor point of ``xy`` (N, 2), whether it lies within a bin's outer
    walls (widened by ``margin_m``)."""
    xy = np.atleast_2d(xy)
    half = BIN_INNER_M / 2 + BIN_WALL_M + margin_m
    inside = np.zeros(len(xy), dtype=bool)
    for cx, cy in bin_centres().values():
        inside |= (np.abs(xy[:, 0] - cx) < half) & (np.abs(xy[:, 1] - cy) < half)
    return inside
