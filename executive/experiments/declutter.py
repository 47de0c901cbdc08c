"""The declutter benchmark: Dex-Net MM's protocol of Sect. V-B, one mission over seeded trials.

Each trial is the mission as its file says (``missions/machine_shop.yaml``: ten machine-shop
objects, two per class, drawn from the 40 with the trial's seed and singulated on the 1.2 m
workspace; the full tree, retries on); trial ``i`` of ``--trials N --seed S`` runs on seed
``S + i - 1``. The benchmark scores the trials against the truth and reports them the paper's
way: objects placed, grasp attempts, grasp success per class (Table II, left), bin true and
false positives (Table II, right), seconds per placed object (Table III), and the failure mode
of every failed grasp attempt and of every object not placed right
(``declutter_failures``). ``docs/declutter.md`` describes the command and every key.
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..configfile import MAX_SEED, MAX_SEEDS
from ..faults import FaultSpec
from ..pool import map_tasks
from ..record.report import PAPER_TABLE_III_S, stage_totals, table_iii_rows
from ..robot.site import CLASSES
from .declutter_failures import MODES, classify_trial

DEFAULT_TRIALS = 12
"""The paper's 12 trials of 10 objects."""

Z_95 = 1.96
"""The normal quantile of a two-sided 95 % interval."""

PAPER_TABLE_II: dict[str, dict] = {
    "tool": {"success_rate": 0.960, "plus_minus": 0.077, "tp": 21, "fp": 0},
    "tube": {"success_rate": 0.923, "plus_minus": 0.102, "tp": 24, "fp": 2},
    "box": {"success_rate": 1.000, "plus_minus": 0.0, "tp": 24, "fp": 0},
    "3d_print": {"success_rate": 0.774, "plus_minus": 0.147, "tp": 24, "fp": 1},
    "scrap": {"success_rate": 0.923, "plus_minus": 0.102, "tp": 24, "fp": 0},
}
"""Dex-Net MM Table II (real HSR, 12 trials x 10 objects, 24 per class): grasp success with
the printed +-, and the bin's true and false positives."""

PAPER_ATTEMPTS_PER_CLASS = {"tool": 25, "tube": 26, "box": 24, "3d_print": 31, "scrap": 26}
"""Grasp attempts per class, reconstructed: 24 successes each over these reproduce every
printed rate, and the printed +- is 1.96 sqrt(p(1-p)/n) with them (a 95 % half-width, not the
SE). They sum to 132, where the paper's text says 135 attempts."""

PAPER = {
    "trials": 12, "objects": 120, "placed_correct": 117, "attempts": 135,
    "successful_grasps": 120, "grasp_success": 120 / 135,
    "per_class": {
        cls: {**row, "attempts": PAPER_ATTEMPTS_PER_CLASS[cls], "successful_grasps": 24,
              "se": row["plus_minus"] / Z_95}
        for cls, row in PAPER_TABLE_II.items()},
    "bins": {cls: {"tp": row["tp"], "fp": row["fp"]} for cls, row in PAPER_TABLE_II.items()},
    "table_iii_s": PAPER_TABLE_III_S,
}
"""Dex-Net MM's declutter figures (Sect. V-B, Tables II and III)."""


@dataclass(frozen=True)
class DeclutterTask:
    """One run: a mission file, a seed, faults to add."""

    mission_path: str
    seed: int
    inject: tuple[FaultSpec, ...] = ()
    realities: tuple[str, ...] = ()
    """Reality files replacing the mission's own list; empty keeps it."""
    trial: int = 1
    """The trial's number in the benchmark, from 1."""


def trial_seeds(trials: int, first: int = 1) -> list[int]:
    """Return the seeds of ``trials`` trials from seed ``first``: trial i runs on
    ``first + i - 1``. Raises ValueError when ``trials`` is not 1 to MAX_SEEDS or the last seed
    would pass MAX_SEED."""
    if not 1 <= trials <= MAX_SEEDS:
        raise ValueError(f"{trials} trials: give 1 to {MAX_SEEDS}")
    if first + trials - 1 > MAX_SEED:
        raise ValueError(f"{trials} trials from seed {first} end past the last seed, "
                         f"{MAX_SEED}")
    return [first + i for i in range(trials)]


