"""The simulator check that a perception change leaves the mission's detections as they were.

``record`` renders survey and close-up frames of machine-shop scenes (seeds nobody tuned on) and
stores the frames with the detections ``segment`` finds on them now; ``compare``, run after a
change, segments the stored frames again and reports, frame by frame, the detection counts, the
masks' IoU and the centroids' shifts against the stored ones. ``--settings recorded`` segments
with the recorded-frame settings instead (``--settings RULE`` with one of their rules alone), to
see what they would change in the simulator.

    python -m executive.experiments.perception_identity record --out before.npz
    python -m executive.experiments.perception_identity compare --before before.npz [--json]
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..robot.camera import Intrinsics
from ..robot.observation import Observation
from ..robot.site import workspace_bounds
from ..skills import control, perception
from ..skills.perception import segment
from ..skills.stages.perceive import CLOSE_TILT_DEG, survey_posture
from ..world.catalogue.scene import choose_machine_shop, scatter
from ..world.reality import load_reality, reality_path
from ..world.simulated_robot import SimulatedRobot
from ..world.world import World

SEEDS = tuple(range(500, 510))
"""Scenes nobody tuned perception on."""


def render(seed: int) -> list[tuple[str, Observation, np.ndarray]]:
    """Return the survey frame of the scene of ``seed`` and a close-up over its nearest object
    (name, observation, base xy); even seeds in the ``hsr`` reality, odd ones in ``workshop``."""
    reality = load_reality(reality_path("hsr" if seed % 2 == 0 else "workshop"))
    rng = np.random.default_rng(seed)
    frames = []
    with World(seed=seed, reality=reality) as world:
        scatter(world, choose_machine_shop(2, rng), rng)
        robot = SimulatedRobot(world)
        robot.move_joints(survey_posture())
        obs = robot.capture()
        base = robot.base_pose()[:2].copy()
        frames.append((f"{seed}/survey", obs, base))
        found = segment(obs, workspace_bounds(), base, np.random.default_rng(0))
        if found:
            xy = min(found, key=lambda d: float(np.hypot(*(d.centroid[:2] - base)))).centroid
            robot.move_joints(control.LOOK)
            control.align_cylinder(robot, np.asarray(xy[:2], dtype=float))
            robot.move_joints(survey_posture(CLOSE_TILT_DEG))
            frames.append((f"{seed}/close", robot.capture(), robot.base_pose()[:2].copy()))
    return frames


RULES = ("support", "support_extent", "border_px", "adaptive_colour", "split_step_m",
         "min_area_px")
"""The recorded-frame rules ``compare`` can turn on one at a time (``support`` is the RANSAC
settings: iterations, tilt and the support choice)."""


def settings_named(name: str) -> dict:
    """Return the ``segment`` keyword arguments for ``name``: "mission" (none: the way
    ``survey`` calls it), "recorded" (every recorded-frame rule) or one of RULES (that rule
    alone). Raises ValueError for another name."""
    if name == "mission":
        return {}
    if name == "recorded":
        return {"settings": perception.RECORDED}
    if name not in RULES:
        raise ValueError(f"unknown settings {name!r}: mission, recorded or {', '.join(RULES)}")
    fields = {"support": ("ransac_iterations", "level_cos", "support_share"),
              "adaptive_colour": ("adaptive_colour", "colour_minimum", "colour_margin")
              }.get(name, (name,))
    chosen = {f: getattr(perception.RECORDED, f) for f in fields}
    return {"settings": replace(perception.MISSION, **chosen)}


def detect(obs: Observation, base_xy: np.ndarray,
           settings: str = "mission") -> list[tuple[np.ndarray, np.ndarray]]:
    """Return each detection's (mask, centroid) on a frame, segmented with the settings named
    ``settings`` (``settings_named``)."""
    found = segment(obs, workspace_bounds(), base_xy, np.random.default_rng(0),
                    **settings_named(settings))
    return [(d.mask, d.centroid) for d in found]


def record(out: Path, seeds: tuple[int, ...] = SEEDS) -> int:
    """Render the frames, segment them and write both to ``out`` (.npz); return the number
    of frames."""
    blob: dict[str, np.ndarray] = {}
    names = []
    for seed in seeds:
        for name, obs, base in render(seed):
            key = name.replace("/", "_")
            names.append(name)
            k = obs.intrinsics
            blob |= {f"{key}.rgb": obs.rgb, f"{key}.depth": obs.depth_m,
                     f"{key}.pose": obs.T_world_camera, f"{key}.base": base,
                     f"{key}.k": np.array([k.width, k.height, k.fx, k.fy, k.cx, k.cy])}
            found = detect(obs, base)
            blob[f"{key}.masks"] = (np.array([m for m, _ in found]) if found
                                    else np.zeros((0, *obs.depth_m.shape), bool))
            blob[f"{key}.centroids"] = np.array([c for _, c in found]).reshape(-1, 3)
    blob["names"] = np.array(names)
    out.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(out, **blob)
    return len(names)


def _observation(stored, key: str) -> tuple[Observation, np.ndarray]:
    w, h, fx, fy, cx, cy = stored[f"{key}.k"]
    k = Intrinsics(int(w), int(h), float(fx), float(fy), float(cx), float(cy))
    return (Observation(stored[f"{key}.rgb"], stored[f"{key}.depth"], k, stored[f"{key}.pose"],
                        0.0), stored[f"{key}.base"])


def compare(before: Path, settings: str = "mission") -> dict:
    """Segment the frames stored in ``before`` again and return, per frame and in all, the
    detection counts before and after, the IoU of each stored mask with its best match now, and
    the matched centroids' shifts (m). Raises OSError or KeyError for a file ``record`` did not
    write."""
    stored = np.load(before)
    rows = []
    for name in stored["names"]:
        key = str(name).replace("/", "_")
        obs, base = _observation(stored, key)
        masks, centroids = stored[f"{key}.masks"], stored[f"{key}.centroids"]
        now = detect(obs, base, settings)
        ious, shifts = [], []
        for mask, centroid in zip(masks, centroids, strict=True):
            best = max(((np.sum(mask & m) / max(np.sum(mask | m), 1), c) for m, c in now),
                       key=lambda t: t[0], default=(0.0, None))
            ious.append(float(best[0]))
            if best[1] is not None:
                shifts.append(float(np.linalg.norm(best[1] - centroid)))
        identical = len(now) == len(masks) and all(
            np.array_equal(m, n) and np.array_equal(c, d)
            for m, c, (n, d) in zip(masks, centroids, now, strict=False))
        rows.append({"frame": str(name), "before": int(len(masks)), "after": len(now),
                     "min_iou": min(ious, default=1.0),
                     "max_centroid_shift_m": max(shifts, default=0.0),
                     "identical": bool(identical)})
    return {"frames": len(rows), "identical_frames": sum(r["identical"] for r in rows),
            "detections_before": sum(r["before"] for r in rows),
            "detections_after": sum(r["after"] for r in rows),
            "min_iou": min((r["min_iou"] for r in rows), default=1.0),
            "max_centroid_shift_m": max((r["max_centroid_shift_m"] for r in rows), default=0.0),
            "rows": rows}


def main(argv: list[str] | None = None) -> int:
    """Run ``record`` or ``compare``; return 0, or 1 when ``compare`` finds a difference."""
    parser = argparse.ArgumentParser(prog="perception_identity", description=__doc__)
    verbs = parser.add_subparsers(dest="verb", required=True)
    rec = verbs.add_parser("record")
    rec.add_argument("--out", required=True)
    cmp_ = verbs.add_parser("compare")
    cmp_.add_argument("--before", required=True)
    cmp_.add_argument("--settings", choices=("mission", "recorded", *RULES), default="mission")
    cmp_.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    if args.verb == "record":
        print(f"{record(Path(args.out))} frames written to {args.out}")
        return 0
    result = compare(Path(args.before), args.settings)
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        for r in result["rows"]:
            print(f"{r['frame']:>12}: {r['before']:2d} -> {r['after']:2d} detections, "
                  f"min IoU {r['min_iou']:.3f}, centroid shift "
                  f"{1e3 * r['max_centroid_shift_m']:.1f} mm"
                  f"{'' if r['identical'] else '  (differs)'}")
        print(f"{result['identical_frames']}/{result['frames']} frames identical; "
              f"{result['detections_before']} -> {result['detections_after']} detections; "
              f"min IoU {result['min_iou']:.3f}")
    return 0 if result["identical_frames"] == result["frames"] else 1


if __name__ == "__main__":
    sys.exit(main())
