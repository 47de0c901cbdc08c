"""The simulation's side of a comparison: trial logs of the mission in the sim's reality, drawn
from the mission's own scene distribution, kept on disk and reused.

The sim draws its scenes on seeds of its own (from SIM_SEED_BASE), never from anything in the
real logs: a real log carries no seed, and a diagnosis that laid out the sim's scenes from a real
trial's seed or truth would compare the robot with a copy of its own answers. The folder is keyed
by the code version, the mission file, the reality files, the number of trials and the seed, so
a changed simulator never reuses stale logs.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Sequence
from pathlib import Path

from .collect import Layout, collect

SIM_SEED_BASE = 1_000_000
"""The sim's first seed: far from the seeds ``collect`` and missions use by default."""
CACHE_ENV = "EXECUTIVE_CACHE"
PACKAGE = Path(__file__).resolve().parent.parent


def cache_root() -> Path:
    """Return the folder simulation logs are kept in: $EXECUTIVE_CACHE, else
    ~/.cache/executive."""
    return Path(os.environ.get(CACHE_ENV) or Path.home() / ".cache" / "executive")


ANALYSIS_ONLY = ("cli.py", "commands", "experiments", "labelling", "training", "diagnosis")
"""Parts of the package that read logs or train models but never change what a simulated
mission does; ``diagnosis/collect.py``, which runs the missions, is the exception."""


def code_version() -> str:
    """Return a digest of the package's source and model files that a simulation's output
    depends on (everything but ANALYSIS_ONLY), so editing the analysis keeps the cache."""
    digest = hashlib.sha256()
    for path in sorted(PACKAGE.rglob("*")):
        relative = path.relative_to(PACKAGE)
        if relative.parts[0] in ANALYSIS_ONLY and relative != Path("diagnosis/collect.py"):
            continue
        if path.suffix in (".py", ".pt", ".yaml") and "__pycache__" not in path.parts:
            digest.update(str(path.relative_to(PACKAGE)).encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def sim_key(mission_path: str, realities: Sequence[str], trials: int, seed: int,
            layouts: Sequence[Layout] | None = None) -> str:
    """Return the cache key of a set of simulation logs."""
    digest = hashlib.sha256(code_version().encode())
    for path in (mission_path, *realities):
        digest.update(Path(path).read_bytes())
    digest.update(f"{trials}:{seed}:{json.dumps(layouts)}".encode())
    return digest.hexdigest()[:20]


def sim_logs(mission_path: str, realities: Sequence[str], trials: int,
             seed: int = SIM_SEED_BASE, workers: int = 1,
             layouts: Sequence[Layout] | None = None) -> Path:
    """Return the folder of ``trials`` simulation logs of the mission in ``realities`` (empty:
    the mission's own), collecting them unless a folder with the same key exists. With
    ``layouts`` (one per trial, from ``scenes.observed_layout``) the scenes are rebuilt from
    what the robot saw instead of drawn."""
    folder = cache_root() / "sim" / sim_key(mission_path, realities, trials, seed, layouts)
    done = folder / "complete"
    if not done.exists():
        collect(mission_path, tuple(realities), trials, seed, folder, workers=workers,
                layouts=layouts)
        done.write_text("")
    return folder
