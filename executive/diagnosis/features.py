"""Per-trial summaries of trial logs: the numbers "which" and "how far" compare.

A trial is summarised by, for every stage of its header: the stage's success rate, its mean
duration, and for every numeric signal the trial's mean and (with 3 values or more) its spread.
Each such feature is then put in units of the simulation's trial-to-trial spread, against a
``Reference`` taken from the sim's own trials: a trial's summary z of a feature is
(value - the sim's median) / the sim's spread. A shift of its mean (a tilted floor, a slower
stage) and a wider spread across trials (an error drawn once per episode with a random sign or
size: a calibration offset, an arm height bias) are both read from these.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..record.log_reader import TrialRecord
from .where import _scalars

MIN_SPREAD_VALUES = 3
RATE_FLOOR_P = 0.05
"""A rate that never varies in the sim gets the spread of a rate of 5 % (or 95 %) over the
trial's attempts, so a real drop from 100 % is measured against a binomial yardstick."""


@dataclass(frozen=True)
class FeatureTable:
    """Trials by features: ``values[i, j]`` is trial i's feature ``names[j]``, NaN when the trial
    never observed it."""

    names: tuple[str, ...]
    values: np.ndarray


def trial_features(trials: Sequence[TrialRecord], stages: Sequence[str]) -> FeatureTable:
    """Return each trial's features: ``stage:rate``, ``stage:sim_s`` and, for each signal,
    ``stage:signal`` (its mean) and ``stage:signal:sd`` (its spread within the trial)."""
    rows = [_one_trial(trial, stages) for trial in trials]
    names = sorted(set().union(*rows)) if rows else []
    values = np.array([[row.get(n, np.nan) for n in names] for row in rows], dtype=float)
    return FeatureTable(tuple(names), values.reshape(len(rows), len(names)))


def _one_trial(trial: TrialRecord, stages: Sequence[str]) -> dict[str, float]:
    out: dict[str, float] = {}
    for stage in stages:
        done = [r for r in trial.records if r["stage"] == stage
                and "skipped" not in (r.get("outputs") or {})]
        if not done:
            continue
        out[f"{stage}:rate"] = float(np.mean([r["outcome"] == "success" for r in done]))
        out[f"{stage}:attempts"] = float(len(done))
        out[f"{stage}:sim_s"] = float(np.mean([r["sim_s"] for r in done]))
        values: dict[str, list[float]] = {}
        for r in done:
            for name, value in _scalars(r.get("signals") or {}):
                values.setdefault(name, []).append(value)
        for name, vs in values.items():
            out[f"{stage}:{name}"] = float(np.mean(vs))
            if len(vs) >= MIN_SPREAD_VALUES:
                out[f"{stage}:{name}:sd"] = float(np.std(vs, ddof=1))
    return out


def stage_of(summary: str) -> str:
    """Return the stage a feature or summary name belongs to."""
    return summary.split(":", 1)[0]


def signal_of(summary: str) -> str:
    """Return the signal a summary name is about, without its stage."""
    return summary.split(":", 1)[1]


@dataclass(frozen=True)
class Reference:
    """Where and how wide each feature is in the sim: the yardstick every side is put in."""

    names: tuple[str, ...]
    centre: np.ndarray
    scale: np.ndarray

    @classmethod
    def of(cls, sim: FeatureTable) -> Reference:
        """Return the reference of the sim's trials: each feature's median and spread, the
        spread floored (a binomial floor for rates, 1 % of the size otherwise) so that a
        feature the sim never varies still has a finite yardstick."""
        centre = np.nanmedian(sim.values, axis=0)
        spread = np.nanstd(sim.values, axis=0, ddof=1)
        attempts = {n.removesuffix(":attempts"): np.nanmean(sim.values[:, j])
                    for j, n in enumerate(sim.names) if n.endswith(":attempts")}
        floor = np.empty(len(sim.names))
        for j, name in enumerate(sim.names):
            if name.endswith(":rate"):
                n = max(1.0, attempts.get(name.removesuffix(":rate"), 1.0))
                floor[j] = np.sqrt(RATE_FLOOR_P * (1 - RATE_FLOOR_P) / n)
            else:
                floor[j] = 1e-3 + 0.01 * abs(centre[j])
        scale = np.fmax(np.nan_to_num(spread, nan=0.0), floor)
        return cls(sim.names, centre, scale)

    def summaries(self, table: FeatureTable) -> tuple[tuple[str, ...], np.ndarray]:
        """Return the summary names and each trial's summaries (z of every feature the
        reference knows; NaN where the trial lacks the feature)."""
        index = {n: j for j, n in enumerate(table.names)}
        z = np.full((len(table.values), len(self.names)), np.nan)
        for j, name in enumerate(self.names):
            if name in index:
                z[:, j] = (table.values[:, index[name]] - self.centre[j]) / self.scale[j]
        return tuple(self.names), z
