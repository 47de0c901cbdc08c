"""The soak: many missions one after another in one process, measuring that process.

    python tests/soak.py [--missions 60] [--mission tests/missions/one_object.yaml]

Mission i runs on seed i (so each lays its scene out anew). After each one the process's
resident memory (RSS, after a garbage collection), its open file descriptors and what is left
in the temporary folder are read. The figures printed at the end:

- the slope of RSS over missions 10 to the last, fitted by least squares (goal: under 1 MB a
  mission; the first missions load models and fill caches, so they are left out of the fit);
- temporary files and folders left behind: in a temporary folder of the soak's own (TMPDIR is
  pointed there before anything is imported), and ``hsr_*`` entries new in the system's;
- open file descriptors before the first mission and after the last;
- seconds per mission.

Exits 1 when a goal is missed (slope, temporary files or descriptors), else 0. Not part of
``make test``: ``make soak`` runs it (about 20 s a mission on 2 shared cores).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MISSION = ROOT / "tests" / "missions" / "one_object.yaml"
SLOPE_GOAL_MB = 1.0
FIT_FROM = 10
"""The first mission (counted from 1) of the fit."""


def rss_mb() -> float:
    """Return this process's resident memory now, in MB."""
    pages = int(Path("/proc/self/statm").read_text().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 1e6


def open_fds() -> int:
    """Return how many file descriptors this process holds open."""
    return len(os.listdir("/proc/self/fd"))


def slope(xs: list[float], ys: list[float]) -> float:
    """Return the least-squares slope of ``ys`` over ``xs``."""
    import numpy as np

    return float(np.polyfit(xs, ys, 1)[0])


def main(argv: list[str] | None = None) -> int:
    """Run the soak; print its figures; return 0 when every goal is met, else 1."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--missions", type=int, default=60)
    parser.add_argument("--mission", default=str(MISSION))
    args = parser.parse_args(argv)
    if args.missions < FIT_FROM + 2:
        parser.error(f"--missions: give at least {FIT_FROM + 2}, so that a slope is fitted")

    system_tmp = Path(tempfile.gettempdir())
    own_tmp = Path(tempfile.mkdtemp(prefix="soak_"))
    os.environ["TMPDIR"] = str(own_tmp)
    tempfile.tempdir = None  # forget the cached folder: the next call reads TMPDIR
    hsr_before = set(system_tmp.glob("hsr_*"))

    import gc

    from executive.mission import load_mission
    from executive.runner import run_mission

    mission = load_mission(args.mission)
    fds_before = open_fds()
    rss, seconds = [], []
    for i in range(1, args.missions + 1):
        started = time.perf_counter()
        report = run_mission(mission, _seeded(i)).report
        seconds.append(time.perf_counter() - started)
        gc.collect()
        rss.append(rss_mb())
        print(f"mission {i:3d}: seed {i}, {report['status']}, {seconds[-1]:5.1f} s, "
              f"RSS {rss[-1]:7.1f} MB, fds {open_fds()}", flush=True)
    fds_after = open_fds()
    left_own = sorted(own_tmp.iterdir())
    left_hsr = sorted(set(system_tmp.glob("hsr_*")) - hsr_before)
    fit = slope(list(range(FIT_FROM, args.missions + 1)), rss[FIT_FROM - 1:])

    print(f"\nsoak: {args.missions} missions of {Path(args.mission).name} in one process")
    print(f"  RSS: {rss[0]:.1f} MB after mission 1, {rss[FIT_FROM - 1]:.1f} MB after "
          f"{FIT_FROM}, {rss[-1]:.1f} MB after {args.missions}; slope over missions "
          f"{FIT_FROM}-{args.missions}: {fit:+.3f} MB/mission (goal < {SLOPE_GOAL_MB})")
    print(f"  temporary files left: {len(left_own)} in the soak's TMPDIR, {len(left_hsr)} "
          f"hsr_* in {system_tmp}")
    for path in (left_own + left_hsr)[:10]:
        print(f"    {path}")
    print(f"  open file descriptors: {fds_before} before, {fds_after} after")
    print(f"  seconds a mission: median {sorted(seconds)[len(seconds) // 2]:.1f}, "
          f"min {min(seconds):.1f}, max {max(seconds):.1f}, total {sum(seconds) / 60:.1f} min")
    if not left_own:
        own_tmp.rmdir()
    met = fit < SLOPE_GOAL_MB and not left_own and not left_hsr and fds_after <= fds_before
    print(f"  goals {'met' if met else 'MISSED'}")
    return 0 if met else 1


def _seeded(seed: int):
    from executive.runner import RunOptions

    return RunOptions(seed=seed)


if __name__ == "__main__":
    sys.exit(main())
