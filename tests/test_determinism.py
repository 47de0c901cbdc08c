"""One seed fixes a run, across processes: ``bench declutter`` gives the same figures with one
worker (trials in this process) as with two (trials in a pool's processes, started from
another process). The trial logs' part is ``tests/test_trial_log.py``: ``collect`` writes the
same logs with one worker and with two.

Only wall-clock fields may differ; they are named here:

- report: ``tick_overhead_ms`` (wall time of the tree's own ticks), ``stage_times_s`` and
  ``table_iii_s`` (robot seconds: simulated motion plus the compute time measured on the
  wall clock);
- trial log: each record's ``compute_ms``;
- bench declutter: each run's ``wall_s`` and ``tick_overhead_ms``, their medians
  ``median_wall_s`` and ``median_tick_overhead_ms``; the robot seconds as above: each run's
  ``table_iii_totals_s`` and ``stage_totals_s.STAGE.total_s``, and ``table_iii_s``.

The mission is the cheapest there is (tests/missions/one_object.yaml); each other process is
started before this one's run, so the two run side by side.
"""

import json
import subprocess
import sys
from pathlib import Path

from executive.cli import main

MISSION = str(Path(__file__).resolve().parent / "missions" / "one_object.yaml")
WALL_CLOCK = {"tick_overhead_ms", "stage_times_s", "table_iii_s", "compute_ms", "wall_s",
              "median_wall_s", "median_tick_overhead_ms", "table_iii_totals_s", "total_s"}
"""The fields that read the wall clock, wherever they stand."""


def _without_wall_clock(value):
    """Return ``value`` (parsed JSON) with every WALL_CLOCK field left out, at any depth."""
    if isinstance(value, dict):
        return {k: _without_wall_clock(v) for k, v in value.items() if k not in WALL_CLOCK}
    if isinstance(value, list):
        return [_without_wall_clock(v) for v in value]
    return value


def _differences(ours, theirs, path: str = "") -> list[str]:
    """Return where two parsed JSON values differ (their paths), for a readable failure."""
    if isinstance(ours, dict) and isinstance(theirs, dict):
        return [d for k in sorted(set(ours) | set(theirs))
                for d in _differences(ours.get(k), theirs.get(k), f"{path}.{k}")]
    if isinstance(ours, list) and isinstance(theirs, list) and len(ours) == len(theirs):
        return [d for i, (a, b) in enumerate(zip(ours, theirs, strict=True))
                for d in _differences(a, b, f"{path}[{i}]")]
    return [] if ours == theirs else [f"{path}: {ours!r} != {theirs!r}"[:300]]


def _same(ours, theirs) -> None:
    differences = _differences(_without_wall_clock(ours), _without_wall_clock(theirs))
    assert not differences, "\n".join(differences[:20])


def _elsewhere(argv: list[str]) -> subprocess.Popen:
    """Start ``executive ARGV`` in another process."""
    return subprocess.Popen([sys.executable, "-m", "executive.cli", *argv],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _finished(process: subprocess.Popen) -> str:
    out, err = process.communicate(timeout=300)
    assert process.returncode == 0, err[-2000:]
    return out


def test_bench_declutter_gives_the_same_figures_with_one_worker_and_with_two(capsys):
    argv = ["bench", "declutter", MISSION, "--seeds", "3,4", "--json"]
    other = _elsewhere([*argv, "--workers", "2"])
    capsys.readouterr()
    assert main([*argv, "--workers", "1"]) == 0
    one = json.loads(capsys.readouterr().out)
    two = json.loads(_finished(other))
    assert [r["seed"] for r in one["runs"]] == [3, 4]
    _same(one, two)
