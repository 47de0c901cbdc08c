"""The simulation bank: for each candidate, missions simulated across its prior, kept on disk.

A bank is what makes "which" affordable. Rather than simulating whole missions for every
parameter value a fit tries, each candidate is simulated once at ``points`` parameter values
spread over its prior (a scrambled Sobol design), and a surrogate learns from them how each
summary moves with the parameters. Bank run ``m`` uses the seed of sim trial ``m mod 10``: the
same scene and, since every effect has random streams of its own, the same noise in every
other effect as the plain sim's trial. The bank then measures the candidate's *change* to a
trial, not scene-to-scene variety (common random numbers).

Banks are kept in the cache, keyed by the code version, the mission and sim reality files, the
candidate (and its module's source, for a plugin) and the design, and reused by every later
diagnosis of that mission. A stopped build resumes: runs already finished are kept.
"""

from __future__ import annotations

import hashlib
import inspect
import json
import zlib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np
import yaml
from scipy.stats import qmc

from ..record.log_reader import TrialRecord, read_logs
from ..world.reality import load_reality
from .candidates import Candidate, type_name_of
from .collect import TRUTH_DIR, CollectTask, collect_one, trial_name
from .sim_logs import cache_root, code_version

BANK_PAIRS = 10
"""Bank runs pair with the sim's first BANK_PAIRS trials, however many the sim has: a larger
sim sample then sharpens the comparison without rebuilding any bank."""

Extra = tuple[str, tuple[tuple[str, float], ...]]
"""An effect added to the sim, or replacing the sim's effect of that type: (type, params)."""
Run = tuple[tuple[Extra, ...], int]
"""One simulated trial: the extra effects and the seed."""


class Simulator(Protocol):
    """What "which" needs of a simulator: trials of the sim with extra effects, one per run,
    and the plain sim's trials on its own seeds."""

    def simulate(self, runs: Sequence[Run], label: str) -> list[TrialRecord]: ...

    def plain(self, trials: int) -> tuple[list[TrialRecord], list[int]]: ...


@dataclass(frozen=True)
class Bank:
    """One candidate's bank: unit parameter values, the seed index each run shares with the
    plain sim, and the trials."""

    candidate: Candidate
    units: np.ndarray
    pairs: np.ndarray
    trials: list[TrialRecord]


def design(candidate: Candidate, points: int) -> np.ndarray:
    """Return ``points`` unit parameter values spread over the candidate's prior (a scrambled
    Sobol sequence, seeded by the candidate's name so a bank is the same every time)."""
    d = len(candidate.parameters)
    if d == 1:
        return ((np.arange(points) + 0.5) / points)[:, None]
    sobol = qmc.Sobol(d, scramble=True, seed=zlib.crc32(candidate.type_name.encode()))
    return sobol.random(points)


def build_bank(simulator: Simulator, candidate: Candidate, base_seeds: Sequence[int],
               points: int) -> Bank:
    """Return the candidate's bank: ``points`` runs across its prior, run m on the seed of
    sim trial m mod BANK_PAIRS (or mod the sim's trials, if fewer)."""
    units = design(candidate, points)
    pairs = np.arange(points) % min(len(base_seeds), BANK_PAIRS)
    runs = [(((candidate.type_name, tuple(candidate.params(u).items())),), int(base_seeds[i]))
            for u, i in zip(units, pairs, strict=True)]
    trials = simulator.simulate(runs, f"bank {candidate.type_name}")
    return Bank(candidate, units, pairs, trials)


def merged_reality(realities: Sequence[str], extras: Sequence[Extra]) -> dict:
    """Return the reality file content of ``realities`` with ``extras``: an extra replaces the
    first effect of its type, or is added at the end."""
    effects = [{"type": type_name_of(e), "params": dict(e.params)}
               for e in load_reality(list(realities)).effects]
    for type_name, params in extras:
        entry = {"type": type_name, "params": dict(params)}
        same = next((i for i, e in enumerate(effects) if e["type"] == type_name), None)
        if same is None:
            effects.append(entry)
        else:
            effects[same] = entry
    return {"description": "the sim with extra effects, written by the diagnosis",
            "effects": effects}


class MissionSimulator:
    """The real simulator: whole missions in the sim's reality with extra effects, each batch
    of runs kept in the cache under a key of everything it depends on."""

    def __init__(self, mission_path: str, realities: Sequence[str], workers: int = 1) -> None:
        self.mission_path = mission_path
        self.realities = tuple(realities)
        self.workers = workers

    def key(self, runs: Sequence[Run]) -> str:
        """Return the cache key of a batch of runs."""
        digest = hashlib.sha256(code_version().encode())
        for path in (self.mission_path, *self.realities):
            digest.update(Path(path).read_bytes())
        for extras, _ in runs:
            for type_name, _params in extras:
                digest.update(_plugin_source(type_name).encode())
        digest.update(json.dumps(runs).encode())
        return digest.hexdigest()[:20]

    def plain(self, trials: int) -> tuple[list[TrialRecord], list[int]]:
        """Return the plain sim's ``trials`` trials on the sim's seeds, and the seeds: the
        drawn simulation ``diagnose`` compares with, simulated once and kept."""
        from .sim_logs import SIM_SEED_BASE, sim_logs

        folder = sim_logs(self.mission_path, self.realities, trials, workers=self.workers)
        return read_logs(folder).trials, [SIM_SEED_BASE + i for i in range(trials)]

    def simulate(self, runs: Sequence[Run], label: str) -> list[TrialRecord]:
        """Return one trial per run, simulating the batch unless the cache holds it."""
        from ..pool import map_tasks

        folder = cache_root() / "bank" / self.key(runs)
        if not (folder / "complete").exists():
            (folder / "realities").mkdir(parents=True, exist_ok=True)
            (folder / TRUTH_DIR).mkdir(exist_ok=True)
            tasks = []
            for index, (extras, seed) in enumerate(runs, start=1):
                if (folder / TRUTH_DIR / f"{trial_name(index)}.json").exists():
                    continue  # finished before a stop: its truth is written last
                reality = folder / "realities" / f"run_{index:04d}.yaml"
                reality.write_text(yaml.safe_dump(merged_reality(self.realities, extras),
                                                  sort_keys=False))
                tasks.append(CollectTask(self.mission_path, (str(reality),), seed, index,
                                         str(folder)))
            map_tasks(collect_one, tasks, workers=self.workers, progress=label)
            (folder / "complete").write_text("")
        return read_logs(folder).trials


def _plugin_source(type_name: str) -> str:
    """Return the source of a plugin effect's module ('' for a built-in), so a changed plugin
    never reuses a stale bank."""
    if ":" not in type_name:
        return ""
    from ..world.reality import resolve_effect

    try:
        return inspect.getsource(inspect.getmodule(resolve_effect(type_name)))
    except (OSError, TypeError):
        return type_name
