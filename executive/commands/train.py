"""``executive train ...``: fit the project's models on simulated data."""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..configfile import positive_int, seed


def cmd_train_classifier(args: argparse.Namespace) -> int:
    """Fit the appearance classifier and write it with its record (the command that
    reproduces it, the data, the held-out accuracy); print the record. A scene count below
    two prints an error and returns 2."""
    from ..skills.classify import CLASSIFIER_PATH  # imports torch: only when training
    from ..training.classifier import train_classifier

    return _fit_on_scenes(args, CLASSIFIER_PATH, train_classifier, "classifier")


def cmd_train_tool_kinds(args: argparse.Namespace) -> int:
    """Fit the tool-kind recogniser the first-object chooser reads and write it with its
    record; print the record. A scene count below two prints an error and returns 2."""
    from ..skills.preference.tool_kinds import TOOL_KINDS_PATH  # imports torch
    from ..training.tool_kinds import train_tool_kinds

    return _fit_on_scenes(args, TOOL_KINDS_PATH, train_tool_kinds, "tool-kinds")


def _fit_on_scenes(args: argparse.Namespace, default_out: Path, train: Callable,
                   model_name: str) -> int:
    """Fit a model with ``train(scenes, seed=, workers=)`` (it returns the model and its
    record), note the command that reproduces it, write it to ``--out`` (default
    ``default_out``) and print the record; return 0, or 2 after printing an error for an
    unwritable ``--out`` or a scene count ``train`` refuses."""
    out = Path(args.out) if args.out else default_out
    if (why := _out_problem(out)) is not None:
        print(f"error: --out: {why}", file=sys.stderr)
        return 2
    try:
        model, info = train(args.scenes, seed=args.seed, workers=args.workers)
    except ValueError as err:
        print(f"error: --scenes: {err}", file=sys.stderr)
        return 2
    # The worker count changes nothing in the result: it is left out of the command.
    model.info["command"] = (f"executive train {model_name} --scenes {args.scenes} "
                             f"--seed {args.seed}")
    info["command"] = model.info["command"]
    model.save(out)
    print(json.dumps({"out": str(out), **info}, indent=2))
    return 0


def _finite(text: str, lo: float, strict: bool) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a number") from None
    if not math.isfinite(value) or value < lo or (strict and value == lo):
        raise argparse.ArgumentTypeError(
            f"{text} must be a finite number {'above' if strict else 'at least'} {lo:g}")
    return value


def non_negative_float(text: str) -> float:
    """Return the finite number 0 or more in ``text``. Raises argparse.ArgumentTypeError
    otherwise."""
    return _finite(text, 0.0, strict=False)


def positive_float(text: str) -> float:
    """Return the finite number above 0 in ``text``. Raises argparse.ArgumentTypeError
    otherwise."""
    return _finite(text, 0.0, strict=True)


def _out_problem(path: Path) -> str | None:
    """Return why a model file cannot be written at ``path``, or None."""
    if path.is_dir():
        return f"{path} is a folder, not a model file"
    parent = next((p for p in path.parents if p.exists()), None)
    if parent is not None and not parent.is_dir():
        return f"{parent} is a file, not a folder"
    return None


def _vae_crops(args: argparse.Namespace) -> dict:
    """Return the VAE's training crops: ``--crops FILE`` when it holds the scenes the flags
    name, else generated (and written to FILE when given). Raises ValueError for a file of
    other scenes."""
    from ..training.preference_data import SCENE_SEED_STRIDE, generate_crops, load_crops

    path = Path(args.crops) if args.crops else None
    if path is not None and path.exists():
        try:
            data = load_crops(path)
        except ValueError as err:
            raise ValueError(f"--crops: {path}: {err}") from None
        expected = {args.seed * SCENE_SEED_STRIDE + n for n in range(args.scenes)}
        if not set(data["scene"].tolist()) <= expected:
            raise ValueError(f"{path} holds scenes other than --scenes {args.scenes} "
                             f"--seed {args.seed} make")
        return data
    return generate_crops(args.scenes, args.seed, workers=args.workers, out=path)


