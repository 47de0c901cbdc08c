"""``executive run | validate | tree | recovery``: missions from their YAML files."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Iterable
from dataclasses import replace
from pathlib import Path

import py_trees
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn
from rich.table import Table

from ..configfile import ConfigError, Problem, output_file_problem, seed
from ..faults import parse_fault
from ..mission import load_mission, validate_missions
from ..world.reality import load_reality, plugin_modules
from .diagnosis import reality_files

STAGE_COUNT = 9


def _problems_exit(problems: list[Problem]) -> int:
    for problem in problems:
        print(problem, file=sys.stderr)
    return 2


def cmd_validate(args: argparse.Namespace) -> int:
    """Check mission files without running them; exit 2 listing every problem. Each valid
    file is printed ``FILE: ok``, followed by a ``plugins:`` line for each module its reality
    files would import (plugin effects), with where they name it; nothing more when none."""
    problems, missions = validate_missions(args.files)
    if problems:
        return _problems_exit(problems)
    for mission in missions:
        print(f"{mission.path}: ok")
        for line in plugin_lines(mission.world.reality):
            print(f"  {line}")
    return 0


def plugin_lines(realities: Iterable[str]) -> list[str]:
    """Return a line ``plugins: MODULE (from FILE:LINE, ...)`` for each module the reality
    files would import, in the order first named; empty when they name built-in effects only.
    Never fails."""
    found: dict[str, list[str]] = {}
    for use in plugin_modules(realities):
        found.setdefault(use.module, []).append(str(use))
    return [f"plugins: {module} (from {', '.join(where)})" for module, where in found.items()]


def check_outputs(outputs: dict[str, str | None]) -> None:
    """Check, before any work, that a file can be written at each path of ``outputs`` (flag:
    path; None where not given). Raises ConfigError naming each flag that cannot."""
    problems = [Problem("<command line>", 0, 0, flag, problem)
                for flag, path in outputs.items() if path is not None
                for problem in [output_file_problem(path)] if problem]
    if problems:
        raise ConfigError(problems)


def _inject(args: argparse.Namespace, where: str) -> tuple:
    faults, problems = [], []
    for text in args.inject or []:
        try:
            faults.append(parse_fault(text))
        except ValueError as err:
            problems.append(Problem(where, 0, 0, "--inject", str(err)))
    if problems:
        raise ConfigError(problems)
    return tuple(faults)


class _ObjectBars:
    """A progress bar per object, advanced stage by stage from the trial log's records."""

    def __init__(self, console: Console) -> None:
        self.progress = Progress(TextColumn("{task.description}"), BarColumn(),
                                 TextColumn("{task.fields[note]}"), console=console)
        self.tasks: dict[int, int] = {}

    def __enter__(self) -> _ObjectBars:
        self.progress.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.progress.stop()

    def record(self, entry: dict) -> None:
        index = entry.get("object", 0)
        if not index:
            return
        if index not in self.tasks:
            self.tasks[index] = self.progress.add_task(f"object {index:>2}", total=STAGE_COUNT,
                                                       note="")
        task = self.tasks[index]
        if entry.get("type") == "recovery":
            self.progress.update(task, completed=0,
                                 note=f"{entry['failure']['kind']} -> {entry['action']}")
        elif entry.get("outcome") == "success":
            label = entry.get("truth", {}).get("object", "")
            self.progress.update(task, advance=1, note=f"{entry['stage']} {label}")


def _show_tree(tree: py_trees.trees.BehaviourTree) -> None:
    text = py_trees.display.unicode_tree(tree.root, show_status=True)
    if sys.stdout.isatty():
        sys.stdout.write("\x1b[2J\x1b[H")
    sys.stdout.write(text + "\n")
    sys.stdout.flush()


def cmd_run(args: argparse.Namespace) -> int:
    """Validate and run a mission; print its summary; exit 1 when the mission aborted."""
    from ..runner import RunOptions, run_mission
    from ..skills.classify import ModelFileError

    mission = load_mission(args.mission)
    realities = reality_files(args.reality)
    if realities:
        mission = replace(mission, world=replace(mission.world, reality=realities))
    else:
        load_reality(mission.world.reality)  # every problem (a refused plugin) before the run
    check_outputs({(f"--{name}" if getattr(args, name) else f"outputs.{name}"):
                   getattr(args, name) or getattr(mission.outputs, name)
                   for name in ("report", "log", "rerun")})
    options = RunOptions(seed=args.seed, inject=_inject(args, args.mission),
                         log_path=args.log or mission.outputs.log,
                         rerun_path=args.rerun or mission.outputs.rerun)
    console = Console(stderr=True)
    if args.show_tree:
        options.on_tick = _show_tree
    try:
        if args.show_tree or args.json:
            run = run_mission(mission, options)
        else:
            with _ObjectBars(console) as bars:
                options.on_record = bars.record
                run = run_mission(mission, options)
    except ModelFileError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    report_path = args.report or mission.outputs.report
    if report_path:
        Path(report_path).parent.mkdir(parents=True, exist_ok=True)
        Path(report_path).write_text(json.dumps(run.report, indent=2))
    if args.json:
        print(json.dumps(run.report, indent=2))
    else:
        Console().print(summary_table(run.report))
    return 0 if run.report["status"] == "success" else 1


