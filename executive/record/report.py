"""The mission report: every object's fate, the counts, failures, recoveries and stage times.

Fates come from the truth at the end of the run: ``placed`` (in a bin), ``failed`` (attempted
and not in a bin, or lost off the workspace), ``left`` (never attempted, still on the floor).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence

import numpy as np

from ..robot.site import on_workspace
from ..world.world import World

TABLE_III_ROWS = {
    "segmentation": ("perceive", "choose"),
    "planning": ("plan",),
    "execution": ("align", "grasp", "verify"),
    "drop": ("transport", "drop"),
    "return": ("return",),
}
PAPER_TABLE_III_S = {"segmentation": 4.2, "planning": 2.6, "execution": 19.7, "drop": 22.9,
                     "return": 26.7}


def stage_totals(stage_records: Sequence[dict]) -> dict[str, dict[str, float]]:
    """Return, per stage, the robot seconds its records took in all (``total_s``: simulated
    motion plus measured compute, as the report's ``stage_times_s`` counts them) and how many
    records there were (``count``), from a trial log's stage records."""
    totals: dict[str, dict[str, float]] = {}
    for record in stage_records:
        row = totals.setdefault(record["stage"], {"total_s": 0.0, "count": 0})
        row["total_s"] += record["sim_s"] + record["compute_ms"] / 1e3
        row["count"] += 1
    return totals


def table_iii_rows(stage_seconds: Mapping[str, float], placed: int) -> dict[str, float]:
    """Return the seconds of each Table III row (``TABLE_III_ROWS``) per placed object, from the
    robot seconds spent in each stage in all; ``placed`` 0 counts as 1 (the row's total)."""
    per_object = max(placed, 1)
    return {row: sum(stage_seconds.get(s, 0.0) for s in stages) / per_object
            for row, stages in TABLE_III_ROWS.items()}


def build_report(mission, seed: int, world: World, bodies: Sequence[int], log,
                 context, status: str, truths: Sequence[dict]) -> dict:
    """Return the report of a finished run (see docs/missions.md for its fields); ``truths``
    holds the true object of each of the log's stage records, in order."""
    stage_records = log.stages()
    attempts = Counter(t.get("object") for r, t in zip(stage_records, truths, strict=True)
                       if r["stage"] == "grasp")
    failures = Counter(r["failure"]["kind"] for r in stage_records if r["outcome"] == "failure")
    objects = []
    for body in bodies:
        spec = world.truth.spec(body)
        found = world.truth.bin_of(body)
        tried = attempts.get(spec.id, 0)
        if found is not None:
            fate = "placed"
        elif tried or not on_workspace(world.truth.object_position(body)):
            fate = "failed"
        else:
            fate = "left"
        objects.append({"id": spec.id, "class": spec.cls, "level": spec.level, "fate": fate,
                        "bin": found.cls if found else None, "attempts": tried})
    placed = [o for o in objects if o["fate"] == "placed"]
    correct = [o for o in placed if o["class"] is None or o["bin"] == o["class"]]
    stage_means = {s: float(np.mean(v)) for s, v in context.stage_times.items()}
    table_iii = table_iii_rows({s: sum(v) for s, v in context.stage_times.items()},
                               len(placed))
    return {
        "mission": mission.name, "seed": seed, "status": status.lower(),
        "objects": objects,
        "placed_correct": len(correct), "placed_wrong": len(placed) - len(correct),
        "attempts": int(sum(attempts.values())),
        "failures_by_kind": dict(failures),
        "recoveries": dict(context.recovery.transitions),
        "stage_times_s": stage_means,
        "table_iii_s": {"ours_per_placed_object": table_iii, "paper": PAPER_TABLE_III_S},
        "sim_time_s": world.time_s,
    }
