"""The workspace built in pybullet: a 1.2 m x 1.2 m floor area in front of the robot and five
class bins behind, where the site map (``robot/site.py``) puts them."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as p

from ..robot.site import (
    BIN_HEIGHT_M,
    BIN_INNER_M,
    BIN_WALL_M,
    WORKSPACE_CENTER_XY,
    WORKSPACE_SIZE_M,
    bin_centres,
)

BIN_COLOURS = {
    "tool": (0.8, 0.1, 0.1, 1), "tube": (0.1, 0.3, 0.8, 1), "box": (0.6, 0.45, 0.25, 1),
    "3d_print": (0.9, 0.2, 0.8, 1), "scrap": (0.35, 0.35, 0.35, 1),
}


@dataclass(frozen=True)
class Bin:
    """An open box on the floor that takes one class of object."""

    cls: str
    center_xy: tuple[float, float]
    body: int

    def contains(self, position: np.ndarray) -> bool:
        """Return True when a point lies inside the bin's walls and below its rim."""
        half = BIN_INNER_M / 2
        dx, dy = position[0] - self.center_xy[0], position[1] - self.center_xy[1]
        return abs(dx) < half and abs(dy) < half and position[2] < BIN_HEIGHT_M + 0.02


def build_floor(client: int) -> int:
    """Add the floor plane and the workspace's marked area; return the floor's body id."""
    plane = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=client)
    floor_visual = p.createVisualShape(p.GEOM_BOX, halfExtents=(4, 4, 0.001),
                                       rgbaColor=(0.62, 0.62, 0.6, 1), physicsClientId=client)
    floor = p.createMultiBody(0, plane, floor_visual, physicsClientId=client)
    p.changeDynamics(floor, -1, lateralFriction=0.8, physicsClientId=client)
    h = WORKSPACE_SIZE_M / 2
    mark = p.createVisualShape(p.GEOM_BOX, halfExtents=(h, h, 0.0005),
                               rgbaColor=(0.75, 0.75, 0.72, 1), physicsClientId=client)
    p.createMultiBody(0, -1, mark, (*WORKSPACE_CENTER_XY, 0.0006), physicsClientId=client)
    return floor


def build_bins(client: int) -> tuple[Bin, ...]:
    """Add one bin per class at bin_centres(); return them in BIN_CLASSES order."""
    return tuple(Bin(cls, centre, _bin_body(client, centre, BIN_COLOURS[cls]))
                 for cls, centre in bin_centres().items())


def _bin_body(client: int, center: tuple[float, float], rgba) -> int:
    half, t, hz = BIN_INNER_M / 2, BIN_WALL_M / 2, BIN_HEIGHT_M / 2
    side = (t, half + 2 * t, hz)
    walls = [((half + t, 0, hz), side), ((-half - t, 0, hz), side),
             ((0, half + t, hz), (half, t, hz)), ((0, -half - t, hz), (half, t, hz)),
             ((0, 0, t), (half, half, t))]
    kw = {"physicsClientId": client}
    col = p.createCollisionShapeArray([p.GEOM_BOX] * 5, halfExtents=[w[1] for w in walls],
                                      collisionFramePositions=[w[0] for w in walls], **kw)
    vis = p.createVisualShapeArray([p.GEOM_BOX] * 5, halfExtents=[w[1] for w in walls],
                                   visualFramePositions=[w[0] for w in walls],
                                   rgbaColors=[rgba] * 5, **kw)
    return p.createMultiBody(0, col, vis, (*center, 0.0), **kw)