class _TruthNotes:
    """Notes ground truth beside each stage record as the runner files it, for the failure
    rules (``declutter_failures``): on a ``plan`` or ``align`` record the true [bottom, top]
    (``object_z_m``) and footprint ([x_min, y_min, x_max, y_max], ``object_xy_m``) of the
    object it is about, which still stands where the grasp will meet it; on a ``grasp`` record
    where the grasp point truly stands (``tcp_xy_m``)."""

    def __init__(self) -> None:
        self.truth = None
        self.bodies: dict[str, int] = {}
        self.extra: list[dict] = []

    def on_scene(self, truth, bodies: Sequence[int]) -> None:
        self.truth = truth
        self.bodies = {truth.spec(b).id: b for b in bodies}

    def on_record(self, entry: dict) -> None:
        if entry.get("type") != "stage":
            return
        extra: dict = {}
        body = self.bodies.get((entry.get("truth") or {}).get("object"))
        if entry["stage"] in ("plan", "align") and body is not None and self.truth is not None \
                and body in self.truth.bodies():
            lo, hi = self.truth.object_aabb(body)
            extra["object_z_m"] = [float(lo[2]), float(hi[2])]
            extra["object_xy_m"] = [float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])]
        if entry["stage"] == "grasp" and self.truth is not None:
            extra["tcp_xy_m"] = [float(v) for v in self.truth.tcp_transform()[:2, 3]]
        self.extra.append(extra)

    def merged(self, records: Sequence[dict]) -> list[dict]:
        """Return ``records`` (the log's stage records, in order) with the notes added."""
        return [{**r, "truth": {**(r.get("truth") or {}), **e}}
                for r, e in zip(records, self.extra, strict=True)]


def run_one(task: DeclutterTask) -> dict:
    """Return the summary of one seeded run of the mission, scored against the truth.

    Raises ModelFileError when a model file cannot be read (as ``run_mission``).
    """
    from ..mission import load_mission
    from ..runner import RunOptions, run_mission

    started = time.perf_counter()
    mission = load_mission(task.mission_path)
    if task.realities:
        mission = replace(mission, world=replace(mission.world, reality=task.realities))
    notes = _TruthNotes()
    run = run_mission(mission, RunOptions(seed=task.seed, inject=task.inject,
                                          on_scene=notes.on_scene,
                                          on_record=notes.on_record))
    return summarise_trial(run.report, notes.merged(run.log.stages()), task.trial,
                           time.perf_counter() - started)


def bin_counts(objects: Sequence[dict]) -> dict[str, dict[str, int]]:
    """Return, per class bin, ``tp`` (objects of its class in it) and ``fp`` (objects of another
    class in it), from report objects; objects without a class count in neither."""
    bins = {cls: {"tp": 0, "fp": 0} for cls in CLASSES}
    for o in objects:
        if o.get("bin") is None or o.get("class") is None:
            continue
        row = bins.setdefault(o["bin"], {"tp": 0, "fp": 0})
        row["tp" if o["bin"] == o["class"] else "fp"] += 1
    return bins


def summarise_trial(report: dict, records: Sequence[dict], trial: int = 1,
                    wall_s: float = 0.0) -> dict:
    """Return one trial's summary from its run report and its stage records (in order, each
    with ``truth``): the counts, its grasp attempts and failure events with their modes, every
    object with its fate and mode (``declutter_failures.classify_trial``), the bins' true and
    false positives, and the robot seconds per stage and per Table III row in all."""
    modes = classify_trial(report["objects"], records)
    totals = stage_totals(records)
    placed = sum(o["fate"] == "placed" for o in report["objects"])
    stage_seconds = {s: t["total_s"] for s, t in totals.items()}
    return {"trial": trial, "seed": report["seed"], "status": report["status"],
            "objects": len(report["objects"]),
            "placed_correct": report["placed_correct"], "placed_wrong": report["placed_wrong"],
            "attempts": report["attempts"], "failures_by_kind": report["failures_by_kind"],
            "wall_s": wall_s, "sim_s": report["sim_time_s"],
            "tick_overhead_ms": report.get("tick_overhead_ms", 0.0),
            "attempts_per_object": [o["attempts"] for o in report["objects"]],
            "successful_grasps": sum(g["success"] for g in modes["grasps"]),
            "placed": placed, "bins": bin_counts(report["objects"]),
            "stage_totals_s": totals,
            "table_iii_totals_s": table_iii_rows(stage_seconds, 1),
            "grasps": modes["grasps"], "events": modes["events"],
            "object_fates": modes["objects"]}


def rate(successes: int, attempts: int) -> dict:
    """Return ``success_rate`` (None without attempts), its standard error ``se`` =
    sqrt(p(1-p)/n) and ``ci95`` = 1.96 se (the paper's +-), with the counts."""
    if attempts == 0:
        return {"attempts": 0, "successful_grasps": 0, "success_rate": None, "se": None,
                "ci95": None}
    p = successes / attempts
    se = float(np.sqrt(p * (1 - p) / attempts))
    return {"attempts": attempts, "successful_grasps": successes, "success_rate": p,
            "se": se, "ci95": Z_95 * se}


