"""``executive train ...``: fit the project's models on simulated data."""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def cmd_train_classifier(args: argparse.Namespace) -> int:
    """Fit the appearance classifier and write it; print its held-out accuracy."""
    from ..skills.classify import CLASSIFIER_PATH  # imports torch: only when training
    from ..training.classifier import train_classifier

    out = Path(args.out) if args.out else CLASSIFIER_PATH
    model, info = train_classifier(args.scenes, seed=args.seed, workers=args.workers)
    model.save(out)
    print(json.dumps({"out": str(out), **info}, indent=2))
    return 0


def add_train_parsers(commands: argparse._SubParsersAction) -> None:
    """Add ``train`` and its subcommands to the top-level parser."""
    train = commands.add_parser("train", help="fit a model on simulated data")
    models = train.add_subparsers(dest="model", required=True)
    classifier = models.add_parser("classifier", help="the appearance classifier")
    classifier.add_argument("--scenes", type=int, default=60)
    classifier.add_argument("--seed", type=int, default=0)
    classifier.add_argument("--workers", type=int, default=2)
    classifier.add_argument("--out", help="model file to write (default: the packaged "
                            "executive/models/classifier.pt)")
    classifier.set_defaults(handler=cmd_train_classifier)
