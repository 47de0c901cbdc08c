"""``executive bench ...``: long measurements that print figures (not tests)."""

from __future__ import annotations

import argparse
import json

from rich.console import Console
from rich.table import Table

from ..faults import parse_fault


def _seeds(text: str) -> list[int]:
    if "-" in text:
        lo, hi = text.split("-")
        return list(range(int(lo), int(hi) + 1))
    return [int(s) for s in text.split(",")]


def cmd_bench_declutter(args: argparse.Namespace) -> int:
    """Run a mission over several seeds; print placed objects per seed and the medians."""
    from ..experiments.declutter import declutter_bench

    inject = tuple(parse_fault(s) for s in args.inject or [])
    result = declutter_bench(args.mission, _seeds(args.seeds), args.workers, inject)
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


def add_bench_parsers(commands: argparse._SubParsersAction) -> None:
    """Add ``bench`` and its subcommands to the top-level parser."""
    bench = commands.add_parser("bench", help="long measurements that print figures")
    kinds = bench.add_subparsers(dest="bench", required=True)
    declutter = kinds.add_parser("declutter", help="a mission over several seeds")
    declutter.add_argument("mission")
    declutter.add_argument("--seeds", default="1-5", help="e.g. 1-5 or 1,3,7")
    declutter.add_argument("--workers", type=int, default=2)
    declutter.add_argument("--inject", action="append", metavar="SPEC")
    declutter.add_argument("--json", action="store_true")
    declutter.set_defaults(handler=cmd_bench_declutter)
