"""Where sim and real part ways: each stage's conditional success and each signal's distribution,
compared with tests whose p-values stay honest on trial logs.

Records of one mission are not independent (one scene, one calibration error, one odometry
drift), so every test permutes whole trials between the two sides, never single records: the
permutation null then holds whenever trials are exchangeable, which is what "the simulation is
right" means. The p-values of all tests are adjusted together (Holm), and ``calibration``
measures the false-alarm rate on sim against sim.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

from ..record.log_reader import TrialRecord

PERMUTATIONS = 999
ALPHA = 0.05
REFINE_BELOW = 0.01
"""A test whose first p-value falls below this is run again with enough permutations that its
p-value can clear the Holm threshold (``refined_permutations``)."""
MAX_PERMUTATIONS = 50_000
DURATION = "duration_s"
"""The stage's duration on the robot's clock (the record's ``sim_s``), compared as a signal."""
MIN_VALUES = 5
"""A signal seen fewer times than this on either side is not tested."""


@dataclass(frozen=True)
class StageCounts:
    """One side's attempts and successes at a stage, per trial."""

    attempts: np.ndarray
    successes: np.ndarray

    @property
    def rate(self) -> float:
        """Return the pooled success rate (NaN with no attempt)."""
        total = self.attempts.sum()
        return float(self.successes.sum() / total) if total else float("nan")


def stage_counts(trials: Sequence[TrialRecord], stage: str) -> StageCounts:
    """Return each trial's attempts and successes at ``stage`` (skipped records not counted)."""
    attempts, successes = [], []
    for trial in trials:
        done = [r for r in trial.records if r["stage"] == stage
                and "skipped" not in (r.get("outputs") or {})]
        attempts.append(len(done))
        successes.append(sum(r["outcome"] == "success" for r in done))
    return StageCounts(np.array(attempts), np.array(successes))


def signal_values(trials: Sequence[TrialRecord], stage: str) -> dict[str, list[np.ndarray]]:
    """Return, per signal of ``stage`` (a list signal's components as ``name[i]``, the stage's
    duration as DURATION), the values each trial recorded: one array per trial."""
    per_signal: dict[str, list[list[float]]] = {}
    for index, trial in enumerate(trials):
        for r in trial.records:
            if r["stage"] != stage:
                continue
            signals = {**(r.get("signals") or {}), DURATION: r.get("sim_s")}
            for name, value in _scalars(signals):
                per_signal.setdefault(name, [[] for _ in trials])[index].append(value)
    return {name: [np.array(v, dtype=float) for v in values]
            for name, values in per_signal.items()}


def _scalars(signals: dict) -> list[tuple[str, float]]:
    out = []
    for name, value in signals.items():
        if isinstance(value, bool):
            out.append((name, float(value)))
        elif isinstance(value, int | float):
            if np.isfinite(value):
                out.append((name, float(value)))
        elif isinstance(value, list) and len(value) <= 4:
            out += [(f"{name}[{i}]", float(v)) for i, v in enumerate(value)
                    if isinstance(v, int | float) and np.isfinite(v)]
    return out


def newcombe_interval(x1: int, n1: int, x2: int, n2: int, z: float = 1.96) -> tuple[float, float]:
    """Return Newcombe's hybrid score interval for p1 - p2 (successes x of trials n), built
    from each side's Wilson interval; (nan, nan) when a side has no trial."""
    if n1 == 0 or n2 == 0:
        return float("nan"), float("nan")
    p1, p2 = x1 / n1, x2 / n2
    l1, u1 = wilson_interval(x1, n1, z)
    l2, u2 = wilson_interval(x2, n2, z)
    d = p1 - p2
    return (d - np.sqrt((p1 - l1) ** 2 + (u2 - p2) ** 2),
            d + np.sqrt((u1 - p1) ** 2 + (p2 - l2) ** 2))


def wilson_interval(x: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """Return the Wilson score interval of a proportion, ``x`` successes in ``n`` > 0."""
    p = x / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return centre - half, centre + half


def trial_permutation_p(statistic, real: list, sim: list, rng: np.random.Generator,
                        permutations: int = PERMUTATIONS) -> tuple[float, float]:
    """Return (statistic, p-value) of ``statistic(real, sim)``, each side a list of per-trial
    items, against the null made by shuffling whole trials between the sides.

    A statistic with a ``batch(pooled, sides)`` attribute (its value for every row of a
    boolean matrix of which pooled trials form the first side) is computed for all
    permutations at once, on the same permutations the loop would draw."""
    observed = statistic(real, sim)
    pooled = real + sim
    n = len(real)
    batch = getattr(statistic, "batch", None)
    if batch is not None:
        sides = np.zeros((permutations, len(pooled)), dtype=bool)
        for row in range(permutations):
            sides[row, rng.permutation(len(pooled))[:n]] = True
        exceed = int(np.sum(batch(pooled, sides) >= observed - 1e-12))
        return float(observed), (exceed + 1) / (permutations + 1)
    exceed = 0
    for _ in range(permutations):
        order = rng.permutation(len(pooled))
        a = [pooled[i] for i in order[:n]]
        b = [pooled[i] for i in order[n:]]
        exceed += statistic(a, b) >= observed - 1e-12
    return float(observed), (exceed + 1) / (permutations + 1)


def _energy(real: list[np.ndarray], sim: list[np.ndarray]) -> float:
    a, b = np.concatenate(real), np.concatenate(sim)
    if len(a) == 0 or len(b) == 0:
        return 0.0
    return float(stats.energy_distance(a, b))


def _energy_batch(pooled: list[np.ndarray], sides: np.ndarray) -> np.ndarray:
    """Return the energy distance of every split in ``sides``, from the trials' block sums of
    |x - y| (the same V-statistic scipy's energy_distance computes)."""
    values = np.concatenate(pooled)
    trial = np.repeat(np.arange(len(pooled)), [len(v) for v in pooled])
    one_hot = np.zeros((len(values), len(pooled)))
    one_hot[np.arange(len(values)), trial] = 1.0
    blocks = one_hot.T @ np.abs(values[:, None] - values[None, :]) @ one_hot
    counts = one_hot.sum(axis=0)
    a, b = sides.astype(float), (~sides).astype(float)
    na, nb = a @ counts, b @ counts
    s_ab = np.sum((a @ blocks) * b, axis=1)
    s_aa = np.sum((a @ blocks) * a, axis=1)
    s_bb = np.sum((b @ blocks) * b, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        squared = 2 * s_ab / (na * nb) - s_aa / na ** 2 - s_bb / nb ** 2
    out = np.sqrt(np.maximum(np.nan_to_num(squared), 0.0))
    out[(na == 0) | (nb == 0)] = 0.0
    return out


_energy.batch = _energy_batch  # type: ignore[attr-defined]


def _rate_gap(real: list[tuple[int, int]], sim: list[tuple[int, int]]) -> float:
    """Return the two-proportion z of the sides' pooled rates (0 when either side has no
    attempt or the pooled rate is 0 or 1). Studentised, so that a side with more attempts (a
    later stage's failures bring retries) does not by itself look different under
    permutation."""
    x1, n1 = sum(s for _, s in real), sum(a for a, _ in real)
    x2, n2 = sum(s for _, s in sim), sum(a for a, _ in sim)
    if not n1 or not n2:
        return 0.0
    pooled = (x1 + x2) / (n1 + n2)
    spread = pooled * (1 - pooled) * (1 / n1 + 1 / n2)
    return abs(x1 / n1 - x2 / n2) / np.sqrt(spread) if spread > 0 else 0.0


def _rate_gap_batch(pooled: list[tuple[int, int]], sides: np.ndarray) -> np.ndarray:
    attempts = np.array([a for a, _ in pooled], dtype=float)
    successes = np.array([s for _, s in pooled], dtype=float)
    a, b = sides.astype(float), (~sides).astype(float)
    n1, n2, x1, x2 = a @ attempts, b @ attempts, a @ successes, b @ successes
    with np.errstate(divide="ignore", invalid="ignore"):
        p = (x1 + x2) / (n1 + n2)
        spread = p * (1 - p) * (1 / n1 + 1 / n2)
        z = np.abs(x1 / n1 - x2 / n2) / np.sqrt(spread)
    return np.where((n1 > 0) & (n2 > 0) & (spread > 0), np.nan_to_num(z), 0.0)


_rate_gap.batch = _rate_gap_batch  # type: ignore[attr-defined]


def fisher_p(real: StageCounts, sim: StageCounts) -> float:
    """Return Fisher's exact two-sided p-value of the two sides' pooled successes and failures.

    A stage's rate p-value is the larger of this and the trial permutation's. Trial
    permutation holds when records cluster by trial but not when the sides' trials differ in
    how many attempts they hold (a later stage's failures bring retries to every stage before
    it); Fisher's test holds then but not under clustering. A gap is named only where both
    agree."""
    x1, n1 = int(real.successes.sum()), int(real.attempts.sum())
    x2, n2 = int(sim.successes.sum()), int(sim.attempts.sum())
    return float(stats.fisher_exact([[x1, n1 - x1], [x2, n2 - x2]]).pvalue)


def refined_permutations(tests: int, alpha: float = ALPHA) -> int:
    """Return how many permutations let a p-value resolve well below alpha / tests, Holm's
    strictest threshold: 20 times past it, at most MAX_PERMUTATIONS."""
    return int(min(MAX_PERMUTATIONS, max(PERMUTATIONS, np.ceil(20 * tests / alpha))))


def holm(p_values: Sequence[float]) -> list[float]:
    """Return Holm's step-down adjusted p-values, in the order given."""
    order = np.argsort(p_values)
    adjusted = np.empty(len(p_values))
    running = 0.0
    for rank, index in enumerate(order):
        running = max(running, min(1.0, (len(p_values) - rank) * p_values[index]))
        adjusted[index] = running
    return adjusted.tolist()


def compare(real: Sequence[TrialRecord], sim: Sequence[TrialRecord], stages: Sequence[str],
            seed: int = 0, permutations: int = PERMUTATIONS, alpha: float = ALPHA,
            refine: bool = True) -> dict:
    """Return the stage-by-stage comparison: ``stages`` (name -> sim_rate, real_rate, ci on
    real_rate - sim_rate, rate_p, signals {name: statistic, p_value, p_adjusted}) and
    ``gap_stages``, the stages with a significant difference after Holm's adjustment over
    every test: the first to diverge along the chain first, then by adjusted p-value. With
    ``refine`` off, no test is run again with more permutations."""
    rng = np.random.default_rng(seed)
    out: dict[str, dict] = {}
    tests: list[tuple[str, str | None, float]] = []
    rerun: list[tuple[int, object, list, list]] = []
    for stage in stages:
        r, s = stage_counts(real, stage), stage_counts(sim, stage)
        lo, hi = newcombe_interval(int(r.successes.sum()), int(r.attempts.sum()),
                                   int(s.successes.sum()), int(s.attempts.sum()))
        entry = {"sim_rate": s.rate, "real_rate": r.rate, "ci": [lo, hi],
                 "real_attempts": int(r.attempts.sum()), "sim_attempts": int(s.attempts.sum()),
                 "signals": {}}
        if r.attempts.sum() and s.attempts.sum():
            sides = (list(zip(r.attempts, r.successes, strict=True)),
                     list(zip(s.attempts, s.successes, strict=True)))
            _, p = trial_permutation_p(_rate_gap, *sides, rng, permutations)
            p = max(p, fisher_p(r, s))
            entry["rate_p"] = p
            rerun.append((len(tests), _rate_gap, *sides))
            tests.append((stage, None, p))
        real_signals, sim_signals = signal_values(real, stage), signal_values(sim, stage)
        for name in sorted(set(real_signals) & set(sim_signals)):
            a, b = real_signals[name], sim_signals[name]
            if sum(map(len, a)) < MIN_VALUES or sum(map(len, b)) < MIN_VALUES:
                continue
            statistic, p = trial_permutation_p(_energy, a, b, rng, permutations)
            entry["signals"][name] = {"statistic": statistic, "p_value": p}
            rerun.append((len(tests), _energy, a, b))
            tests.append((stage, name, p))
        out[stage] = entry
    # A p-value at the floor of the first permutations cannot clear Holm's threshold: refine.
    many = refined_permutations(len(tests), alpha)
    for index, statistic, a, b in rerun:
        stage, name, p = tests[index]
        if refine and p < REFINE_BELOW and many > permutations:
            _, p = trial_permutation_p(statistic, a, b, rng, many)
            if name is None:
                p = max(p, fisher_p(stage_counts(real, stage), stage_counts(sim, stage)))
            tests[index] = (stage, name, p)
            target = out[stage] if name is None else out[stage]["signals"][name]
            target["rate_p" if name is None else "p_value"] = p
    adjusted = holm([p for *_, p in tests])
    best: dict[str, float] = {}
    for (stage, name, _), q in zip(tests, adjusted, strict=True):
        if name is None:
            out[stage]["rate_p_adjusted"] = q
        else:
            out[stage]["signals"][name]["p_adjusted"] = q
        best[stage] = min(best.get(stage, 1.0), q)
    gaps = [s for s in stages if best.get(s, 1.0) < alpha]
    ordered = gaps[:1] + sorted(gaps[1:], key=lambda s: best[s])
    return {"stages": out, "gap_stages": ordered, "tests": len(tests), "alpha": alpha}


def calibration(sim: Sequence[TrialRecord], stages: Sequence[str], splits: int = 20,
                seed: int = 0, permutations: int = 199) -> float:
    """Return how often ``compare`` names a gap between two random halves of ``sim``: the
    false-alarm rate the method has on data where there is none (should stay near ALPHA or
    below, Holm being conservative)."""
    rng = np.random.default_rng(seed)
    alarms = 0
    for split in range(splits):
        order = rng.permutation(len(sim))
        half = len(sim) // 2
        a = [sim[i] for i in order[:half]]
        b = [sim[i] for i in order[half:]]
        alarms += bool(compare(a, b, stages, seed=split, permutations=permutations)["gap_stages"])
    return alarms / splits
