"""``executive collect`` (trial logs from a reality, as a robot would write them) and
``executive diagnose`` (where they part ways with the simulation)."""

from __future__ import annotations

import argparse
from pathlib import Path

from rich.table import Table

from ..configfile import ConfigError, Problem, is_file, output_folder_problem, positive_int, seed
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
    """Add collect and diagnose to the top-level parser."""
    add_diagnose_parser(commands)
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
    """Compare real logs with sim logs stage by stage; write and return the report."""
    import json

    from ..diagnosis.where import compare
    from ..record.log_reader import LogError, LogProblem, read_logs

    check_out_folder(args.out)
    real = read_logs(args.real, skip_bad=args.skip_bad)
    if args.sim is None:
        if not args.mission:
            raise ConfigError([Problem("<command line>", 0, 0, "--mission", "without --sim, "
                                       "the mission is needed to simulate it")])
        from ..diagnosis.sim_logs import sim_logs

        mission = load_mission(args.mission)
        realities = reality_files(args.sim_reality, "--sim-reality") or mission.world.reality
        if args.scenes == "observed":
            from ..diagnosis.scenes import observed_layout

            layouts = [observed_layout(t) for t in real.trials]
            args.sim = str(sim_logs(args.mission, realities, len(layouts),
                                    workers=args.workers, layouts=layouts))
        else:
            trials = args.sim_trials or max(10, len(real.trials))
            args.sim = str(sim_logs(args.mission, realities, trials, workers=args.workers))
    sim = read_logs(args.sim, skip_bad=args.skip_bad)
    stages = real.trials[0].stages
    problems = [LogProblem(t.path, 1, "stages", f"{t.stages} differ from {stages} of "
                           f"{real.trials[0].path}") for t in real.trials + sim.trials
                if t.stages != stages]
    if args.mission:
        mission = load_mission(args.mission)
        expected = object_count(mission)
        for t in real.trials + sim.trials:
            if t.header.get("mission") != mission.name:
                problems.append(LogProblem(t.path, 1, "mission", f"'{t.header.get('mission')}' "
                                           f"is not the mission '{mission.name}' of "
                                           f"{args.mission}"))
            elif t.header.get("objects") != expected:
                said = t.header.get("objects")
                what = "no count of objects" if said is None else f"{said} objects"
                problems.append(LogProblem(t.path, 1, "objects", f"the log has {what}, but "
                                           f"{args.mission} puts down {expected}"))
    if problems:
        raise LogError(problems)
    report = compare(real.trials, sim.trials, stages, seed=args.seed)
    report["real_trials"], report["sim_trials"] = len(real.trials), len(sim.trials)
    report["skipped"] = [str(p) for p in real.skipped + sim.skipped]
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "report.json").write_text(json.dumps(report, indent=2))
        from ..diagnosis.html_report import write_html

        write_html(report, real.trials, sim.trials, out / "report.html")
    return report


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
    if report["skipped"]:
        table.caption = f"skipped {len(report['skipped'])} bad records or files"
    return table


def add_diagnose_parser(commands: argparse._SubParsersAction) -> None:
    """Add diagnose to the top-level parser."""
    diagnose = commands.add_parser("diagnose", help="where real trial logs and the simulation "
                                   "part ways, stage by stage")
    diagnose.add_argument("--real", required=True, help="folder of the robot's trial logs")
    diagnose.add_argument("--mission", help="the mission the logs come from: checked against "
                          "them, and simulated when --sim is not given")
    diagnose.add_argument("--sim", help="folder of the simulation's trial logs (default: "
                          "simulate the mission, kept on disk by code version)")
    diagnose.add_argument("--sim-reality", action="append", metavar="FILE|NAME",
                          help="the sim's reality (repeatable; default: the mission's own)")
    diagnose.add_argument("--sim-trials", type=positive_int, help="missions to simulate "
                          "(default: as many as the real ones, at least 10)")
    diagnose.add_argument("--scenes", choices=("drawn", "observed"), default="drawn",
                          help="the sim's scenes: drawn from the mission (unpaired), or rebuilt "
                          "from each real trial's first survey (paired, one sim trial each)")
    diagnose.add_argument("--workers", type=positive_int, default=1)
    diagnose.add_argument("--out", help="folder for report.json and report.html")
    diagnose.add_argument("--seed", type=seed, default=0, help="seed of the permutation tests")
    diagnose.add_argument("--skip-bad", action="store_true",
                          help="skip corrupt records and foreign files, and count them")
    diagnose.add_argument("--json", action="store_true")
    diagnose.set_defaults(handler=cmd_diagnose, table=_table_diagnose)
