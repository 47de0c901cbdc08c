"""A picture of the grasp experiment: every benchmark object seen from above, with the grasp
each policy chose on its first attempt.

Each object is set down where its first attempt placed it, alone on a bare floor, and drawn by
a perfect camera 0.45 m above it; every policy's grasp is drawn over it as its jaw line (as
wide as the jaws opened) with a dot at the grasp point, green where the trial succeeded and
red where it failed. Rows are objects, grouped by level; columns are policies. The trials
share their seeds across policies, so each row shows one placement.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import cv2
import numpy as np

from ..robot.camera import Intrinsics, project
from ..world.catalogue.objects import by_id
from ..world.oracle.heap import Heap, look_at

TILE = Intrinsics(240, 240, 330.0, 330.0, 119.5, 119.5)
"""A 240 px tile spanning about 0.33 m at 0.45 m."""
HEIGHT_M = 0.45
CAPTION_PX = 22
GOOD, BAD = (40, 200, 40), (40, 40, 230)


def grasp_picture(trials: Sequence[dict], policies: Sequence[str], out: Path) -> Path:
    """Draw the first attempt of every object and policy in ``trials`` (the bench's records)
    and write it to ``out`` (any image suffix cv2 writes); return ``out``.

    Raises ValueError when no trial is a first attempt or cv2 cannot write ``out``.
    """
    first = {(t["object"], t["policy"]): t for t in trials if t["attempt"] == 0}
    objects = list(dict.fromkeys(t["object"] for t in trials if t["attempt"] == 0))
    if not objects:
        raise ValueError("no first attempt to draw")
    rows = []
    for level in sorted({by_id(o).level for o in objects}):
        rows.append(_banner(f"level {level}", len(policies)))
        for object_id in (o for o in objects if by_id(o).level == level):
            trial = next(first[(object_id, p)] for p in policies if (object_id, p) in first)
            picture, T = _seen_from_above(object_id, trial["place"])
            tiles = [_tile(picture, T, first.get((object_id, p)), object_id, p) for p in policies]
            rows.append(np.hstack(tiles))
    image = np.vstack(rows)
    out.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(out), image):
        raise ValueError(f"{out}: cannot write an image there")
    return out


def _seen_from_above(object_id: str, place: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    """Return the BGR picture of the object alone at ``place`` (x, y, yaw) and the camera.

    The object is set down at the heap's origin turned by the yaw, and the camera shifted by
    the same amount, so the grasps' world coordinates project as they were planned.
    """
    x, y, yaw = place
    with Heap([by_id(object_id)], np.random.default_rng(0), settle_s=0.5,
              placements=[(0.0, 0.0, yaw)]) as heap:
        rgb = heap.picture(look_at(np.array([0.0, 0.0, HEIGHT_M]), np.zeros(3)), TILE)
    T = look_at(np.array([x, y, HEIGHT_M]), np.array([x, y, 0.0]))
    return cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR), T


def _tile(picture: np.ndarray, T: np.ndarray, trial: dict | None, object_id: str,
          policy: str) -> np.ndarray:
    """Return one tile: the picture with ``trial``'s grasp drawn and a caption."""
    tile = picture.copy()
    caption = f"{policy}: no trial"
    if trial is not None:
        caption = f"{policy}: {trial['result']}"
        grasp = trial.get("grasp")
        if grasp is not None:
            _draw_grasp(tile, T, grasp, GOOD if trial["result"] == "success" else BAD)
    banner = np.full((CAPTION_PX, tile.shape[1], 3), 255, np.uint8)
    cv2.putText(banner, f"{object_id}  {caption}"[:40], (4, 15), cv2.FONT_HERSHEY_SIMPLEX, 0.38,
                (0, 0, 0), 1, cv2.LINE_AA)
    framed = np.vstack([banner, tile])
    framed[:, -1] = 128
    return framed


def _draw_grasp(tile: np.ndarray, T: np.ndarray, grasp: dict, colour: tuple) -> None:
    """Draw a grasp record (``GraspCandidate.as_dict``) on ``tile`` seen from camera ``T``."""
    centre = np.array([grasp["x"], grasp["y"], grasp["z"]])
    axis = np.array([np.cos(grasp["theta"]), np.sin(grasp["theta"]), 0.0])
    half = grasp["width_m"] / 2
    world = np.array([centre - axis * half, centre + axis * half, centre])
    camera = (np.linalg.inv(T) @ np.column_stack([world, np.ones(3)]).T).T[:, :3]
    uv = project(camera, TILE).round().astype(int)
    cv2.line(tile, tuple(uv[0]), tuple(uv[1]), colour, 2, cv2.LINE_AA)
    for end in uv[:2]:
        cv2.circle(tile, tuple(end), 5, colour, 2, cv2.LINE_AA)
    cv2.circle(tile, tuple(uv[2]), 3, colour, -1, cv2.LINE_AA)


def _banner(text: str, columns: int) -> np.ndarray:
    """Return a grey strip across ``columns`` tiles naming a level."""
    strip = np.full((26, TILE.width * columns, 3), 225, np.uint8)
    cv2.putText(strip, text, (6, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (0, 0, 0), 1, cv2.LINE_AA)
    return strip
