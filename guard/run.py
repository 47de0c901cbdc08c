"""The behaviour guard: run fixed cases and compare their outputs with the recorded ones.

Structural changes must leave behaviour exactly as it was. ``make guard`` runs every case
below, strips the wall-clock fields (``WALL_CLOCK_FIELDS``), and compares what is left with
``guard/before.json.gz``, case by case; it prints the first difference of each case that
moved and exits 1 if any did. ``make guard-record`` writes the file anew, in a commit of its
own, when a change is meant to move behaviour.

    python guard/run.py [--record] [--only SUBSTRING] [--jobs N] [--keep DIR]

The cases:
- ``executive run`` of ``missions/machine_shop.yaml`` on seeds 1-3, and of the same mission
  with ``grasp: {policy: dexnet_mm}`` and with the ``ik`` and ``ik_tuned`` controllers
  (``guard/missions/``), each with its report and trial log;
- ``missions/faults.yaml``;
- one run of ``guard/missions/two_objects.yaml`` per fault kind, injected on attempt 1;
- ``executive bench grasp --policies dexnet_mm,dexnet4,pca --attempts 5``, every trial;
- one ``grasp dataset`` shard, array by array, byte for byte.
"""

from __future__ import annotations

import argparse
import gzip
import hashlib
import json
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
BEFORE = ROOT / "guard" / "before.json.gz"
WALL_CLOCK_FIELDS = frozenset({
    "compute_ms", "stage_times_s", "table_iii_s", "tick_overhead_ms",  # mission reports, logs
    "plan_ms", "plan_ms_p50", "plan_ms_p95",                           # grasp bench
    "wall_s", "seconds", "grasps_per_s_per_core",                      # grasp dataset
})
"""Fields that hold wall-clock time: they differ from run to run and are not compared."""
FAULT_KINDS = (
    "perceive.empty", "camera.depth_hole", "grasp.miss", "grasp.slip", "transport.drop",
    "control.base_error", "perceive.misclassify", "control.ik_fail", "plan.no_grasp",
    "perceive.timeout", "choose.timeout", "plan.timeout", "align.timeout", "grasp.timeout",
    "verify.timeout", "transport.timeout", "drop.timeout", "return.timeout",
)


@dataclass(frozen=True)
class Case:
    """One guarded command: its name, the ``executive`` arguments, what it leaves behind."""

    name: str
    args: tuple[str, ...]
    kind: str  # "mission", "bench" or "dataset"


def cases() -> list[Case]:
    """Return every guarded case, the long ones first so that the jobs finish together."""
    found = [Case("bench_grasp", ("bench", "grasp", "--policies", "dexnet_mm,dexnet4,pca",
                                  "--attempts", "5", "--workers", "1", "--json", "--per-trial"),
                  "bench")]
    missions = {"pca_cylinder": "missions/machine_shop.yaml",
                "dexnet_mm": "guard/missions/machine_shop_dexnet_mm.yaml",
                "ik": "guard/missions/machine_shop_ik.yaml",
                "ik_tuned": "guard/missions/machine_shop_ik_tuned.yaml"}
    for label, path in missions.items():
        for seed in (1, 2, 3):
            found.append(Case(f"run_{label}_seed{seed}", ("run", path, "--seed", str(seed)),
                              "mission"))
    found.append(Case("run_faults", ("run", "missions/faults.yaml"), "mission"))
    for fault in FAULT_KINDS:
        found.append(Case(f"inject_{fault}", ("run", "guard/missions/two_objects.yaml",
                                              "--inject", f"{fault}@1"), "mission"))
    found.append(Case("grasp_dataset", ("grasp", "dataset", "--policy", "dexnet_mm",
                                        "--scenes", "1", "--views", "2",
                                        "--grasps-per-view", "40", "--workers", "1"),
                      "dataset"))
    return found


def strip_wall_clock(value: object) -> object:
    """Return ``value`` without the fields in WALL_CLOCK_FIELDS, at any depth."""
    if isinstance(value, dict):
        return {k: strip_wall_clock(v) for k, v in value.items() if k not in WALL_CLOCK_FIELDS}
    if isinstance(value, list):
        return [strip_wall_clock(v) for v in value]
    return value


