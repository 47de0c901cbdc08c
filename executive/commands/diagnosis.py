"""``executive collect`` (trial logs from a reality, as a robot would write them),
``executive diagnose`` (where they part ways with the simulation, which effect explains it, how
far it closes the gap) and ``executive diagnose check`` (the diagnosis scored blind)."""

from __future__ import annotations

import argparse
from pathlib import Path

from rich.table import Table

from ..configfile import (
    ConfigError,
    Problem,
    is_file,
    output_file_problem,
    output_folder_problem,
    positive_int,
    seed,
)
from ..mission import load_mission
from ..world.reality import load_reality, packaged_realities, reality_path

SIM_TRIALS = 20
"""The sim's trials by default: ten proved too few (one unlucky sample of odometry drift
named a gap in a null case)."""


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
        if not is_file(path):
            problems.append(Problem("<command line>", 0, 0, where, f"'{name}' is no packaged "
                                    f"reality ({', '.join(packaged_realities())}) and no file"))
            continue
        paths.append(str(path))
    if problems:
        raise ConfigError(problems)
    load_reality(paths)
    return tuple(paths)


def check_out_folder(out: str | None) -> None:
    """Check, before any work, that ``--out`` can be a folder. Raises ConfigError naming it."""
    problem = output_folder_problem(out) if out is not None else None
    if problem:
        raise ConfigError([Problem("<command line>", 0, 0, "--out", problem)])


def object_count(mission) -> int:
    """Return how many objects ``mission`` puts down."""
    from ..robot.site import CLASSES
    from ..world.catalogue.objects import BENCHMARK

    spec = mission.world
    if spec.ids:
        return len(spec.ids)
    if spec.objects == "machine_shop":
        return spec.per_class * len(CLASSES)
    return sum(o.level in spec.levels for o in BENCHMARK)


def cmd_collect(args: argparse.Namespace) -> dict:
    """Run the missions and write their logs; return the summary."""
    from ..diagnosis.collect import collect

    load_mission(args.mission)  # every problem of the file, before any run
    realities = reality_files(args.reality)
    check_out_folder(args.out)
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
    """Add collect, diagnose and diagnose check to the top-level parser."""
    add_diagnose_parser(commands)
    add_check_parser(commands)
    collect = commands.add_parser("collect", help="run missions in a reality and write their "
                                  "trial logs, as a robot would, the truth kept apart")
    collect.add_argument("mission")
    collect.add_argument("--reality", action="append", metavar="FILE|NAME",
                         help="reality file or packaged name (repeatable): the whole reality, "
                         "replacing the mission's own list")
    collect.add_argument("--trials", type=positive_int, required=True, help="missions to run")
    collect.add_argument("--seed", type=seed, default=1, help="the first trial's seed")
    collect.add_argument("--out", required=True, help="folder for the logs (truth in truth/)")
    collect.add_argument("--workers", type=positive_int, default=1)
    collect.add_argument("--json", action="store_true")
    collect.set_defaults(handler=cmd_collect, table=_table_collect)


def cmd_diagnose(args: argparse.Namespace) -> dict:
    """Diagnose real logs against the sim: where, then (with the mission) which and how far;
    write and return the report."""
    import json

    from ..diagnosis.pipeline import diagnose
    from ..record.log_reader import LogError, LogProblem, read_logs

    check_out_folder(args.out)
    candidates = _candidates(args)
    real = read_logs(args.real, skip_bad=args.skip_bad)
    mission = load_mission(args.mission) if args.mission else None
    realities: tuple[str, ...] = ()
    if mission is not None:
        realities = reality_files(args.sim_reality, "--sim-reality") or mission.world.reality
    elif args.sim is None:
        raise ConfigError([Problem("<command line>", 0, 0, "--mission", "without --sim, "
                                   "the mission is needed to simulate it")])
    drawn_trials = args.sim_trials or max(SIM_TRIALS, len(real.trials))
    if args.sim is None:
        from ..diagnosis.sim_logs import sim_logs

        if args.scenes == "observed":
            from ..diagnosis.scenes import observed_layout

            layouts = [observed_layout(t) for t in real.trials]
            args.sim = str(sim_logs(args.mission, realities, len(layouts),
                                    workers=args.workers, layouts=layouts))
        else:
            args.sim = str(sim_logs(args.mission, realities, drawn_trials, workers=args.workers))
    sim = read_logs(args.sim, skip_bad=args.skip_bad)
    stages = real.trials[0].stages
    problems = [LogProblem(t.path, 1, "stages", f"{t.stages} differ from {stages} of "
                           f"{real.trials[0].path}") for t in real.trials + sim.trials
                if t.stages != stages]
    if mission is not None:
        problems += _mission_problems(mission, args.mission, real.trials + sim.trials)
    if problems:
        raise LogError(problems)
    which: dict = {}
    if candidates and mission is not None:
        from ..diagnosis.bank import MissionSimulator

        simulator = MissionSimulator(args.mission, realities, args.workers)
        base, base_seeds = simulator.plain(drawn_trials)
        which = {"simulator": simulator, "base": base, "base_seeds": base_seeds,
                 "candidates": candidates}
    result = diagnose(real.trials, sim.trials, stages, seed=args.seed, **which)
    report = result.report
    if candidates and mission is None:
        report["which"] = "not run: --mission is needed to simulate the candidates"
    report["skipped"] = [str(p) for p in real.skipped + sim.skipped]
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "report.json").write_text(json.dumps(_json_safe(report), indent=2))
        from ..diagnosis.html_report import write_html

        write_html(report, real.trials, sim.trials, out / "report.html",
                   best=result.best_trials)
    return report


