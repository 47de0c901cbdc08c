"""The whole diagnosis on trials already read: where, then which and how far.

Shared by ``executive diagnose`` and ``executive diagnose check``, so the check scores exactly
what a user runs.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..record.log_reader import TrialRecord
from .bank import Bank, Simulator, build_bank
from .candidates import Candidate
from .features import Reference, trial_features
from .where import ALPHA, compare
from .which import Sides, explain, flagged_features, split_trials

CALIBRATION_PERMUTATIONS = 499
NEAREST_BANK_RUNS = 4
"""How many bank runs nearest the fit stand for "sim plus the best candidate" in plots."""


def bank_points(candidate: Candidate) -> int:
    """Return how many bank runs a candidate gets: 4 plus 4 per parameter."""
    return 4 + 4 * len(candidate.parameters)


@dataclass
class Diagnosis:
    """A diagnosis: the report, and the trials its plots draw on."""

    report: dict
    best_trials: list[TrialRecord]


def diagnose(real: Sequence[TrialRecord], where_sim: Sequence[TrialRecord],
             stages: Sequence[str], seed: int = 0, simulator: Simulator | None = None,
             base: Sequence[TrialRecord] = (), base_seeds: Sequence[int] = (),
             candidates: Sequence[Candidate] = (), alpha: float = ALPHA,
             progress=None) -> Diagnosis:
    """Return the diagnosis of ``real`` against the sim.

    "Where" compares ``real`` with ``where_sim``. When ``candidates`` are given (with the
    ``simulator``, its plain trials ``base`` and their seeds), "which" and "how far" follow,
    unless "where" finds no gap to explain.
    """
    report = compare(real, where_sim, stages, seed=seed, alpha=alpha)
    report["real_trials"], report["sim_trials"] = len(real), len(where_sim)
    report.update({"ranking": [], "best": None, "gap_before": None, "gap_after": None,
                   "unexplained": False, "residual_stages": [], "residual_signals": [],
                   "closure_heldout": None})
    if not candidates:
        report["which"] = "not run: no candidates"
        return Diagnosis(report, [])
    if not report["gap_stages"]:
        report["which"] = "not run: no gap to explain"
        return Diagnosis(report, [])
    base_features = trial_features(base, stages)
    reference = Reference.of(base_features)
    names, sim = reference.summaries(base_features)
    _, real_summaries = reference.summaries(trial_features(real, stages))
    calibration, heldout = split_trials(len(real))
    sides = Sides(names, sim, real_summaries[calibration], real_summaries[heldout])
    banks: list[Bank] = []
    bank_summaries: list[np.ndarray] = []
    for candidate in candidates:
        bank = build_bank(simulator, candidate, base_seeds, bank_points(candidate))
        banks.append(bank)
        bank_summaries.append(reference.summaries(trial_features(bank.trials, stages))[1])
        if progress is not None:
            progress(candidate.type_name)
    calibration_where = compare([real[i] for i in calibration], base, stages, seed=seed,
                                permutations=CALIBRATION_PERMUTATIONS, refine=False)
    report.update(explain(sides, banks, bank_summaries, seed=seed, alpha=alpha,
                          flagged=flagged_features(calibration_where)))
    report["which"] = "run"
    return Diagnosis(report, _best_trials(report, banks))


def _best_trials(report: dict, banks: Sequence[Bank]) -> list[TrialRecord]:
    """Return the bank runs nearest the best fit (for one candidate; the first member of a
    pair): what the plots show as "sim plus the best candidate"."""
    best = report["best"]
    if best is None:
        return []
    entry = best if isinstance(best, dict) else best[0]
    bank = next(b for b in banks if b.candidate.type_name == entry["effect"])
    distance = np.sum((bank.units - bank.candidate.unit(entry["params"])) ** 2, axis=1)
    return [bank.trials[i] for i in np.argsort(distance)[:NEAREST_BANK_RUNS]]
