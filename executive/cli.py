"""The ``executive`` command line.

Every command prints a readable table, or JSON with ``--json``. Bad input (a mission or reality
file with problems) prints every problem as FILE:LINE:COL: field: message, a bad trial log as
FILE:LINE: field: message, and exits with 2. ``executive --no-plugins COMMAND`` (or ``run`` and
``validate`` with ``--no-plugins``, or EXECUTIVE_NO_PLUGINS=1) refuses reality files' plugin
effects, which would import and run code.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from rich.console import Console

from .commands.bench import add_bench_parsers
from .commands.diagnosis import add_diagnosis_parsers
from .commands.grasp import add_grasp_parsers
from .commands.label import add_label_parser
from .commands.mission import add_mission_parsers, add_no_plugins_flag
from .commands.perceive import add_perceive_parser
from .commands.train import add_train_parsers
from .commands.world import add_world_parser
from .configfile import ConfigError
from .record.log_reader import LogError
from .world.reality import refusing_plugins

EXIT_BAD_INPUT = 2


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of the ``executive`` command."""
    parser = argparse.ArgumentParser(prog="executive", description=__doc__.splitlines()[0])
    add_no_plugins_flag(parser, top=True)
    commands = parser.add_subparsers(dest="command", required=True)
    add_mission_parsers(commands)
    add_world_parser(commands)
    add_train_parsers(commands)
    add_grasp_parsers(commands)
    add_perceive_parser(commands)
    add_bench_parsers(commands)
    add_diagnosis_parsers(commands)
    add_label_parser(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status: 2 for bad input (a bad flag, which
    argparse reports naming it, or a bad mission, reality or log file), 0 after ``--help``."""
    argv = _two_word_commands(list(sys.argv[1:] if argv is None else argv))
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as done:  # argparse has printed the usage error or the help
        return done.code if isinstance(done.code, int) else EXIT_BAD_INPUT
    if getattr(args, "reality", None) is None and args.command == "world":
        args.reality = ["hsr"]
    try:
        with refusing_plugins(args.no_plugins):  # here and in every worker process
            outcome = args.handler(args)
    except (ConfigError, LogError) as err:
        for problem in err.problems:
            print(problem, file=sys.stderr)
        return EXIT_BAD_INPUT
    if isinstance(outcome, int):
        return outcome
    if args.json:
        print(json.dumps(outcome, indent=2))
    else:
        Console().print(args.table(outcome))
    return 0


def _two_word_commands(argv: list[str]) -> list[str]:
    """Return ``argv`` with ``diagnose check`` read as the one command that parses it."""
    from .commands.diagnosis import CHECK_COMMAND

    first = next((i for i, word in enumerate(argv) if not word.startswith("-")), None)
    if first is not None and argv[first:first + 2] == ["diagnose", "check"]:
        return [*argv[:first], CHECK_COMMAND, *argv[first + 2:]]
    return argv


if __name__ == "__main__":
    sys.exit(main())
