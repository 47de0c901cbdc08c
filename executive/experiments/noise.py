"""Dex-Net MM Sect. IV-A: depth noise across the image, measured as the paper measured it.

24 identical boxes are laid on the floor in a 5 x 5 grid that spans the camera image (less the
bottom-centre place, which the robot's own base hides); 30 depth
frames are read; each pixel's standard deviation over the frames is taken, and each box reports
the median over its top face. The box nearest the image centre gives sigma at the centre, the
four corner boxes give sigma at the corners.
"""

from __future__ import annotations

import cv2
import numpy as np

from ..robot.camera import Intrinsics
from ..skills.control import LOOK
from ..world.reality import Reality
from ..world.world import World

BOX_HALF_M = 0.02
GRID = (5, 5)
PAPER_MM = {"sigma_center_mm": 2.0, "sigma_corner_mm": 10.0}


def _floor_point(world: World, u: float, v: float) -> np.ndarray:
    """Return where the camera ray through pixel (u, v) meets the floor (true camera pose)."""
    k: Intrinsics = world.intrinsics
    T = world.truth.camera_pose()
    ray = T[:3, :3] @ np.array([(u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0])
    origin = T[:3, 3]
    return origin + ray * (BOX_HALF_M * 2 - origin[2]) / ray[2]


def _place_boxes(world: World) -> list[tuple[int, tuple[float, float]]]:
    k = world.intrinsics
    us = np.linspace(0.04, 0.96, GRID[0]) * k.width
    vs = np.linspace(0.05, 0.86, GRID[1]) * k.height
    centres, pixels = [], []
    for row, v in enumerate(vs):
        for col, u in enumerate(us):
            if row == GRID[1] - 1 and col == GRID[0] // 2:
                continue
            x, y, _ = _floor_point(world, u, v)
            centres.append((x, y, BOX_HALF_M))
            pixels.append((float(u), float(v)))
    bodies = world.add_fixed_boxes(BOX_HALF_M, centres, (0.2, 0.5, 0.8, 1))
    return list(zip(bodies, pixels, strict=True))


def depth_noise_study(reality: Reality, frames: int = 30, seed: int = 0) -> dict:
    """Return sigma (mm) at the image centre and corners, per box, and the paper's figures."""
    with World(seed=seed, reality=reality) as world:
        world.move_joints(LOOK)
        boxes = _place_boxes(world)
        stack, seg = [], None
        for _ in range(frames):
            frame = world.capture()
            stack.append(frame.depth_m)
            seg = frame.segmentation
            world.wait(2.0)  # the paper read frames at 0.5 Hz
        depth = np.stack(stack)
    sigma_px = np.std(depth, axis=0) * 1e3
    per_box = []
    for body, (u, v) in boxes:
        mask = _top_face(seg == body)
        per_box.append({"u": u, "v": v, "sigma_mm": float(np.median(sigma_px[mask]))
                        if mask.any() else float("nan")})
    k = Intrinsics()
    r = np.array([np.hypot(b["u"] - k.cx, b["v"] - k.cy) for b in per_box])
    corners = np.argsort(r)[-4:]
    return {
        "sigma_center_mm": per_box[int(np.argmin(r))]["sigma_mm"],
        "sigma_corner_mm": float(np.mean([per_box[i]["sigma_mm"] for i in corners])),
        "paper": PAPER_MM,
        "frames": frames,
        "boxes": per_box,
    }


def _top_face(mask: np.ndarray) -> np.ndarray:
    """Return the inner part of a box's image region, away from its edges."""
    return cv2.erode(mask.astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool)

