"""``executive bench ...``: long measurements that print figures (not tests)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from rich.console import Console
from rich.table import Table

from ..configfile import ConfigError, Problem, index_list, positive_int, seed, seed_list
from ..faults import parse_fault
from ..mission import load_mission
from ..world.reality import load_reality
from .diagnosis import reality_files


def _inject(specs: list[str] | None) -> tuple:
    """Return the faults ``--inject`` names. Raises ConfigError with every bad one."""
    faults, problems = [], []
    for text in specs or []:
        try:
            faults.append(parse_fault(text))
        except ValueError as err:
            problems.append(Problem("<command line>", 0, 0, "--inject", str(err)))
    if problems:
        raise ConfigError(problems)
    return tuple(faults)


def cmd_bench_declutter(args: argparse.Namespace) -> int:
    """Run a mission over several seeds; print placed objects per seed and the medians.

    The mission and its reality files are checked here, before any worker starts: a bad file
    raises ConfigError (exit 2) with every problem.
    """
    from ..experiments.declutter import declutter_bench

    inject = _inject(args.inject)
    mission = load_mission(args.mission)  # every problem of the file, before any worker
    realities = reality_files(args.reality)  # loads them
    if not realities:
        load_reality(mission.world.reality)
    result = declutter_bench(args.mission, args.seeds, args.workers, inject, realities)
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    table = Table(title=f"{args.mission}: mean {result['mean_placed_correct']:.1f} objects in "
                  f"the right bin, median {result['median_wall_s']:.0f} s wall per mission")
    for column in ("seed", "status", "right bin", "wrong bin", "attempts", "wall s", "sim s"):
        table.add_column(column, justify="right")
    for r in result["runs"]:
        table.add_row(str(r["seed"]), r["status"], f"{r['placed_correct']}/{r['objects']}",
                      str(r["placed_wrong"]), str(r["attempts"]), f"{r['wall_s']:.0f}",
                      f"{r['sim_s']:.0f}")
    Console().print(table)
    return 0


def cmd_bench_grasp(args: argparse.Namespace) -> int:
    """Run the paper's grasp experiment; print success per policy and level beside Fig. 6."""
    from ..experiments.grasp_bench import grasp_bench
    from ..skills.classify import ModelFileError
    from ..skills.grasping.policies import POLICIES
    from ..world.catalogue.objects import BENCHMARK

    names = [p.strip() for p in args.policies.split(",") if p.strip()]
    unknown = [p for p in names if p not in POLICIES]
    if unknown or not names:
        what = f"unknown {', '.join(unknown)}" if unknown else "none given"
        print(f"error: --policies: {what}; expected some of {', '.join(POLICIES)}",
              file=sys.stderr)
        return 2
    objects = args.objects
    beyond = [o for o in objects or [] if o >= len(BENCHMARK)]
    if beyond:
        print(f"error: --objects: no benchmark object {', '.join(map(str, beyond))}; the "
              f"indices run from 0 to {len(BENCHMARK) - 1}", file=sys.stderr)
        return 2
    realities = args.reality or ["hsr"]
    reality_files(realities)  # every problem now, before any worker starts
    try:
        result = grasp_bench([POLICIES[p] for p in names], args.attempts, args.seed,
                             args.workers, realities, objects)
    except ModelFileError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    if args.picture:
        from ..experiments.grasp_picture import grasp_picture

        try:
            grasp_picture(result["trials"], names, Path(args.picture))
        except ValueError as err:
            print(f"error: --picture: {err}", file=sys.stderr)
            return 2
        print(f"wrote {args.picture}", file=sys.stderr)
    if args.json:
        if not args.per_trial:
            result.pop("trials")
        print(json.dumps(result, indent=2))
        return 0
    table = Table(title=f"Grasp success over {args.attempts} attempts an object "
                  "(Dex-Net MM Fig. 6 in brackets)")
    for column in ("policy", "L1", "L2", "L3", "overall", "plan p50 ms", "plan p95 ms",
                   "below top mm", "failures"):
        table.add_column(column, justify="right")
    for policy, row in result["policies"].items():
        paper = result["paper_fig6"].get(policy, {})
        cells = [f"{row[k]:.0%} ({paper[k] * 100:.1f})" if k in row and k in paper else
                 (f"{row[k]:.0%}" if k in row else "-") for k in ("L1", "L2", "L3")]
        failures = ", ".join(f"{k} {v}" for k, v in sorted(row["failures"].items()))
        below = row["grasp_below_top_mm_p50"]
        table.add_row(policy, *cells, f"{row['overall']:.0%}", f"{row['plan_ms_p50']:.0f}",
                      f"{row['plan_ms_p95']:.0f}", "-" if below is None else f"{below:.0f}",
                      failures or "-")
    Console().print(table)
    return 0