def summary_table(report: dict) -> Table:
    """Return the end-of-mission summary as a table."""
    objects = report["objects"]
    table = Table(title=f"{report['mission']} (seed {report['seed']}): {report['status']}, "
                  f"{report['placed_correct']}/{len(objects)} in the right bin after "
                  f"{report['attempts']} grasp attempts")
    for column in ("object", "class", "fate", "bin", "attempts"):
        table.add_column(column)
    for o in objects:
        table.add_row(o["id"], o["class"] or f"L{o['level']}", o["fate"], o["bin"] or "-",
                      str(o["attempts"]))
    failures = ", ".join(f"{k} x{v}" for k, v in report["failures_by_kind"].items()) or "none"
    table.caption = (f"failures: {failures}; simulated {report['sim_time_s']:.0f} s; "
                     f"tree tick overhead {report['tick_overhead_ms']:.2f} ms")
    return table


def cmd_tree(args: argparse.Namespace) -> int:
    """Draw the declutter tree as text, dot, svg or png."""
    from ..behaviours.tree import build_root

    load_mission(args.mission)  # a tree is only drawn for a valid mission
    check_outputs({"--out": args.out})
    root = build_root()
    if args.format == "text":
        print(py_trees.display.unicode_tree(root))
        return 0
    graph = py_trees.display.dot_tree(root)
    if args.format == "dot":
        print(graph.to_string())
        return 0
    out = Path(args.out or f"{Path(args.mission).stem}_tree.{args.format}")
    try:
        data = graph.create(format=args.format)
    except FileNotFoundError:
        print("error: drawing svg or png needs Graphviz's 'dot' (apt-get install graphviz); "
              "'--format dot' and '--format text' work without it", file=sys.stderr)
        return 2
    out.write_bytes(data)
    print(out)
    return 0


def cmd_recovery(args: argparse.Namespace) -> int:
    """Print the recovery state machine a mission configures."""
    from ..recovery import RecoveryMachine

    spec = load_mission(args.mission).recovery
    print(RecoveryMachine(dict(spec.table), spec.max_attempts_per_object,
                          spec.max_failures).describe())
    return 0


NO_PLUGINS_HELP = ("refuse plugin effects ('module:Class' in reality files): each is a "
                   "located error and nothing is imported; the same as EXECUTIVE_NO_PLUGINS=1")


def add_no_plugins_flag(parser: argparse.ArgumentParser, top: bool = False) -> None:
    """Add ``--no-plugins`` to ``parser``. The top-level parser's (``top``) defaults to False;
    a command's sets the same value only when given, so either place turns refusal on."""
    parser.add_argument("--no-plugins", action="store_true", help=NO_PLUGINS_HELP,
                        default=False if top else argparse.SUPPRESS)


def add_mission_parsers(commands: argparse._SubParsersAction) -> None:
    """Add run, validate, tree and recovery to the top-level parser."""
    run = commands.add_parser("run", help="run a mission")
    run.add_argument("mission")
    run.add_argument("--seed", type=seed, help="override the mission's world seed")
    run.add_argument("--report", help="write the JSON report here")
    run.add_argument("--log", help="write the trial log (JSON Lines) here")
    run.add_argument("--rerun", help="write a rerun recording (.rrd) here")
    run.add_argument("--show-tree", action="store_true", help="redraw the tree as it ticks")
    run.add_argument("--inject", action="append", metavar="SPEC",
                     help="inject a fault: NAME@ATTEMPT or NAME:PROBABILITY (repeatable)")
    run.add_argument("--reality", action="append", metavar="FILE|NAME",
                     help="reality file or packaged name (repeatable): the whole reality, "
                     "replacing the mission's own list")
    run.add_argument("--json", action="store_true", help="print the report as JSON")
    add_no_plugins_flag(run)
    run.set_defaults(handler=cmd_run)
    check = commands.add_parser("validate", help="check mission files without running them; "
                                "list the plugin modules their reality files would import")
    check.add_argument("files", nargs="+")
    add_no_plugins_flag(check)
    check.set_defaults(handler=cmd_validate)
    tree = commands.add_parser("tree", help="draw a mission's behaviour tree")
    tree.add_argument("mission")
    tree.add_argument("--format", choices=("text", "dot", "svg", "png"), default="text")
    tree.add_argument("--out", help="file for svg or png (default: MISSION_tree.FORMAT)")
    tree.set_defaults(handler=cmd_tree)
    recovery = commands.add_parser("recovery", help="print a mission's recovery state machine")
    recovery.add_argument("mission")
    recovery.set_defaults(handler=cmd_recovery)
