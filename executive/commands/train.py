"""``executive train ...``: fit the project's models on simulated data."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def cmd_train_classifier(args: argparse.Namespace) -> int:
    """Fit the appearance classifier and write it with its record (the command that
    reproduces it, the data, the held-out accuracy); print the record. A scene count below
    two prints an error and returns 2."""
    from ..skills.classify import CLASSIFIER_PATH  # imports torch: only when training
    from ..training.classifier import train_classifier

    out = Path(args.out) if args.out else CLASSIFIER_PATH
    try:
        model, info = train_classifier(args.scenes, seed=args.seed, workers=args.workers)
    except ValueError as err:
        print(f"error: --scenes: {err}", file=sys.stderr)
        return 2
    # The worker count changes nothing in the result: it is left out of the command.
    model.info["command"] = (f"executive train classifier --scenes {args.scenes} "
                             f"--seed {args.seed}")
    info["command"] = model.info["command"]
    model.save(out)
    print(json.dumps({"out": str(out), **info}, indent=2))
    return 0


def add_train_parsers(commands: argparse._SubParsersAction) -> None:
    """Add ``train`` and its subcommands to the top-level parser."""
    train = commands.add_parser("train", help="fit a model on simulated data")
    models = train.add_subparsers(dest="model", required=True)
    classifier = models.add_parser("classifier", help="the appearance classifier")
    classifier.add_argument("--scenes", type=int, default=120)
    classifier.add_argument("--seed", type=int, default=0,
                            help="scene i is world seed 10000 * SEED + i; keep SEED below 100 "
                            "so that no scene is one 'bench recognition' scores")
    classifier.add_argument("--workers", type=int, default=2)
    classifier.add_argument("--out", help="model file to write (default: the packaged "
                            "executive/models/classifier.pt)")
    classifier.set_defaults(handler=cmd_train_classifier)