def cmd_bench_plan(args: argparse.Namespace) -> int:
    """Time grasp planning alone on the grasp experiment's close-up frames; print p50 / p95."""
    from ..experiments.plan_speed import plan_speed
    from ..skills.classify import ModelFileError
    from ..skills.grasping.policies import POLICIES
    from ..world.catalogue.objects import BENCHMARK

    names = [p.strip() for p in args.policies.split(",") if p.strip()]
    unknown = [p for p in names if p not in POLICIES]
    beyond = [o for o in args.objects or [] if o >= len(BENCHMARK)]
    problems = ([f"--policies: unknown {', '.join(unknown)}; expected some of "
                 f"{', '.join(POLICIES)}"] if unknown or not names else [])
    problems += ([f"--objects: no benchmark object {', '.join(map(str, beyond))}; the indices "
                  f"run from 0 to {len(BENCHMARK) - 1}"] if beyond else [])
    for problem in problems:
        print(f"error: {problem}", file=sys.stderr)
    if problems:
        return 2
    objects = args.objects if args.objects is not None else list(range(len(BENCHMARK)))
    try:
        result = plan_speed([POLICIES[p] for p in names], objects, args.repeats, args.seed)
    except ModelFileError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    table = Table(title=f"Planning alone on {result['frames']} close-up frames, "
                  f"{args.repeats} plans each")
    for column in ("policy", "p50 ms", "p95 ms"):
        table.add_column(column, justify="right")
    for policy, row in result["policies"].items():
        table.add_row(policy, *(f"{row[k]:.0f}" if row[k] is not None else "-"
                                for k in ("plan_ms_p50", "plan_ms_p95")))
    Console().print(table)
    for skipped in result["skipped"]:
        print(f"no close-up of {skipped['object']}: {skipped['why']}", file=sys.stderr)
    return 0


def add_bench_parsers(commands: argparse._SubParsersAction) -> None:
    """Add ``bench`` and its subcommands to the top-level parser."""
    bench = commands.add_parser("bench", help="long measurements that print figures")
    kinds = bench.add_subparsers(dest="bench", required=True)
    declutter = kinds.add_parser("declutter", help="a mission over several seeds")
    declutter.add_argument("mission")
    declutter.add_argument("--seeds", type=seed_list, default="1-5", help="e.g. 1-5 or 1,3,7")
    declutter.add_argument("--workers", type=positive_int, default=2)
    declutter.add_argument("--inject", action="append", metavar="SPEC")
    declutter.add_argument("--reality", action="append", metavar="FILE|NAME",
                           help="reality file or packaged name (repeatable): the whole reality, "
                           "replacing the mission's own list")
    declutter.add_argument("--json", action="store_true")
    declutter.set_defaults(handler=cmd_bench_declutter)
    grasp = kinds.add_parser("grasp", help="the paper's grasp experiment (Fig. 6)")
    grasp.add_argument("--policies", default="dexnet_mm,dexnet4,pca")
    grasp.add_argument("--attempts", type=positive_int, default=5)
    grasp.add_argument("--seed", type=seed, default=0)
    grasp.add_argument("--workers", type=positive_int, default=2)
    grasp.add_argument("--reality", action="append", metavar="FILE|NAME",
                       help="reality file or packaged name (repeatable): the whole reality "
                       "(default: hsr)")
    grasp.add_argument("--objects", type=index_list, default=None,
                       help="benchmark indices, e.g. 0,12,20")
    grasp.add_argument("--json", action="store_true")
    grasp.add_argument("--per-trial", action="store_true",
                       help="with --json: every trial too, each with its object's outcome")
    grasp.add_argument("--picture", metavar="FILE.png", default=None,
                       help="draw every object with the grasp each policy chose first")
    grasp.set_defaults(handler=cmd_bench_grasp)
    speed = kinds.add_parser("plan", help="grasp planning alone on close-up frames")
    speed.add_argument("--policies", default="dexnet_mm,dexnet4")
    speed.add_argument("--objects", type=index_list, default=None,
                       help="benchmark indices (default: all)")
    speed.add_argument("--repeats", type=positive_int, default=3)
    speed.add_argument("--seed", type=seed, default=0)
    speed.add_argument("--json", action="store_true")
    speed.set_defaults(handler=cmd_bench_plan)
