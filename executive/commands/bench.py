"""``executive bench ...``: long measurements that print figures (not tests)."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Iterable
from pathlib import Path

from rich.console import Console
from rich.table import Table

from ..configfile import (
    ConfigError,
    Problem,
    index_list,
    output_file_problem,
    output_folder_problem,
    positive_int,
    seed,
    seed_list,
)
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


class _OneSeedSelection(argparse.Action):
    """Store a flag's value, refusing it (argparse's usage error, exit 2) when a flag of the
    other way of choosing seeds came first: ``--seeds`` or ``--trials``/``--seed``."""

    def __init__(self, option_strings: list[str], dest: str,
                 others: tuple[tuple[str, str], ...] = (), **kwargs) -> None:
        self.others = others
        super().__init__(option_strings, dest, **kwargs)

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: object, option_string: str | None = None) -> None:
        clash = [flag for flag, dest in self.others if getattr(namespace, dest, None) is not None]
        if clash:
            raise argparse.ArgumentError(self, f"not allowed with argument {clash[0]}: give "
                                         "either --seeds or --trials [--seed]")
        setattr(namespace, self.dest, values)


def declutter_seeds(args: argparse.Namespace) -> list[int]:
    """Return the seeds the declutter bench runs: ``--seeds`` as given, else ``--trials N``
    (default 12) from ``--seed S`` (default 1), trial i on seed S + i - 1.

    Raises ValueError when the trials would run past the last seed.
    """
    from ..experiments.declutter import DEFAULT_TRIALS, trial_seeds

    if args.seeds is not None:
        return list(args.seeds)
    return trial_seeds(args.trials or DEFAULT_TRIALS, 1 if args.seed is None else args.seed)


def _names(flag: str, text: str | None, known: Iterable[str]) -> list[str] | None:
    """Return the comma-separated names in ``text`` (every one of ``known`` when ``text`` is
    None). Prints an error naming ``flag`` and returns None when a name is unknown or
    none is given."""
    known = list(known)
    names = known if text is None else [n.strip() for n in text.split(",") if n.strip()]
    unknown = [n for n in names if n not in known]
    if unknown or not names:
        what = f"unknown {', '.join(unknown)}" if unknown else "none given"
        print(f"error: {flag}: {what}; expected some of {', '.join(known)}", file=sys.stderr)
        return None
    return names


def cmd_bench_declutter(args: argparse.Namespace) -> int:
    """Run Dex-Net MM's declutter protocol: the mission once per trial seed; print the paper's
    figures (objects placed, grasp attempts, Table II, Table III, failure modes) beside ours, or
    JSON with ``--json``; draw them with ``--plot``.

    The mission, its reality files and the plot's path are checked here, before any worker
    starts: a bad file raises ConfigError (exit 2) with every problem; a bad seed range or plot
    path prints an error and returns 2. A plot that cannot be written after all, once the
    figures are printed, returns 1.
    """
    from ..experiments.declutter import declutter_bench

    inject = _inject(args.inject)
    mission = load_mission(args.mission)  # every problem of the file, before any worker
    realities = reality_files(args.reality)  # loads them
    if not realities:
        load_reality(mission.world.reality)
    try:
        seeds = declutter_seeds(args)
    except ValueError as err:
        print(f"error: --trials: {err}", file=sys.stderr)
        return 2
    if args.plot:
        from ..experiments.declutter_plot import PlotUnavailable, check_plot_path

        try:
            check_plot_path(Path(args.plot))
        except (PlotUnavailable, ValueError) as err:
            print(f"error: --plot: {err}", file=sys.stderr)
            return 2
    result = declutter_bench(args.mission, seeds, args.workers, inject, realities)
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        console = Console()
        for table in declutter_tables(result):
            console.print(table)
    if args.plot:  # after the figures, so a plot that cannot be written loses none of them
        from ..experiments.declutter_plot import declutter_plot

        try:
            declutter_plot(result, Path(args.plot))
        except ValueError as err:
            print(f"error: --plot: {err}", file=sys.stderr)
            return 1
        print(f"wrote {args.plot}", file=sys.stderr)
    return 0


def _pct(rate: float | None, se: float | None = None) -> str:
    if rate is None:
        return "-"
    return f"{100 * rate:.1f} %" + (f" ± {100 * se:.1f}" if se else "")


def declutter_tables(result: dict) -> list[Table]:
    """Return the terminal tables of a declutter bench ``result``: the trials, Table II beside
    the paper's, Table III beside the paper's, and the failure modes."""
    from ..experiments.declutter_failures import MODES

    paper = result["paper"]
    trials = Table(title=f"{result['mission']}: {result['placed_correct']} of "
                   f"{result['objects']} objects in the right bin over {result['trials']} "
                   f"trials, {result['attempts']} grasp attempts (Dex-Net MM: "
                   f"{paper['placed_correct']} of {paper['objects']}, {paper['attempts']}); "
                   f"median {result['median_wall_s']:.0f} s wall per trial")
    for column in ("trial", "seed", "status", "right bin", "wrong bin", "attempts", "wall s",
                   "sim s"):
        trials.add_column(column, justify="right")
    for r in result["runs"]:
        trials.add_row(str(r.get("trial", "")), str(r["seed"]), r["status"],
                       f"{r['placed_correct']}/{r['objects']}", str(r["placed_wrong"]),
                       str(r["attempts"]), f"{r['wall_s']:.0f}", f"{r['sim_s']:.0f}")
    overall = result["grasp_success"]
    table_ii = Table(title="Table II: grasp success ± SE and bins, ours (Dex-Net MM); overall "
                     f"{_pct(overall['success_rate'])} of {overall['attempts']} attempts "
                     f"({_pct(paper['grasp_success'])} of {paper['attempts']})")
    for column in ("class", "attempts", "grasps", "success ± SE", "paper ± SE", "bin TP",
                   "bin FP"):
        table_ii.add_column(column, justify="right")
    for cls, row in result["per_class"].items():
        theirs = paper["per_class"].get(cls, {})
        ours_bin, paper_bin = result["bins"].get(cls, {}), paper["bins"].get(cls, {})
        table_ii.add_row(cls, str(row["attempts"]), str(row["successful_grasps"]),
                         _pct(row["success_rate"], row["se"]),
                         _pct(theirs.get("success_rate"), theirs.get("se")),
                         f"{ours_bin.get('tp', 0)} ({paper_bin.get('tp', '-')})",
                         f"{ours_bin.get('fp', 0)} ({paper_bin.get('fp', '-')})")
    table_iii = Table(title="Table III: robot seconds per placed object")
    for column in ("row", "ours s", "paper s"):
        table_iii.add_column(column, justify="right")
    ours_iii = result["table_iii_s"]["ours_per_placed_object"]
    for row, seconds in ours_iii.items():
        table_iii.add_row(row, f"{seconds:.1f}", f"{paper['table_iii_s'][row]:.1f}")
    table_iii.add_row("total", f"{sum(ours_iii.values()):.1f}",
                      f"{sum(paper['table_iii_s'].values()):.1f}")
    fails = result["failures"]
    modes = Table(title="Failure modes (docs/declutter.md): failed grasp attempts and objects "
                  "not in the bin of their class")
    for column in ("mode", "failed attempts", "objects", "objects (trial:seed id)"):
        modes.add_column(column, justify="right" if column != "objects (trial:seed id)"
                         else "left")
    for mode in [m for m in [*MODES, "unclassified"]
                 if m in fails["grasp_attempts"] or m in fails["objects"]]:
        which = [f"{o['trial']}:{o['seed']} {o['id']}" for o in fails["not_placed_right"]
                 if (o["mode"] or "unclassified") == mode]
        modes.add_row(mode, str(fails["grasp_attempts"].get(mode, 0)),
                      str(fails["objects"].get(mode, 0)), ", ".join(which) or "-")
    return [trials, table_ii, table_iii, modes]


def cmd_bench_grasp(args: argparse.Namespace) -> int:
    """Run the paper's grasp experiment; print success per policy and level beside Fig. 6."""
    from ..experiments.grasp_bench import grasp_bench
    from ..skills.classify import ModelFileError
    from ..skills.grasping.policies import POLICIES
    from ..world.catalogue.objects import BENCHMARK

    names = _names("--policies", args.policies, POLICIES)
    if names is None:
        return 2
    problem = output_file_problem(args.picture) if args.picture else None
    if args.picture and not problem:
        from .grasp import IMAGE_SUFFIXES

        if Path(args.picture).suffix.lower() not in IMAGE_SUFFIXES:
            problem = (f"'{args.picture}' is no image file name: give one ending in "
                       f"{', '.join(IMAGE_SUFFIXES)}")
    if problem:
        print(f"error: --picture: {problem}", file=sys.stderr)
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


