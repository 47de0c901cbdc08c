"""Falls in transport: single-part missions of the light parts, and how far each held part
turned in the jaws while it was carried.

One mission per part and seed: the declutter mission with only that part on the floor, the
whole tree, retries on. For each run it counts the ``transport.drop`` failures the executive
logged and every other failure, and, from the simulator's truth (for scoring only), the largest
angle each held part turned through relative to the hand while the arm was at its carry height.

    python -m executive.experiments.held_parts [--mission M] [--ids A,B] [--seeds 1,2]
        [--workers W] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial.transform import Rotation

from ..pool import map_tasks
from ..skills.control import CARRY_LIFT_M

LIGHT_PARTS = ("hinge_1", "chip_pile_1", "cable_holder_1", "knob_1", "bolt_cluster_1", "clip_1")
"""The machine-shop parts of 3-10 g that fell in transport on the 12-trial declutter runs."""
DEFAULT_MISSION = "guard/missions/machine_shop_dexnet_mm.yaml"
AT_CARRY_HEIGHT_M = CARRY_LIFT_M - 0.01
"""Arm lift above which the hand counts as at its carry height."""
SAMPLE_STEPS = 8


@dataclass(frozen=True)
class HeldPartRun:
    mission: str
    part: str
    seed: int


def _turn_recorder(truth, carried: dict[int, float]):
    """Return a step observer that keeps, per held body, the largest angle it turned through
    relative to the hand since the jaws took it, while the hand was at its carry height."""
    start: dict[int, np.ndarray] = {}

    def observe(step: int) -> None:
        if step % SAMPLE_STEPS:
            return
        held = set(truth.held_objects())
        for body in list(start):
            if body not in held:
                del start[body]
        tcp = truth.tcp_transform()[:3, :3]
        for body in held:
            relative = tcp.T @ truth.object_rotation(body)
            first = start.setdefault(body, relative)
            if truth.arm_lift() > AT_CARRY_HEIGHT_M:
                angle = float(np.linalg.norm(Rotation.from_matrix(first.T @ relative).as_rotvec()))
                carried[body] = max(carried.get(body, 0.0), angle)

    return observe


def run_part(task: HeldPartRun) -> dict:
    """Return one single-part mission's grip forces, falls, other failures and largest carried
    turn (rad)."""
    from ..mission import load_mission
    from ..runner import RunOptions, run_mission

    mission = load_mission(task.mission)
    mission = replace(mission, world=replace(mission.world, ids=(task.part,)))
    carried: dict[int, float] = {}

    def on_scene(truth, bodies: Sequence[int]) -> None:
        truth.every_step(_turn_recorder(truth, carried))

    run = run_mission(mission, RunOptions(seed=task.seed, on_scene=on_scene))
    stages = run.log.stages()
    kinds = [r["failure"]["kind"] for r in stages if r.get("outcome") == "failure"]
    forces = sorted({r["signals"]["grip_force_n"] for r in stages
                     if r["stage"] == "grasp" and "grip_force_n" in r.get("signals", {})})
    return {"part": task.part, "seed": task.seed, "grip_forces_n": forces,
            "transport_drops": kinds.count("transport.drop"),
            "other_failures": [k for k in kinds if k not in ("transport.drop", "perceive.empty")],
            "max_carried_turn_rad": round(max(carried.values(), default=0.0), 3)}


def summarise(rows: Sequence[dict]) -> dict:
    """Return the totals over runs: falls, other failures, the median and largest turn."""
    turns = [r["max_carried_turn_rad"] for r in rows]
    return {"runs": len(rows), "transport_drops": sum(r["transport_drops"] for r in rows),
            "other_failures": sum(len(r["other_failures"]) for r in rows),
            "median_carried_turn_rad": statistics.median(turns) if turns else None,
            "max_carried_turn_rad": max(turns, default=None), "per_run": list(rows)}


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m executive.experiments.held_parts",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--mission", default=DEFAULT_MISSION)
    parser.add_argument("--ids", default=",".join(LIGHT_PARTS))
    parser.add_argument("--seeds", default="1,2")
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    tasks = [HeldPartRun(args.mission, part, int(seed))
             for seed in args.seeds.split(",") for part in args.ids.split(",")]
    summary = summarise(map_tasks(run_part, tasks, args.workers, progress="single-part missions"))
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    median, largest = summary["median_carried_turn_rad"], summary["max_carried_turn_rad"]
    print(f"{summary['runs']} runs: {summary['transport_drops']} transport.drop, "
          f"{summary['other_failures']} other failures, carried turn median "
          f"{median if median is None else round(median, 3)} rad, largest {largest} rad")
    for row in summary["per_run"]:
        print(f"  {row['part']:16s} seed {row['seed']:3d}: {row['transport_drops']} drops, "
              f"turn {row['max_carried_turn_rad']:.3f} rad, other {row['other_failures']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
