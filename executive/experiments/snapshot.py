"""A picture of the workspace as the robot sees it: RGB, depth and segmentation side by side."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from ..robot.site import WORKSPACE_CENTER_XY
from ..skills.control import LOOK
from ..world.camera import Frame
from ..world.catalogue.scene import choose_machine_shop, scatter
from ..world.reality import Reality
from ..world.world import World

VIEW_OFFSET_M = 0.46
"""How far behind the point at the image centre the base stands in the look posture."""


def compose(frame: Frame) -> np.ndarray:
    """Return one BGR picture: the colour image, depth (near bright) and segmentation."""
    rgb = cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2BGR)
    valid = frame.depth_m > 0
    lo, hi = (np.percentile(frame.depth_m[valid], (1, 99)) if valid.any() else (0.0, 1.0))
    scaled = np.clip((hi - frame.depth_m) / max(hi - lo, 1e-6), 0, 1)
    depth = cv2.applyColorMap((scaled * 255).astype(np.uint8), cv2.COLORMAP_TURBO)
    depth[~valid] = 0
    palette = np.random.default_rng(7).integers(40, 255, size=(4096, 3), dtype=np.uint8)
    seg = palette[np.mod(frame.segmentation, 4096)]
    seg[frame.segmentation < 0] = 0
    panels = [rgb, depth, seg]
    for panel, label in zip(panels, ("RGB", "depth", "segmentation"), strict=True):
        cv2.putText(panel, label, (10, 28), cv2.FONT_HERSHEY_SIMPLEX, 0.8, (255, 255, 255), 2)
    return np.hstack(panels)


def snapshot(out: Path, reality: Reality, seed: int = 0, per_class: int = 2) -> dict:
    """Render a machine-shop scene from the robot's look posture and write it to ``out``.

    Returns what was drawn. Raises OSError when the file cannot be written.
    """
    with World(seed=seed, reality=reality) as world:
        rng = np.random.default_rng(seed)
        specs = choose_machine_shop(per_class, rng)
        scatter(world, specs, rng)
        world.teleport_base((WORKSPACE_CENTER_XY[0] - VIEW_OFFSET_M, WORKSPACE_CENTER_XY[1], 0.0))
        world.move_joints(LOOK)
        frame = world.capture()
    picture = compose(frame)
    out.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(out), picture):
        raise OSError(f"cannot write image '{out}'")
    return {"out": str(out), "objects": [s.id for s in specs],
            "width": picture.shape[1], "height": picture.shape[0]}
