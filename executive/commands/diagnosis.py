"""``executive collect``: trial logs from a reality, as a robot would write them."""

from __future__ import annotations

import argparse
from pathlib import Path

from rich.table import Table

from ..configfile import ConfigError, Problem
from ..mission import load_mission
from ..world.reality import load_reality, packaged_realities, reality_path


def reality_files(names: list[str] | None, where: str = "--reality") -> tuple[str, ...]:
    """Return the reality files that ``--reality`` arguments name (packaged names or paths),
    after loading each to check it; an empty tuple for none.

    Raises ConfigError with every problem: a name that is neither packaged nor a file, or a
    file with bad content.
    """
    if not names:
        return ()
    paths, problems = [], []
    for name in names:
        path = reality_path(name)
        if not path.is_file():
            problems.append(Problem(where, 0, 0, name, "no packaged reality "
                                    f"({', '.join(packaged_realities())}) or file of that name"))
            continue
        paths.append(str(path))
    if problems:
        raise ConfigError(problems)
    load_reality(paths)
    return tuple(paths)


def cmd_collect(args: argparse.Namespace) -> dict:
    """Run the missions and write their logs; return the summary."""
    from ..diagnosis.collect import collect

    load_mission(args.mission)  # every problem of the file, before any run
    realities = reality_files(args.reality)
    return collect(args.mission, realities, args.trials, args.seed, Path(args.out),
                   workers=args.workers)


def _table_collect(result: dict) -> Table:
    table = Table(title=f"collected {len(result['trials'])} trials in {result['out']} "
                  f"({result['placed_correct']}/{result['objects']} placed, "
                  f"{result['attempts']} grasp attempts); the truth is in truth/")
    for column in ("trial", "placed", "attempts"):
        table.add_column(column)
    for r in result["trials"]:
        table.add_row(r["trial"], f"{r['placed_correct']}/{r['objects']}", str(r["attempts"]))
    return table


def add_diagnosis_parsers(commands: argparse._SubParsersAction) -> None:
    """Add collect to the top-level parser."""
    collect = commands.add_parser("collect", help="run missions in a reality and write their "
                                  "trial logs, as a robot would, the truth kept apart")
    collect.add_argument("mission")
    collect.add_argument("--reality", action="append", metavar="FILE|NAME",
                         help="reality file or packaged name (repeatable): the whole reality, "
                         "replacing the mission's own list")
    collect.add_argument("--trials", type=int, required=True, help="missions to run")
    collect.add_argument("--seed", type=int, default=1, help="the first trial's seed")
    collect.add_argument("--out", required=True, help="folder for the logs (truth in truth/)")
    collect.add_argument("--workers", type=int, default=1)
    collect.add_argument("--json", action="store_true")
    collect.set_defaults(handler=cmd_collect, table=_table_collect)