def cmd_train_vae(args: argparse.Namespace) -> int:
    """Fit the grasp-crop VAE (``--beta`` above 0: the VAE-ic) on the crops of ``--scenes``
    preference scenes and write it with its record (the command that reproduces it, the
    crops, the time, the held-out reconstruction); print the record. Bad flags or a crop file
    of other scenes print an error and return 2."""
    from ..skills.preference.vae import VAE_PATH
    from ..training.preference_vae import VaeSettings, train_vae

    out = Path(args.out) if args.out else (
        VAE_PATH if args.beta == 0 else VAE_PATH.with_name("preference_vae_ic.pt"))
    crops = Path(args.crops) if args.crops else None
    problems = [f"--out: {why}" for why in [_out_problem(out)] if why]
    if crops is not None and crops.is_dir():
        problems.append(f"--crops: {crops} is a folder, not a crop file")
    elif crops is not None and (why := _out_problem(crops)):
        problems.append(f"--crops: {why}")
    if args.alpha == 0 and args.beta == 0:
        problems.append("--alpha, --beta: both 0 leave nothing to learn")
    for problem in problems:
        print(f"error: {problem}", file=sys.stderr)
    if problems:
        return 2
    try:
        data = _vae_crops(args)  # a crop file that is no crop dataset raises ValueError
        settings = VaeSettings(latent_dim=args.latent, alpha=args.alpha, beta=args.beta,
                               epochs=args.epochs, max_minutes=args.max_minutes,
                               threads=args.threads)
        vae = train_vae(data["crops"], settings, seed=args.seed,
                        log=lambda line: print(line, file=sys.stderr))
    except (ValueError, OSError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    # The worker and thread counts and the crop cache change nothing in the result (the
    # threads at most in the last bits): left out.
    vae.info["command"] = (f"executive train vae --scenes {args.scenes} --seed {args.seed} "
                           f"--latent {args.latent} --alpha {args.alpha:g} --beta {args.beta:g} "
                           f"--epochs {args.epochs} --max-minutes {args.max_minutes:g}")
    vae.save(out)
    print(json.dumps({"out": str(out), **vae.info}, indent=2))
    return 0


def cmd_train_preference(args: argparse.Namespace) -> int:
    """Fit the preference model on an operator's label file with the committed (or
    ``--vae``) VAE and write it where the ``human_guided`` policy reads it; print what was
    fitted. A bad label file prints every problem, each naming its line, and returns 2; so
    does a VAE that does not load."""
    from ..skills.classify import ModelFileError
    from ..skills.preference.labels import FrameFileError, LabelFileError
    from ..skills.preference.model import PREFERENCE_PATH, PreferenceModel
    from ..skills.preference.vae import VAE_PATH, TrainedVAE

    out = Path(args.out) if args.out else PREFERENCE_PATH
    if (why := _out_problem(out)) is not None:
        print(f"error: --out: {why}", file=sys.stderr)
        return 2
    try:
        model = PreferenceModel.from_labels(Path(args.labels),
                                            TrainedVAE.load(Path(args.vae or VAE_PATH)),
                                            args.kernel)
    except (LabelFileError, FrameFileError) as err:
        for problem in err.problems:
            print(problem, file=sys.stderr)
        return 2
    except ModelFileError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    model.save(out)
    lab = model.labelled
    print(json.dumps({"out": str(out), "labels": len(lab),
                      "good_bad": int((~np.isnan(lab.good)).sum()),
                      "scores": int((~np.isnan(lab.score)).sum()),
                      "corrections": int((~np.isnan(lab.correction).any(axis=1)).sum()),
                      "fitted": model.fitted}, indent=2))
    return 0


def _add_scene_model_flags(parser: argparse.ArgumentParser, scenes: int, seed_help: str,
                           model_file: str, scenes_help: str | None = None) -> None:
    """Add the flags of a model fitted on rendered scenes: --scenes (default ``scenes``),
    --seed, --workers and --out (default the packaged executive/models/``model_file``)."""
    parser.add_argument("--scenes", type=positive_int, default=scenes, help=scenes_help)
    parser.add_argument("--seed", type=seed, default=0, help=seed_help)
    parser.add_argument("--workers", type=positive_int, default=2)
    parser.add_argument("--out", help="model file to write (default: the packaged "
                        f"executive/models/{model_file})")


def add_train_parsers(commands: argparse._SubParsersAction) -> None:
    """Add ``train`` and its subcommands to the top-level parser."""
    train = commands.add_parser("train", help="fit a model on simulated data")
    models = train.add_subparsers(dest="model", required=True)
    classifier = models.add_parser("classifier", help="the appearance classifier")
    _add_scene_model_flags(classifier, 120, "scene i is world seed 10000 * SEED + i; keep SEED "
                           "below 100 so that no scene is one 'bench recognition' scores",
                           "classifier.pt")
    classifier.set_defaults(handler=cmd_train_classifier)
    kinds = models.add_parser("tool-kinds", help="the recogniser that tells the preference "
                              "tools' kinds apart by shape (read by the first-object chooser)")
    _add_scene_model_flags(kinds, 400, "scene n is world seed 8000000 + 10000 * SEED + n, apart "
                           "from the scenes 'bench preference' scores", "tool_kinds.pt",
                           scenes_help="survey scenes of two to five tools each")
    kinds.set_defaults(handler=cmd_train_tool_kinds)
    vae = models.add_parser("vae", help="the grasp-crop VAE of the preference model (VAE-ic "
                            "with --beta above 0)")
    vae.add_argument("--scenes", type=positive_int, default=130,
                     help="preference scenes whose grasp crops train it (~80 crops a scene)")
    vae.add_argument("--seed", type=seed, default=1,
                     help="scene n is world seed 100000 * SEED + n; 'bench preference' keeps "
                     "its label and test tools apart from SEED 1")
    vae.add_argument("--latent", type=positive_int, default=24)
    vae.add_argument("--alpha", type=non_negative_float, default=1.0,
                     help="reconstruction weight")
    vae.add_argument("--beta", type=non_negative_float, default=0.0,
                     help="quarter-turn classification weight (0: the plain VAE)")
    vae.add_argument("--epochs", type=positive_int, default=8)
    vae.add_argument("--max-minutes", type=positive_float, default=14.0,
                     help="stop training after this long (at the end of a batch)")
    vae.add_argument("--crops", metavar="FILE.npz", default=None,
                     help="read the crops from FILE when it exists, else write them there")
    vae.add_argument("--workers", type=positive_int, default=1,
                     help="processes making the crops")
    vae.add_argument("--threads", type=positive_int, default=2,
                     help="torch threads (1 trains faster on a machine busy with other work)")
    vae.add_argument("--out", help="model file to write (default: the packaged "
                     "executive/models/preference_vae.pt, or preference_vae_ic.pt with --beta)")
    vae.set_defaults(handler=cmd_train_vae)
    preference = models.add_parser("preference", help="the operator's preference model, "
                                   "fitted on a label file (the human_guided policy reads it)")
    preference.add_argument("--labels", required=True, metavar="FILE.jsonl")
    preference.add_argument("--vae", metavar="FILE.pt", default=None,
                            help="default: the packaged executive/models/preference_vae.pt")
    preference.add_argument("--kernel", choices=("rbf", "matern"), default="rbf")
    preference.add_argument("--out", help="default: executive/models/preference_model.pt, "
                            "where the human_guided policy looks")
    preference.set_defaults(handler=cmd_train_preference)