def aggregate(runs: Sequence[dict], mission: str = "") -> dict:
    """Return the benchmark's figures over trial summaries (``summarise_trial``): the counts,
    ``per_class`` grasp success, ``bins``, ``table_iii_s``, ``stage_times_s``, ``failures``,
    the paper's figures beside (``paper``), the medians and means of the runs, and ``runs``.

    Raises ValueError when ``runs`` is empty or an object not placed right has no mode (the
    rules account for every one).
    """
    if not runs:
        raise ValueError("no trial to aggregate")
    grasps = [g for r in runs for g in r["grasps"]]
    classes = list(CLASSES) + sorted({g["class"] for g in grasps if g["class"] is not None}
                                     - set(CLASSES))
    per_class = {cls: rate(sum(g["success"] for g in grasps if g["class"] == cls),
                           sum(g["class"] == cls for g in grasps)) for cls in classes}
    bins: dict[str, dict[str, int]] = {}
    for r in runs:
        for cls, row in r["bins"].items():
            total = bins.setdefault(cls, {"tp": 0, "fp": 0})
            total["tp"] += row["tp"]
            total["fp"] += row["fp"]
    placed = sum(r["placed"] for r in runs)
    table_iii = {row: sum(r["table_iii_totals_s"][row] for r in runs) / max(placed, 1)
                 for row in PAPER_TABLE_III_S}
    stage_s: Counter = Counter()
    stage_n: Counter = Counter()
    for r in runs:
        for stage, t in r["stage_totals_s"].items():
            stage_s[stage] += t["total_s"]
            stage_n[stage] += t["count"]
    correct = [r["placed_correct"] for r in runs]
    return {"mission": mission, "trials": len(runs), "seeds": [r["seed"] for r in runs],
            "placed_correct": int(sum(correct)),
            "placed_wrong": int(sum(r["placed_wrong"] for r in runs)),
            "objects": int(sum(r["objects"] for r in runs)),
            "attempts": int(sum(r["attempts"] for r in runs)),
            "grasp_success": rate(sum(g["success"] for g in grasps), len(grasps)),
            "per_class": per_class, "bins": bins,
            "table_iii_s": {"ours_per_placed_object": table_iii, "paper": PAPER_TABLE_III_S},
            "stage_times_s": {s: stage_s[s] / stage_n[s] for s in stage_s},
            "failures": failures(runs), "paper": PAPER, "runs": list(runs),
            "mean_placed_correct": float(np.mean(correct)),
            "min_placed_correct": int(np.min(correct)),
            "median_wall_s": float(np.median([r["wall_s"] for r in runs])),
            "median_tick_overhead_ms": float(np.median([r["tick_overhead_ms"] for r in runs]))}


def failures(runs: Sequence[dict]) -> dict:
    """Return the failure modes over trial summaries: counts per mode of failed grasp attempts
    (``grasp_attempts``), of objects not placed right (``objects``) and of every failure about an
    object (``events``), failures by kind, and the lists (``failed_attempts``,
    ``not_placed_right``), each entry with its trial and seed.

    Raises ValueError when an object not placed right has no mode.
    """
    def where(run: dict, row: dict) -> dict:
        return {"trial": run["trial"], "seed": run["seed"], **row}

    failed = [where(r, g) for r in runs for g in r["grasps"] if not g["success"]]
    wrong = [where(r, o) for r in runs for o in r["object_fates"] if o["mode"] is not None]
    unplaced = sum(r["objects"] - r["placed_correct"] for r in runs)
    if len(wrong) != unplaced:
        raise ValueError(f"{unplaced} objects are not in the bin of their class but "
                         f"{len(wrong)} have a failure mode")
    by_kind: Counter = Counter()
    for r in runs:
        by_kind.update(r["failures_by_kind"])

    def count(rows: Sequence[dict]) -> dict[str, int]:
        """Return the rows per mode, in the order of MODES; a row without one counts as
        ``unclassified``."""
        tally = Counter(row["mode"] or "unclassified" for row in rows)
        return {m: tally[m] for m in [*MODES, "unclassified"] if tally[m]}

    return {"grasp_attempts": count(failed), "objects": count(wrong),
            "events": count([where(r, e) for r in runs for e in r["events"]]),
            "by_kind": dict(by_kind), "failed_attempts": failed, "not_placed_right": wrong}


def declutter_bench(mission_path: str, seeds: list[int], workers: int = 1,
                    inject: tuple[FaultSpec, ...] = (), realities: tuple[str, ...] = ()) -> dict:
    """Run the mission once per seed (trial i on ``seeds[i - 1]``) and return ``aggregate`` of
    the trials; ``realities`` (files) replace the mission's reality when given.

    Raises ModelFileError when a model file cannot be read.
    """
    tasks = [DeclutterTask(mission_path, s, inject, tuple(realities), i)
             for i, s in enumerate(seeds, start=1)]
    runs = map_tasks(run_one, tasks, workers=workers, progress="declutter trials")
    return aggregate(runs, mission_path)