def cmd_bench_recognition(args: argparse.Namespace) -> int:
    """Score the appearance classifier(s) on unseen scenes under each lighting condition;
    print accuracy per condition (survey and close views) and the confusion matrices, or JSON
    with ``--json``. A bad ``--conditions`` or scene count prints an error and returns 2, and
    so does a model file that does not load."""
    from ..experiments.recognition import CONDITIONS, recognition_bench
    from ..skills.classify import CLASSIFIER_PATH, ModelFileError

    known = {c.name: c for c in CONDITIONS}
    names = _names("--conditions", args.conditions or None, known)
    if names is None:
        return 2
    paths = [Path(m) for m in args.model or [CLASSIFIER_PATH]]
    models = [(p.stem if [q.stem for q in paths].count(p.stem) == 1 else str(p), p)
              for p in paths]
    try:
        result = recognition_bench(models, args.scenes, args.seed,
                                   [known[c] for c in names], args.workers, args.close_views)
    except (ValueError, ModelFileError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return _show(result, args.json, recognition_tables)


def _show(result: dict, as_json: bool, tables: Callable[[dict], list[Table]]) -> int:
    """Print ``result`` as JSON or as its terminal ``tables``; return 0."""
    if as_json:
        print(json.dumps(result, indent=2))
        return 0
    console = Console()
    for table in tables(result):
        console.print(table)
    return 0


def recognition_tables(result: dict) -> list[Table]:
    """Return the terminal tables of a recognition bench ``result``: accuracy per condition
    and classifier, then each condition's confusion matrix for every classifier."""
    lo, hi = result["scene_seeds"]
    summary = Table(title=f"Recognition on {result['scenes']} unseen scenes (world seeds "
                    f"{lo}-{hi}) per condition: accuracy over survey and close-up detections")
    for column in ("condition", "lighting", "classifier", "detections", "accuracy", "survey",
                   "close", "goal"):
        summary.add_column(column, justify="right")
    for name, cond in result["conditions"].items():
        light = ("-" if cond["lighting"] is None else
                 " ".join(f"{k.split('_')[-1] if k.startswith('light') else k} {v:g}"
                          for k, v in cond["lighting"].items()))
        for model, row in cond["classifiers"].items():
            summary.add_row(name, light if cond["reality"] == "hsr" else cond["reality"], model,
                            str(row["detections"]), _pct(row["accuracy"]),
                            _pct(row["survey_accuracy"]), _pct(row["close_accuracy"]),
                            f"{cond['goal']:.0%} {'met' if row['meets_goal'] else 'missed'}")
    tables = [summary]
    classes = result["classes"]
    for name, cond in result["conditions"].items():
        for model, row in cond["classifiers"].items():
            matrix = Table(title=f"{name}, {model}: true class (rows) by predicted (columns)")
            matrix.add_column("true")
            for cls in classes:
                matrix.add_column(cls, justify="right")
            for cls, counts in zip(classes, row["confusion"], strict=True):
                matrix.add_row(cls, *map(str, counts))
            tables.append(matrix)
    return tables


def cmd_bench_preference(args: argparse.Namespace) -> int:
    """Run the preference benchmark (``experiments.preference``): accuracy, score and
    correction errors by label count, the preferred-grasp pick rate of human_guided against
    Dex-Net MM, the baselines and the first-object agreement; print tables or JSON with
    ``--json``. A VAE that does not load prints an error and returns 2."""
    from ..experiments.preference import BenchSettings, goals_met, preference_bench
    from ..skills.classify import ModelFileError
    from ..skills.preference.vae import VAE_PATH

    sizes = tuple(sorted(set(args.sizes)))
    problems = ["--sizes: a label set needs 2 labels or more"] if min(sizes) < 2 else []
    cache_problem = output_folder_problem(args.cache) if args.cache else None
    if cache_problem:
        problems.append(f"--cache: {cache_problem}")
    for problem in problems:
        print(f"error: {problem}", file=sys.stderr)
    if problems:
        return 2
    settings = BenchSettings(seed=args.seed, label_scenes=args.label_scenes,
                             test_scenes=args.test_scenes, draws=args.draws, sizes=sizes,
                             demonstrations=args.demonstrations, workers=args.workers)
    try:
        result = preference_bench(settings, Path(args.vae or VAE_PATH),
                                  cache=Path(args.cache) if args.cache else None)
    except (ModelFileError, ValueError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    result["goals_met"] = goals_met(result)
    return _show(result, args.json, preference_tables)


def preference_tables(result: dict) -> list[Table]:
    """Return the terminal tables of a preference bench ``result``: figures per
    representation and label count, then the pick rates and the first-object agreement."""
    data = result["data"]
    reps = {"vae": result, "vae, asking the least sure": result["active_labels"],
            **result["baselines"], "vae, scoops only": result["scoops_only"]}
    grasp = Table(title=f"Preference from labels ('score err': median |pred - true| / true "
                  f"on the good grasps): {data['test_grasps']} test grasps on "
                  f"{data['test_tools']} held-out tools, mean (min) over "
                  f"{result['settings']['draws']} label sets (thesis: ~90 % at 30, 95 % at "
                  "60; Table 5.1 VAE 86.4 %, VAE-ic 71.2-79.8 %)")
    for column in ("features", "labels", "accuracy", "score err", "score MAE", "corr. mm",
                   "corr. deg"):
        grasp.add_column(column, justify="right")
    for name, rep in reps.items():
        for size, acc in rep["accuracy_by_labels"].items():
            rel = rep["score_error"]["median_relative"][size]
            grasp.add_row(name, size, f"{acc['mean']:.1%} ({acc['min']:.1%})",
                          f"{rel['mean']:.1%} ({rel['min']:.1%})",
                          f"{rep['score_error']['mae'][size]['mean']:.3f}",
                          f"{rep['correction_error']['xy_mm'][size]['mean']:.0f}",
                          f"{rep['correction_error']['theta_deg'][size]['mean']:.0f}")
    picks = Table(title="First grasp on each held-out tool judged good by the operator, among "
                  "Dex-Net MM's candidates (best: the highest operator score)")
    for column in ("labels", "human_guided", "Dex-Net MM", "corrected", "best hg",
                   "best DN", "any good"):
        picks.add_column(column, justify="right")
    for size, row in result["preferred_pick_rate"].items():
        picks.add_row(size, f"{row['human_guided']['mean']:.0%} "
                      f"({row['human_guided']['min']:.0%})", f"{row['dexnet_mm']:.0%}",
                      f"{row['corrected']['mean']:.0%}",
                      f"{row['best_score_human_guided']['mean']:.0%}",
                      f"{row['best_score_dexnet_mm']:.0%}", f"{row['reachable']:.0%}")
    first = result["first_object_agreement"]
    timing = result["gp_fit_predict"]
    other = Table(title=f"First object from {first['demonstrations']} demonstrations "
                  f"({first['draws']} draws; mean, worst in brackets); GP fit + predict on 60 "
                  f"labels: classifier {timing['classifier_median_s']:.2f} s, all three "
                  f"{timing['median_s']:.2f} s")
    for column in ("agreement", "chance", "ask rate", "agreement when not asking"):
        other.add_column(column, justify="right")
    unasked = first["agreement_when_not_asking"]
    other.add_row(f"{first['agreement']:.0%} ({first['agreement_min']:.0%})",
                  f"{first['chance']:.0%}", f"{first['ask_rate']:.0%}",
                  "-" if unasked is None else f"{unasked:.0%}")
    goals = Table(title="Goals")
    goals.add_column("goal")
    goals.add_column("met")
    for goal, met in result["goals_met"].items():
        goals.add_row(goal, "-" if met is None else ("yes" if met else "no"))
    return [grasp, picks, other, goals]


def add_bench_parsers(commands: argparse._SubParsersAction) -> None:
    """Add ``bench`` and its subcommands to the top-level parser."""
    bench = commands.add_parser("bench", help="long measurements that print figures")
    kinds = bench.add_subparsers(dest="bench", required=True)
    declutter = kinds.add_parser("declutter", help="Dex-Net MM's declutter protocol: a "
                                 "mission over seeded trials, scored as Tables II and III")
    declutter.add_argument("mission")
    declutter.add_argument("--trials", type=positive_int, default=None,
                           action=_OneSeedSelection, others=(("--seeds", "seeds"),),
                           help="run N trials, trial i on seed S+i-1 (default 12)")
    declutter.add_argument("--seed", type=seed, default=None, action=_OneSeedSelection,
                           others=(("--seeds", "seeds"),),
                           help="the first trial's seed S (default 1)")
    declutter.add_argument("--seeds", type=seed_list, default=None, action=_OneSeedSelection,
                           others=(("--trials", "trials"), ("--seed", "seed")),
                           help="explicit seeds instead, e.g. 1-5 or 1,3,7")
    declutter.add_argument("--workers", type=positive_int, default=2)
    declutter.add_argument("--inject", action="append", metavar="SPEC")
    declutter.add_argument("--reality", action="append", metavar="FILE|NAME",
                           help="reality file or packaged name (repeatable): the whole reality, "
                           "replacing the mission's own list")
    declutter.add_argument("--json", action="store_true")
    declutter.add_argument("--plot", metavar="FILE.png", default=None,
                           help="draw grasp success and bins per class beside the paper's")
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
    recognition = kinds.add_parser("recognition", help="the appearance classifier on unseen "
                                   "scenes under each lighting condition")
    recognition.add_argument("--scenes", type=positive_int, default=20,
                             help="scenes per condition (default 20)")
    recognition.add_argument("--seed", type=seed, default=0,
                             help="bench seed S: world seeds 1000000 + 1000 S + i")
    recognition.add_argument("--conditions", default=None,
                             help="comma-separated condition names (default: all)")
    recognition.add_argument("--model", action="append", metavar="FILE.pt",
                             help="classifier model file (repeatable, scored side by side; "
                             "default: the packaged executive/models/classifier.pt)")
    recognition.add_argument("--close-views", type=positive_int, default=None,
                             help="close views per scene (default: one per object surveyed)")
    recognition.add_argument("--workers", type=positive_int, default=1)
    recognition.add_argument("--json", action="store_true")
    recognition.set_defaults(handler=cmd_bench_recognition)
    preference = kinds.add_parser("preference", help="grasp preference from a few labels: "
                                  "the VAE-GP against raw pixels and PCA, human_guided "
                                  "against Dex-Net MM, first-object choice")
    preference.add_argument("--seed", type=seed, default=0,
                            help="label tools from world seeds 2 + 10 S, test tools 3 + 10 S")
    preference.add_argument("--label-scenes", type=positive_int, default=15)
    preference.add_argument("--test-scenes", type=positive_int, default=20)
    preference.add_argument("--draws", type=positive_int, default=10,
                            help="label sets drawn per label count")
    preference.add_argument("--sizes", type=index_list, default=[10, 20, 30, 60],
                            help="label counts, e.g. 10,20,30,60")
    preference.add_argument("--demonstrations", type=positive_int, default=20)
    preference.add_argument("--vae", metavar="FILE.pt", default=None,
                            help="default: the packaged executive/models/preference_vae.pt "
                            "(the VAE-ic beside it is the baseline)")
    preference.add_argument("--cache", metavar="DIR", default=None,
                            help="keep the label and test crops here between runs")
    preference.add_argument("--workers", type=positive_int, default=1)
    preference.add_argument("--json", action="store_true")
    preference.set_defaults(handler=cmd_bench_preference)
