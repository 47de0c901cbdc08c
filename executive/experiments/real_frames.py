"""Perception and planning on real frames against their published object masks.

For a folder of frames in gqcnn's layout (``color_N.png``, ``depth_N.npy``, ``segmask_N.png``,
an ``.intr`` and optionally a ``.tf`` file; ../shared/realframes/phoxi), each frame is perceived
as ``executive perceive`` does and, with ``--grasp``, planned on without a mask as ``executive
grasp plan`` does; the detections are scored against the published mask (the union of the
objects: it counts no instances).

    python -m executive.experiments.real_frames ../shared/realframes/phoxi [--grasp] [--json]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import cv2
import numpy as np

from ..skills.frame_perception import perceive_frame
from ..skills.grasping.depth_frame import sampling_region
from ..skills.grasping.policies import POLICIES
from ..skills.grasping.recorded import RecordedFrame, describe, read_frame

EDGE_PX = 4
"""A detection this near the image's edge counts as at the edge."""
NEAR_MASK_PX = 3
"""A detection is inside the published mask when half its pixels lie within this of it."""
MIN_OBJECT_PX = 1000
"""Parts of the published mask at least this large count as objects to find."""


def score(masks: list[np.ndarray], segmask: np.ndarray) -> dict:
    """Return how detections' ``masks`` agree with the published ``segmask`` (boolean): their
    count, how many lie inside it (half their pixels within NEAR_MASK_PX), outside it and at the
    image's edge, the share of the segmask they cover, and how many of its parts of
    MIN_OBJECT_PX or more they cover a fifth of."""
    size = 2 * NEAR_MASK_PX + 1
    near = cv2.dilate(segmask.astype(np.uint8), np.ones((size, size), np.uint8)) > 0
    h, w = segmask.shape
    inside = sum(int((m & near).sum() >= 0.5 * m.sum()) for m in masks)
    edge = 0
    for m in masks:
        v, u = np.nonzero(m)
        edge += int(u.min() < EDGE_PX or v.min() < EDGE_PX or u.max() >= w - EDGE_PX
                    or v.max() >= h - EDGE_PX)
    union = np.any(masks, axis=0) if masks else np.zeros_like(segmask)
    count, labels, stats, _ = cv2.connectedComponentsWithStats(segmask.astype(np.uint8))
    parts = [k for k in range(1, count) if stats[k, cv2.CC_STAT_AREA] >= MIN_OBJECT_PX]
    hit = sum(int((union & (labels == k)).sum() >= 0.2 * stats[k, cv2.CC_STAT_AREA])
              for k in parts)
    return {"detections": len(masks), "inside": inside, "outside": len(masks) - inside,
            "at_edge": edge, "coverage": round(float((union & segmask).sum() / segmask.sum()), 3),
            "mask_parts": len(parts), "mask_parts_found": hit}


def grasp_on(recorded: RecordedFrame, masks: list[np.ndarray], segmask: np.ndarray) -> dict:
    """Return where Dex-Net MM plans on ``recorded`` inside the detections ``masks`` (the whole
    frame when there are none): the chosen grasp's pixel and its distance (px) from the
    published ``segmask``. Raises NoGrasp when the planner finds none."""
    outline = np.any(masks, axis=0) if masks else None
    planner = POLICIES["dexnet_mm"].planner(0, None)
    region = None if outline is None else sampling_region(outline)
    chosen = planner.plan_frame(recorded.frame, region, outline=outline)[:1]
    u, v = describe(recorded.frame, chosen)[0]["pixel"]
    off = cv2.distanceTransform((~segmask).astype(np.uint8), cv2.DIST_L2, 3)
    return {"grasp_px": [u, v], "grasp_off_mask_px": round(float(off[int(round(v)),
                                                                      int(round(u))]), 1)}


def run(folder: Path, grasp: bool = False) -> list[dict]:
    """Return ``score`` (and with ``grasp``, ``grasp_on``) for every frame in ``folder``.
    Raises FrameError for a frame that cannot be read."""
    intr = next(folder.glob("*.intr"))
    pose = next(folder.glob("*.tf"), None)
    rows = []
    for depth in sorted(folder.glob("depth_*.npy")):
        n = depth.stem.split("_")[1]
        recorded = read_frame(depth, str(intr), folder / f"color_{n}.png", None, pose)
        seen = perceive_frame(recorded, None, np.random.default_rng(0))
        segmask = cv2.imread(str(folder / f"segmask_{n}.png"), cv2.IMREAD_GRAYSCALE) > 0
        masks = [d.mask for d in seen.detections]
        row = {"frame": n, **score(masks, segmask),
               "support_height_m": round(seen.floor_height_m, 4)}
        if grasp:
            row |= grasp_on(recorded, masks, segmask)
        rows.append(row)
    return rows


def main(argv: list[str] | None = None) -> int:
    """Print the figures of every frame in the folder given; return 0."""
    parser = argparse.ArgumentParser(prog="real_frames", description=__doc__.splitlines()[0])
    parser.add_argument("folder")
    parser.add_argument("--grasp", action="store_true", help="plan without a mask too")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    rows = run(Path(args.folder), args.grasp)
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    for r in rows:
        print(", ".join(f"{k} {v}" for k, v in r.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
