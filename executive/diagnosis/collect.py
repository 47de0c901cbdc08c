"""Collecting "real" data: N seeded missions in a given reality, one trial log each, the truth
kept apart.

The logs are what a physical robot would write: no seed, no ground truth. What only the
simulation knows (the seed, the reality's effects and parameters, where each object really
stood, which object each record was about, how each object ended) goes to ``DIR/truth/``, one
file per trial, for scoring a diagnosis afterwards; the diagnosis itself never opens it.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from ..pool import map_tasks

Layout = tuple[tuple[str, float, float, float], ...]

TRUTH_DIR = "truth"


@dataclass(frozen=True)
class CollectTask:
    """One trial: the mission file, its reality files, its seed, its index and where to write."""

    mission_path: str
    realities: tuple[str, ...]
    seed: int
    index: int
    out: str
    layout: tuple[tuple[str, float, float, float], ...] | None = None
    """Lay the scene out so (catalogue id, x, y, yaw) instead of drawing it."""


def trial_name(index: int) -> str:
    """Return the file stem of trial ``index`` (from 1): the same for its log and its truth."""
    return f"trial_{index:04d}"


def collect_one(task: CollectTask) -> dict:
    """Run one trial; write its log and truth files; return a one-line summary of it."""
    from ..mission import load_mission
    from ..runner import RunOptions, run_mission
    from ..world.reality import load_reality

    mission = load_mission(task.mission_path)
    if task.realities:
        mission = replace(mission, world=replace(mission.world, reality=task.realities))
    out = Path(task.out)
    name = trial_name(task.index)
    records: list[dict] = []
    scene: list[dict] = []

    def on_scene(truth, bodies) -> None:
        for body in bodies:
            spec = truth.spec(body)
            scene.append({"object": spec.id, "class": spec.cls,
                          "position": [round(float(v), 5) for v in truth.object_position(body)]})

    run = run_mission(mission, RunOptions(seed=task.seed, log_path=str(out / f"{name}.jsonl"),
                                          log_truth=False, on_truth=records.append,
                                          on_scene=on_scene, layout=task.layout))
    reality = load_reality(mission.world.reality)
    truth = {"trial": name, "seed": task.seed, "mission": task.mission_path,
             "reality_files": list(mission.world.reality),
             "effects": [{"type": n, "params": e.params}
                         for n, e in zip(reality.names, reality.effects, strict=True)],
             "scene": scene, "record_truth": records,
             "objects": run.report["objects"], "placed_correct": run.report["placed_correct"]}
    (out / TRUTH_DIR / f"{name}.json").write_text(json.dumps(truth, indent=1))
    return {"trial": name, "placed_correct": run.report["placed_correct"],
            "objects": len(run.report["objects"]), "attempts": run.report["attempts"]}


def collect(mission_path: str, realities: tuple[str, ...], trials: int, seed: int, out: Path,
            workers: int = 1, layouts: Sequence[Layout] | None = None) -> dict:
    """Run ``trials`` missions on seeds ``seed`` .. ``seed + trials - 1`` in ``realities`` (the
    whole reality: they replace the mission's own list; empty keeps it); return a summary.
    With ``layouts`` (one per trial), trial i's scene is laid out as ``layouts[i]``."""
    (out / TRUTH_DIR).mkdir(parents=True, exist_ok=True)
    tasks = [CollectTask(mission_path, tuple(realities), seed + i, i + 1, str(out),
                         layouts[i] if layouts is not None else None)
             for i in range(trials)]
    runs = map_tasks(collect_one, tasks, workers=workers, progress="trials")
    return {"out": str(out), "trials": runs,
            "placed_correct": sum(r["placed_correct"] for r in runs),
            "objects": sum(r["objects"] for r in runs),
            "attempts": sum(r["attempts"] for r in runs)}