def _executive(args: tuple[str, ...], work: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.run([sys.executable, "-m", "executive.cli", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, check=False)


def _shard_digest(path: Path) -> dict:
    """Return each array of an .npz shard as dtype, shape and a digest of its bytes (the zip's
    own timestamps differ from run to run)."""
    with np.load(path) as data:
        return {k: {"dtype": str(data[k].dtype), "shape": list(data[k].shape),
                    "sha256": hashlib.sha256(data[k].tobytes()).hexdigest()}
                for k in sorted(data.files)}


def run_case(case: Case, scratch: Path, keep: Path | None = None) -> dict:
    """Run ``case``; return its outputs without wall-clock fields. With ``keep``, also write
    the case's outputs, wall-clock fields and all, to ``keep/NAME.json``."""
    work = scratch / case.name
    work.mkdir(parents=True)
    args = case.args
    if case.kind == "mission":
        args += ("--json", "--log", str(work / "log.jsonl"), "--report", str(work / "r.json"))
    if case.kind == "dataset":
        args += ("--out", str(work / "data"))
    done = _executive(args, work)
    outputs: dict = {"exit": done.returncode}
    if case.kind == "mission":
        outputs["report"] = json.loads(done.stdout) if done.stdout.strip() else done.stderr
        log = work / "log.jsonl"
        outputs["log"] = ([json.loads(line) for line in log.read_text().splitlines()]
                          if log.exists() else None)
    elif case.kind == "bench":
        outputs["result"] = json.loads(done.stdout) if done.stdout.strip() else done.stderr
    else:
        data = work / "data"
        outputs["summary"] = json.loads((data / "dataset.json").read_text())
        outputs["shards"] = {p.name: _shard_digest(p) for p in sorted(data.glob("*.npz"))}
    if done.returncode not in (0, 1):
        outputs["stderr"] = done.stderr[-2000:]
    if keep is not None:
        (keep / f"{case.name}.json").write_text(json.dumps(outputs, indent=1))
    return strip_wall_clock(outputs)


def first_difference(before: object, after: object, path: str = "") -> str | None:
    """Return where ``after`` first departs from ``before`` and how, or None if they match."""
    if type(before) is not type(after):
        return f"{path or '.'}: {before!r:.120} -> {after!r:.120}"
    if isinstance(before, dict):
        for key in sorted(set(before) | set(after), key=str):
            if key not in after:
                return f"{path}.{key}: removed"
            if key not in before:
                return f"{path}.{key}: added"
            found = first_difference(before[key], after[key], f"{path}.{key}")
            if found:
                return found
        return None
    if isinstance(before, list):
        for n, (b, a) in enumerate(zip(before, after, strict=False)):
            found = first_difference(b, a, f"{path}[{n}]")
            if found:
                return found
        if len(before) != len(after):
            return f"{path}: {len(before)} items -> {len(after)}"
        return None
    return None if before == after else f"{path or '.'}: {before!r:.120} -> {after!r:.120}"


def main(argv: list[str] | None = None) -> int:
    """Run the guard; return 0 when every case matches (or was recorded), 1 otherwise."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--record", action="store_true", help="write guard/before.json.gz")
    parser.add_argument("--only", default="", help="run the cases whose name contains this")
    parser.add_argument("--jobs", type=int, default=2, help="cases run at once")
    parser.add_argument("--keep", type=Path, default=None,
                        help="also write every case's full outputs (timings too) to this folder")
    args = parser.parse_args(argv)
    if args.keep is not None:
        args.keep.mkdir(parents=True, exist_ok=True)
    chosen = [c for c in cases() if args.only in c.name]
    if args.record and args.only:
        parser.error("--record records every case: drop --only")
    with tempfile.TemporaryDirectory(prefix="guard_") as scratch, \
            ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = {c.name: pool.submit(run_case, c, Path(scratch), args.keep) for c in chosen}
        after = {}
        for name, future in futures.items():
            after[name] = future.result()
            print(f"ran {name}", file=sys.stderr, flush=True)
    if args.record:
        BEFORE.write_bytes(gzip.compress(json.dumps(after, sort_keys=True).encode(), mtime=0))
        print(f"recorded {len(after)} cases in {BEFORE.relative_to(ROOT)}")
        return 0
    before = json.loads(gzip.decompress(BEFORE.read_bytes()))
    moved = 0
    for name, outputs in after.items():
        found = (first_difference(before[name], outputs) if name in before
                 else "not recorded")
        print(f"{'same ' if found is None else 'MOVED'} {name}" + (f": {found}" if found else ""))
        moved += found is not None
    print(f"{len(after) - moved} of {len(after)} cases unchanged")
    return 1 if moved else 0


if __name__ == "__main__":
    sys.exit(main())