def _candidates(args: argparse.Namespace) -> list:
    """Return the candidates ``--candidates`` names (none with ``--where-only``), checked
    before any work. Raises ConfigError for an unknown one or one that does not import."""
    from ..diagnosis.candidates import resolve_candidates

    if args.where_only:
        return []
    return resolve_candidates(args.candidates or "all")


def _mission_problems(mission, mission_path: str, trials) -> list:
    """Return a problem for each log whose mission or count of objects is not the mission's."""
    from ..record.log_reader import LogProblem

    problems = []
    expected = object_count(mission)
    for t in trials:
        if t.header.get("mission") != mission.name:
            problems.append(LogProblem(t.path, 1, "mission", f"'{t.header.get('mission')}' "
                                       f"is not the mission '{mission.name}' of {mission_path}"))
        elif t.header.get("objects") != expected:
            said = t.header.get("objects")
            what = "no count of objects" if said is None else f"{said} objects"
            problems.append(LogProblem(t.path, 1, "objects", f"the log has {what}, but "
                                       f"{mission_path} puts down {expected}"))
    return problems


def _json_safe(value):
    """Return ``value`` with every NaN or infinity replaced by None (JSON has neither)."""
    import math

    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_safe(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _table_diagnose(report: dict) -> Table:
    gaps = ", ".join(report["gap_stages"]) or "none"
    table = Table(title=f"real ({report['real_trials']} trials) against sim "
                  f"({report['sim_trials']}): gap stages {gaps}")
    for column in ("stage", "real rate", "sim rate", "95% CI real - sim", "most divergent signal"):
        table.add_column(column)
    for stage, s in report["stages"].items():
        signals = sorted(s["signals"].items(), key=lambda kv: kv[1].get("p_adjusted", 1.0))
        top = (f"{signals[0][0]} (p {signals[0][1]['p_adjusted']:.3f})" if signals else "-")
        lo, hi = s["ci"]
        table.add_row(stage, f"{s['real_rate']:.1%}", f"{s['sim_rate']:.1%}",
                      f"[{lo:+.1%}, {hi:+.1%}]", top)
    lines = [_which_line(report)]
    if report["skipped"]:
        lines.append(f"skipped {len(report['skipped'])} bad records or files")
    table.caption = "\n".join(line for line in lines if line)
    return table


def _which_line(report: dict) -> str:
    """Return the terminal's line on which and how far."""
    if report.get("which", "run") != "run":
        return f"which: {report['which']}"
    gap = f"gap {report['gap_before']:.1f} -> {report['gap_after']:.1f} on held-out trials"
    best = report["best"]
    if report["unexplained"] or best is None:
        residual = ", ".join(report["residual_signals"][:4]) or "-"
        return f"unexplained by any candidate ({gap}); still disagreeing: {residual}"
    members = [best] if isinstance(best, dict) else best
    said = " + ".join(f"{m['effect']}({', '.join(f'{k}={v:.3g}' for k, v in m['params'].items())})"
                      for m in members)
    closure = report["closure_heldout"]
    return f"best: {said}, closing {closure:.0%} of the gap ({gap})"


def add_diagnose_parser(commands: argparse._SubParsersAction) -> None:
    """Add diagnose to the top-level parser."""
    diagnose = commands.add_parser("diagnose", help="where real trial logs and the simulation "
                                   "part ways, which effect explains it and how far it closes "
                                   "the gap (and `diagnose check`: the method scored blind)")
    diagnose.add_argument("--real", required=True, help="folder of the robot's trial logs")
    diagnose.add_argument("--mission", help="the mission the logs come from: checked against "
                          "them, and simulated when --sim is not given")
    diagnose.add_argument("--sim", help="folder of the simulation's trial logs (default: "
                          "simulate the mission, kept on disk by code version)")
    diagnose.add_argument("--sim-reality", action="append", metavar="FILE|NAME",
                          help="the sim's reality (repeatable; default: the mission's own)")
    diagnose.add_argument("--sim-trials", type=positive_int, help="missions to simulate "
                          f"(default: as many as the real ones, at least {SIM_TRIALS})")
    diagnose.add_argument("--scenes", choices=("drawn", "observed"), default="drawn",
                          help="the sim's scenes: drawn from the mission (unpaired), or rebuilt "
                          "from each real trial's first survey (paired, one sim trial each)")
    diagnose.add_argument("--workers", type=positive_int, default=1)
    diagnose.add_argument("--out", help="folder for report.json and report.html")
    diagnose.add_argument("--seed", type=seed, default=0, help="seed of the permutation tests")
    diagnose.add_argument("--skip-bad", action="store_true",
                          help="skip corrupt records and foreign files, and count them")
    diagnose.add_argument("--candidates", metavar="all|A,B|module:Class",
                          help="the effects which and how far try (default: every built-in "
                          "effect); needs --mission")
    diagnose.add_argument("--where-only", action="store_true",
                          help="stop after where: no candidate is simulated")
    diagnose.add_argument("--json", action="store_true")
    diagnose.set_defaults(handler=cmd_diagnose, table=_table_diagnose)


CHECK_COMMAND = "diagnose-check"
"""The parser of ``executive diagnose check``: ``cli.main`` reads the two words as this one."""


def cmd_check(args: argparse.Namespace) -> dict:
    """Run the check suite blind and score it; write the result to ``--out`` when given."""
    import json

    from rich.console import Console
    from rich.progress import Progress

    from ..diagnosis.check import default_suite, quick_suite, run_suite, small_suite

    if args.out:
        problem = output_file_problem(args.out)
        if problem:
            raise ConfigError([Problem("<command line>", 0, 0, "--out", problem)])
    suites = {"quick": lambda: quick_suite(), "small": lambda: small_suite(args.workers),
              "default": lambda: default_suite(args.workers)}
    suite = suites[args.suite]()
    total = min(args.limit or len(suite.cases), len(suite.cases))
    partial = Path(args.out).with_suffix(".cases.jsonl") if args.out else None
    if partial is not None:
        partial.write_text("")

    def step(done: int, _total: int, case: dict) -> None:
        bar.update(job, completed=done)
        if partial is not None:  # each case kept as it comes: a stopped run loses none
            with partial.open("a") as f:
                f.write(json.dumps(_json_safe(case)) + "\n")

    with Progress(console=Console(stderr=True), transient=True) as bar:
        job = bar.add_task(f"{suite.name} suite: cases", total=total)
        result = run_suite(suite, seed=args.seed, limit=args.limit, progress=step)
    if args.out:
        Path(args.out).write_text(json.dumps(_json_safe(result), indent=2))
    return _json_safe(result)


def _table_check(result: dict) -> Table:
    def shown(value, percent=True) -> str:
        if value is None:
            return "-"
        return f"{value:.0%}" if percent else f"{value:.3f}"

    table = Table(title=f"diagnose check, {result['suite']} suite: {result['case_count']} "
                  f"of {result['of_cases']} cases ({result['undetectable']} below detection); "
                  f"stage "
                  f"{shown(result['stage_accuracy'])}, "
                  f"top-1 {shown(result['top1_accuracy'])}, magnitude error "
                  f"{shown(result['median_magnitude_error'])}, closure "
                  f"{shown(result['median_closure_heldout'])}, null false alarms "
                  f"{shown(result['null_false_alarm_rate'])}, out of library "
                  f"{shown(result['out_of_library_rate'])}")
    for column in ("kind", "effects (drawn)", "gap stages", "best", "closure", "verdict"):
        table.add_column(column)
    for case in result["cases"]:
        effects = "; ".join(f"{e['effect'].split(':')[-1]}("
                            + ", ".join(f"{k}={v:.3g}" for k, v in e["params"].items()) + ")"
                            for e in case["effects"]) or "-"
        best = ", ".join(b.split(":")[-1] for b in case.get("best_effects", [])) or "-"
        table.add_row(case["kind"], effects, ", ".join(case["gap_stages"]) or "-", best,
                      shown(case["closure_heldout"]), _verdict(case))
    return table


def _verdict(case: dict) -> str:
    """Return what a case's score was, in a few words."""
    if case["kind"] == "null":
        return "false alarm" if case["false_alarm"] else "quiet"
    if not case["detectable"]:
        return "below detection"
    stage = "stage right" if case["stage_right"] else f"stage wrong ({case['expected_stage']})"
    if case["kind"] == "outside":
        return f"{stage}, " + ("unexplained" if case["called_unexplained_or_low"]
                               else "forced onto a candidate")
    if not case["top1_right"]:
        return f"{stage}, effect wrong"
    return f"{stage}, effect right, error {case['magnitude_error']:.0%}"


def add_check_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``diagnose check`` (parsed as CHECK_COMMAND) to the top-level parser."""
    check = commands.add_parser(CHECK_COMMAND, prog="executive diagnose check",
                                help="(run as `diagnose check`) the diagnosis run blind on data "
                                "whose effect is withheld, and scored")
    check.add_argument("--suite", choices=("default", "small", "quick"), default="default",
                       help="default: whole missions, every built-in candidate (a benchmark, "
                       "hours); small: whole missions, six candidates, nine cases; quick: "
                       "the synthetic robot (seconds)")
    check.add_argument("--workers", type=positive_int, default=1)
    check.add_argument("--seed", type=seed, default=0, help="seed of the drawn magnitudes")
    check.add_argument("--out", help="file for the result as JSON (each case is also "
                       "appended to OUT's .cases.jsonl as it comes)")
    check.add_argument("--limit", type=positive_int, help="run only the first N cases")
    check.add_argument("--json", action="store_true")
    check.set_defaults(handler=cmd_check, table=_table_check)
