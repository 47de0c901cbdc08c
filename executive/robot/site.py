"""The site map the robot is given: the workspace it clears and the class bins it sorts into.

Frame: the world origin is the robot's start, x forward, y to the left, z up.
"""

from __future__ import annotations

WORKSPACE_CENTER_XY = (1.0, 0.0)
WORKSPACE_SIZE_M = 1.2
CLASSES = ("tool", "tube", "box", "3d_print", "scrap")
"""The object classes, each with its bin (Dex-Net MM Sect. V-B)."""


def workspace_bounds() -> tuple[tuple[float, float], tuple[float, float]]:
    """Return ((x_min, x_max), (y_min, y_max)) of the workspace on the floor."""
    cx, cy = WORKSPACE_CENTER_XY
    h = WORKSPACE_SIZE_M / 2
    return (cx - h, cx + h), (cy - h, cy + h)


def bin_centres() -> dict[str, tuple[float, float]]:
    """Return the floor position of each class's bin: a row behind the robot's start."""
    return {cls: (-0.75, (i - 2) * 0.45) for i, cls in enumerate(CLASSES)}
