"""The declutter benchmark: one mission over several seeds, as a map over seeded runs."""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from ..faults import FaultSpec
from ..pool import map_tasks


@dataclass(frozen=True)
class DeclutterTask:
    """One run: a mission file, a seed, faults to add."""

    mission_path: str
    seed: int
    inject: tuple[FaultSpec, ...] = ()
    realities: tuple[str, ...] = ()
    """Reality files replacing the mission's own list; empty keeps it."""


def run_one(task: DeclutterTask) -> dict:
    """Return the summary of one seeded run of the mission."""
    from ..mission import load_mission
    from ..runner import RunOptions, run_mission

    started = time.perf_counter()
    mission = load_mission(task.mission_path)
    if task.realities:
        mission = replace(mission, world=replace(mission.world, reality=task.realities))
    run = run_mission(mission, RunOptions(seed=task.seed, inject=task.inject))
    r = run.report
    return {"seed": task.seed, "status": r["status"], "objects": len(r["objects"]),
            "placed_correct": r["placed_correct"], "placed_wrong": r["placed_wrong"],
            "attempts": r["attempts"], "failures_by_kind": r["failures_by_kind"],
            "wall_s": time.perf_counter() - started, "sim_s": r["sim_time_s"],
            "tick_overhead_ms": r["tick_overhead_ms"],
            "attempts_per_object": [o["attempts"] for o in r["objects"]]}


def declutter_bench(mission_path: str, seeds: list[int], workers: int = 1,
                    inject: tuple[FaultSpec, ...] = (), realities: tuple[str, ...] = ()) -> dict:
    """Return per-seed summaries and their medians and means; ``realities`` (files) replace
    the mission's reality when given."""
    runs = map_tasks(run_one, [DeclutterTask(mission_path, s, inject, tuple(realities))
                               for s in seeds], workers=workers, progress="missions")
    correct = [r["placed_correct"] for r in runs]
    return {"mission": mission_path, "runs": runs,
            "mean_placed_correct": float(np.mean(correct)),
            "min_placed_correct": int(np.min(correct)),
            "median_wall_s": float(np.median([r["wall_s"] for r in runs])),
            "median_tick_overhead_ms": float(np.median([r["tick_overhead_ms"] for r in runs]))}
