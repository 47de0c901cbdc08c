"""Which effect explains the gap, with what parameters, and how far it closes the gap on trials
the fit never saw.

The real trials are split by name order into a calibration half (1st, 3rd, ...) and a held-out
half (2nd, 4th, ...). Everything a fit uses comes from the calibration half and the sim:

1. **Gap summaries.** The summaries (``features``: each trial's features in units of the sim's
   trial-to-trial spread) whose calibration trials differ from the sim's: in mean (Welch's t
   beyond ``SELECT_T``), or in distribution (the signal's trial-permutation energy test of
   ``where``, run on the calibration half alone, under ``FLAG_P``). The gap is measured on
   these alone.
2. **Fit.** For each candidate a surrogate, trained on its bank, predicts how each gap summary
   shifts with the parameters (a Gaussian process) and how much the candidate scatters it
   from trial to trial (an error drawn per episode with a random sign moves no mean, it
   widens the spread). The fit maximises the Gaussian synthetic likelihood of the calibration
   trials (mean and spread both), on a grid and then refined. Its interval is the 2.5-97.5
   percentile of the fits to bootstrap resamples of the calibration and the sim trials.
3. **How far.** The gap on the held-out half, before and after, is one number:

       gap = sum over gap summaries j of (t_j^2 - 1) + (u_j^2 - 1)

   with ``t_j`` Welch's t of the held-out mean against the model's (the sim's mean, or the
   sim's mean plus the fitted shift), and ``u_j`` the held-out spread against the model's,
   ``((n - 1) r - (n - 1)) / sqrt(2 (n - 1))`` with r the ratio of the held-out variance to
   the model's (the sim's variance plus the candidate's scatter). A right model leaves each
   square at 1 on average, so the gap is 0 on average when nothing is missing. Closure is
   1 - gap_after / gap_before.
4. **Pairs.** When no single candidate closes half the gap, or the best still leaves a
   significant residual (below), the best ``PAIR_POOL`` are tried in pairs, their shifts and
   scatters added (the effects taken not to interact), fitted jointly, and each member's share
   of the pair's closure given by its Shapley value. Pairs are also tried when the best leaves
   a stage's own gap more than half open. A pair replaces the best single candidate only when
   it closes ``PAIR_GAIN`` more, or, closing no less, clears a significant residual or a stage
   the single leaves open; and never when a member's Shapley share is under
   ``PAIR_MIN_SHARE`` of the pair's closure, unless the pair closes a stage that its
   stronger member alone leaves open.
5. **Unexplained.** When the best model closes less than half the held-out gap, or its
   held-out residual on any gap summary is significant
   (Welch's t on the mean and a Brown-Forsythe test on the spread, Holm-adjusted together),
   the diagnosis
   says unexplained and names what still disagrees, rather than forcing an effect.
"""

from __future__ import annotations

import warnings
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize, stats
from sklearn.exceptions import ConvergenceWarning
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

from .bank import Bank
from .features import stage_of
from .where import ALPHA, holm

SELECT_T = 3.0
"""A summary joins the gap when its calibration mean is this many standard errors from the sim."""
FLAG_P = 0.01
"""... or when the calibration half's trial-permutation test of its signal (``where``) is
under this, unadjusted."""
MIN_SELECTED = 3
"""Fewer gap summaries than this are made up with the next largest t."""
SPREAD_FLOOR = 0.25
"""Smallest trial-to-trial spread a summary is given (summaries are in units of the sim's
spread, so 1 is typical)."""
GRID_1D, GRID_ND = 201, 1024
BOOTSTRAPS = 200
PAIR_POOL = 4
PAIR_GAIN = 0.1
PAIR_MIN_SHARE = 0.1
"""A pair whose smaller Shapley share is under this fraction of its closure is not named."""
STAGE_ALPHA = 0.01
HALF = 0.5


def split_trials(n: int) -> tuple[list[int], list[int]]:
    """Return the calibration and held-out indices of ``n`` trials in name order: every other
    trial, so neither half is the early or the late part of a campaign."""
    return list(range(0, n, 2)), list(range(1, n, 2))


@dataclass(frozen=True)
class Sides:
    """Summaries of the three sides, as arrays of trials by summaries."""

    names: tuple[str, ...]
    sim: np.ndarray
    calibration: np.ndarray
    heldout: np.ndarray
    spread: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        spread = np.nanstd(self.sim, axis=0, ddof=1) if len(self.sim) > 1 else \
            np.ones(len(self.names))
        object.__setattr__(self, "spread", np.fmax(np.nan_to_num(spread, nan=1.0),
                                                   SPREAD_FLOOR))


def _mean_n(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    n = np.sum(np.isfinite(values), axis=0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        mean = np.nanmean(values, axis=0) if len(values) else np.full(values.shape[1], np.nan)
    return mean, n


def select_gap_summaries(sides: Sides, flagged: Sequence[str] = ()) -> list[int]:
    """Return the indices of the gap summaries: those ``flagged`` (features of the signals a
    comparison of the calibration half with the sim found different) and those whose
    calibration mean is more than SELECT_T Welch standard errors from the sim's, the most
    different first; made up to MIN_SELECTED with the next largest t."""
    t = np.abs(standard_errors(sides.calibration, sides.sim, sides.spread))
    order = [int(j) for j in np.argsort(-np.nan_to_num(t)) if np.isfinite(t[j])]
    flagged = set(flagged)
    chosen = [j for j in order if t[j] > SELECT_T or sides.names[j] in flagged]
    rest = [j for j in order if j not in chosen]
    return chosen + rest[:max(0, MIN_SELECTED - len(chosen))]


def flagged_features(calibration_where: dict, p_below: float = FLAG_P) -> list[str]:
    """Return the features of every test a "where" comparison of the calibration half with the
    sim found under ``p_below`` (unadjusted): a stage's rate test flags its ``rate`` and
    ``attempts``, a signal's its mean and spread, the duration its ``sim_s``."""
    from .where import DURATION

    out = []
    for stage, entry in calibration_where["stages"].items():
        if entry.get("rate_p", 1.0) < p_below:
            out += [f"{stage}:rate", f"{stage}:attempts"]
        for name, test in entry["signals"].items():
            if test["p_value"] < p_below:
                base = f"{stage}:sim_s" if name == DURATION else f"{stage}:{name}"
                out += [base, f"{base}:sd"]
    return out


def spread_p(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Return the p-value of the Brown-Forsythe test (Levene's about the median, robust to
    outliers and to counts) that sides a and b spread alike, per summary (NaN with under 3
    values a side or no spread at all)."""
    p = np.full(a.shape[1], np.nan)
    for j in range(a.shape[1]):
        x, y = a[:, j][np.isfinite(a[:, j])], b[:, j][np.isfinite(b[:, j])]
        if len(x) >= 3 and len(y) >= 3 and (np.ptp(x) > 0 or np.ptp(y) > 0):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                p[j] = stats.levene(x, y, center="median").pvalue
    return np.nan_to_num(p, nan=1.0)


def standard_errors(a: np.ndarray, b: np.ndarray, spread: np.ndarray) -> np.ndarray:
    """Return (mean a - mean b) in Welch standard errors (each side's own spread, neither
    under ``spread``), per summary; NaN with under 2 values a side."""
    ma, na = _mean_n(a)
    mb, nb = _mean_n(b)
    ok = (na >= 2) & (nb >= 2)
    t = np.full(len(spread), np.nan)
    sa, sb = _spread(a, spread), _spread(b, spread)
    t[ok] = (ma[ok] - mb[ok]) / np.sqrt(sa[ok] ** 2 / na[ok] + sb[ok] ** 2 / nb[ok])
    return t


def _spread(values: np.ndarray, floor: np.ndarray) -> np.ndarray:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        sd = np.nanstd(values, axis=0, ddof=1) if len(values) > 1 else np.zeros(len(floor))
    return np.fmax(np.nan_to_num(sd), floor)


@dataclass(frozen=True)
class Prediction:
    """A surrogate's prediction at some points, each array (points, summaries): the mean shift,
    the variance of that mean, and the scatter the candidate adds to one trial (variance)."""

    shift: np.ndarray
    variance: np.ndarray
    scatter: np.ndarray

    def __add__(self, other: Prediction) -> Prediction:
        return Prediction(self.shift + other.shift, self.variance + other.variance,
                          self.scatter + other.scatter)

    def at(self, index) -> Prediction:
        return Prediction(self.shift[index], self.variance[index], self.scatter[index])


class Surrogate:
    """How a candidate changes each gap summary, as a function of its unit parameters, learned
    from its bank's paired shifts (bank run minus the plain sim trial on the same seed): per
    summary a Gaussian process for the mean shift, and a quadratic for the variance of the
    shifts about it (an error drawn per episode with a random sign scatters more as it
    grows)."""

    def __init__(self, bank: Bank, bank_summaries: np.ndarray, sim_summaries: np.ndarray,
                 columns: Sequence[int]) -> None:
        self.d = bank.units.shape[1]
        self.models: list[tuple[GaussianProcessRegressor | float, np.ndarray]] = []
        sim_mean, _ = _mean_n(sim_summaries)
        for j in columns:
            paired = sim_summaries[bank.pairs, j]
            shift = bank_summaries[:, j] - np.where(np.isfinite(paired), paired, sim_mean[j])
            ok = np.isfinite(shift)
            model = _fit_gp(bank.units[ok], shift[ok])
            self.models.append((model, _scatter_model(bank.units[ok], shift[ok], model)))

    def predict(self, units: np.ndarray) -> Prediction:
        """Return the prediction at ``units`` (points, parameters)."""
        means, variances, scatters = [], [], []
        features = _scatter_features(units)
        for model, line in self.models:
            if isinstance(model, float):
                means.append(np.full(len(units), model))
                variances.append(np.zeros(len(units)))
            else:
                mu, sd = model.predict(units, return_std=True)
                means.append(mu)
                variances.append(sd ** 2)
            scatters.append(np.maximum(features @ line, 0.0))
        return Prediction(*(np.array(v).T for v in (means, variances, scatters)))


def _fit_gp(x: np.ndarray, y: np.ndarray) -> GaussianProcessRegressor | float:
    if len(y) < 4 or np.ptp(y) == 0:
        return float(np.mean(y)) if len(y) else 0.0
    # Length scales of at least 0.3 of the prior: effects change smoothly over their range,
    # and a shorter scale would read the bank's scatter as structure.
    kernel = ConstantKernel(1.0, (1e-3, 1e3)) * RBF(np.full(x.shape[1], 0.5), (0.3, 20.0)) \
        + WhiteKernel(0.1, (1e-5, 10.0))
    model = GaussianProcessRegressor(kernel, normalize_y=True, n_restarts_optimizer=0,
                                     random_state=0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        model.fit(x, y)
    # The white-noise term is the bank's scatter, modelled apart: leave it out of the mean's.
    model.kernel_ = model.kernel_.k1
    return model


def _scatter_model(x: np.ndarray, y: np.ndarray, model) -> np.ndarray:
    """Return the coefficients of the shifts' variance about the mean as a quadratic in each
    unit parameter (least squares on the squared residuals), so that a scatter growing like
    the parameter (a random sign times a bias) is followed without assuming a shape."""
    features = _scatter_features(x)
    if len(y) < features.shape[1] + 2:
        return np.zeros(features.shape[1])
    mean = np.full(len(y), model) if isinstance(model, float) else model.predict(x)
    coef, *_ = np.linalg.lstsq(features, (y - mean) ** 2, rcond=None)
    return coef


def _scatter_features(units: np.ndarray) -> np.ndarray:
    return np.column_stack([np.ones(len(units)), units, units ** 2])


def unit_grid(d: int) -> np.ndarray:
    """Return the points a fit searches first: a fine line for one parameter, a Sobol set of
    GRID_ND for more."""
    if d == 1:
        return np.linspace(0, 1, GRID_1D)[:, None]
    from scipy.stats import qmc

    return qmc.Sobol(d, scramble=True, seed=0).random(GRID_ND)


@dataclass
class Fit:
    """A candidate (or pair) fitted on the calibration half and scored on the held-out half."""

    effects: list[str]
    params: list[dict[str, float]]
    interval: list[dict[str, list[float]]]
    units: list[np.ndarray]
    closure: float
    gap_after: float
    gap_after_by_stage: dict[str, float]
    residual: list[tuple[int, float]]
    shapley: list[float] | None = None

    def leaves_residual(self, alpha: float) -> bool:
        """Return whether any held-out residual stays significant at ``alpha``."""
        return any(p < alpha for _, p in self.residual)


@dataclass(frozen=True)
class Moments:
    """The calibration side's numbers a fit needs, per gap summary: its mean less the sim's,
    its variance (about its own mean, divided by n), its count, and the sim's variance."""

    target: np.ndarray
    variance: np.ndarray
    n: np.ndarray
    sim_variance: np.ndarray
    sim_n: np.ndarray

    @classmethod
    def of(cls, cal: np.ndarray, sim: np.ndarray) -> Moments:
        cal_mean, n = _mean_n(cal)
        sim_mean, sim_n = _mean_n(sim)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            variance = np.nan_to_num(np.nanvar(cal, axis=0)) if len(cal) else np.zeros(len(n))
        floor = np.full(cal.shape[1], SPREAD_FLOOR)
        return cls(cal_mean - sim_mean, variance, n, _spread(sim, floor) ** 2, sim_n)

    def nll(self, p: Prediction) -> np.ndarray:
        """Return the negative log Gaussian synthetic likelihood of the calibration trials
        under the prediction ``p``, summed over gap summaries (one value per point of p)."""
        v = self.sim_variance + p.scatter
        # The model's mean is itself uncertain (the sim's mean, the surrogate).
        m_var = self.sim_variance / np.maximum(self.sim_n, 1) + p.variance
        terms = self.n * ((self.variance + (self.target - p.shift) ** 2) / (v + m_var)
                          + np.log(v + m_var))
        return np.sum(np.where(np.isfinite(self.target) & (self.n > 0), terms, 0.0), axis=-1)


class Explainer:
    """Fits candidates to the calibration half and scores them on the held-out half."""

    def __init__(self, sides: Sides, columns: Sequence[int], seed: int = 0) -> None:
        self.sides = sides
        self.columns = list(columns)
        rng = np.random.default_rng(seed)
        floor = np.full(len(self.columns), SPREAD_FLOOR)
        sim, cal, held = (v[:, self.columns] for v in (sides.sim, sides.calibration,
                                                        sides.heldout))
        self.moments = Moments.of(cal, sim)
        self.sim, self.held = sim, held
        self.sim_mean, self.sim_n = _mean_n(sim)
        self.held_mean, self.held_n = _mean_n(held)
        self.sim_var = _spread(sim, floor) ** 2
        self.held_var = _spread(held, floor) ** 2
        # Bootstrap resamples of the calibration and sim trials, the same for every candidate
        # so that their intervals are comparable.
        self.boots = [Moments.of(cal[rng.integers(len(cal), size=len(cal))],
                                 sim[rng.integers(len(sim), size=len(sim))])
                      for _ in range(BOOTSTRAPS)]

    # -- the gap --------------------------------------------------------------------------

    def _or_plain(self, p: Prediction | None) -> Prediction:
        """Return ``p``, or the plain sim's prediction (no shift, no scatter) for None."""
        zeros = np.zeros(len(self.columns))
        return p or Prediction(zeros, zeros, zeros)

    def _tests(self, p: Prediction | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return, per gap summary, the held-out mean's t and spread's u against the model
        "sim plus p" (the plain sim when None), and whether the summary can be tested."""
        p = self._or_plain(p)
        nh, ns = np.maximum(self.held_n, 2), np.maximum(self.sim_n, 2)
        ok = np.isfinite(self.held_mean) & np.isfinite(self.sim_mean) & (self.held_n >= 3)
        model_var = self.sim_var + p.scatter
        se = np.sqrt(self.held_var / nh + self.sim_var / ns + p.variance)
        t = np.where(ok, (self.held_mean - self.sim_mean - p.shift) / se, 0.0)
        df = nh - 1
        u = np.where(ok, (df * self.held_var / model_var - df) / np.sqrt(2 * df), 0.0)
        return t, u, ok

    def gap_terms(self, p: Prediction | None = None) -> np.ndarray:
        """Return each gap summary's term of the held-out gap with the model "sim plus p":
        t^2 - 1 + u^2 - 1."""
        t, u, ok = self._tests(p)
        return np.where(ok, t ** 2 - 1.0 + u ** 2 - 1.0, 0.0)

    def gap(self, p: Prediction | None = None) -> float:
        """Return the held-out gap with the model "sim plus p"."""
        return float(np.sum(self.gap_terms(p)))

    def gap_by_stage(self, p: Prediction | None = None) -> dict[str, float]:
        """Return the held-out gap's terms summed per stage."""
        out: dict[str, float] = {}
        for j, term in zip(self.columns, self.gap_terms(p), strict=True):
            stage = stage_of(self.sides.names[j])
            out[stage] = out.get(stage, 0.0) + float(term)
        return out

    def residual_p(self, p: Prediction | None) -> list[tuple[int, float]]:
        """Return (summary index, Holm-adjusted p) of each gap summary's held-out residual
        against the model, the smaller of its mean's (Welch's t, Welch-Satterthwaite degrees
        of freedom) and its spread's (Brown-Forsythe against the sim's trials widened to the
        model's spread), all adjusted together."""
        p = self._or_plain(p)
        t, _, ok = self._tests(p)
        if not ok.any():
            return []
        nh, ns = np.maximum(self.held_n, 2), np.maximum(self.sim_n, 2)
        a, b = self.held_var / nh, self.sim_var / ns + p.variance
        df = (a + b) ** 2 / (a ** 2 / (nh - 1) + b ** 2 / (ns - 1))
        p_mean = 2 * stats.t.sf(np.abs(t), df)
        widen = np.sqrt((self.sim_var + p.scatter) / self.sim_var)
        model = self.sim_mean + p.shift + (self.sim - self.sim_mean) * widen
        p_spread = spread_p(self.held, model)
        index = [j for j, good in zip(self.columns, ok, strict=True) if good]
        adjusted = holm(np.concatenate([p_mean[ok], p_spread[ok]]).tolist())
        m = len(index)
        return [(j, min(adjusted[i], adjusted[m + i])) for i, j in enumerate(index)]

    # -- fitting --------------------------------------------------------------------------

    def fit(self, surrogate: Surrogate,
            candidate) -> tuple[Fit, tuple[np.ndarray, Prediction]]:
        """Return the candidate's fit, and its grid with the prediction on it (for pairs)."""
        grid = unit_grid(surrogate.d)
        on_grid = surrogate.predict(grid)
        best = int(np.argmin(self.moments.nll(on_grid)))
        unit = self._refine(surrogate, grid[best])
        picks = [int(np.argmin(m.nll(on_grid))) for m in self.boots]
        return self._scored([candidate.type_name], [candidate], [unit], [grid[picks]],
                            surrogate.predict(unit[None]).at(0),
                            on_grid.shift[picks]), (grid, on_grid)

    def _scored(self, names, candidates, units, boots, p: Prediction,
                boot_shifts: np.ndarray) -> Fit:
        # The fitted parameters are themselves uncertain: their bootstrap spread, carried
        # through the surrogate, joins the model's variance.
        p = Prediction(p.shift, p.variance + np.var(boot_shifts, axis=0), p.scatter)
        return Fit(list(names), [c.params(u) for c, u in zip(candidates, units, strict=True)],
                   [_interval(c, b) for c, b in zip(candidates, boots, strict=True)], units,
                   closure=float("nan"), gap_after=self.gap(p),
                   gap_after_by_stage=self.gap_by_stage(p), residual=self.residual_p(p))

    def _refine(self, surrogate: Surrogate, start: np.ndarray) -> np.ndarray:
        def loss(u: np.ndarray) -> float:
            return float(self.moments.nll(surrogate.predict(u[None]).at(0)))

        result = optimize.minimize(loss, start, method="L-BFGS-B",
                                   bounds=[(0.0, 1.0)] * len(start))
        return result.x if result.fun <= loss(start) else start

    def fit_pair(self, names: tuple[str, str], grids: tuple[np.ndarray, np.ndarray],
                 predictions: tuple[Prediction, Prediction], candidates: tuple,
                 starts: tuple[int, int]) -> Fit:
        """Return the joint fit of two candidates whose shifts and scatters add up, by
        alternating grid searches from their single fits; bootstrap intervals the same way."""
        pa, pb = predictions

        def solve(m: Moments) -> tuple[int, int]:
            a, b = starts
            for _ in range(4):
                a = int(np.argmin(m.nll(pa + pb.at(b))))
                b = int(np.argmin(m.nll(pa.at(a) + pb)))
            return a, b

        a, b = solve(self.moments)
        boots = [solve(m) for m in self.boots]
        return self._scored(names, candidates, [grids[0][a], grids[1][b]],
                            [np.array([grids[0][i] for i, _ in boots]),
                             np.array([grids[1][k] for _, k in boots])],
                            pa.at(a) + pb.at(b),
                            np.array([pa.shift[i] + pb.shift[k] for i, k in boots]))


def _interval(candidate, boots: np.ndarray) -> dict[str, list[float]]:
    lo = candidate.params(np.percentile(boots, 2.5, axis=0))
    hi = candidate.params(np.percentile(boots, 97.5, axis=0))
    return {name: [lo[name], hi[name]] for name in candidate.parameters}


def grid_index(grid: np.ndarray, unit: np.ndarray) -> int:
    """Return the grid point nearest ``unit``."""
    return int(np.argmin(np.sum((grid - unit) ** 2, axis=1)))


def explain(sides: Sides, banks: Sequence[Bank], bank_summaries: Sequence[np.ndarray],
            seed: int = 0, alpha: float = ALPHA, flagged: Sequence[str] = ()) -> dict:
    """Return "which" and "how far": the ranking of the candidates by held-out closure, the
    best single candidate or pair (None when unexplained), the gap before and after, and what
    still disagrees.

    ``bank_summaries[i]`` are the summaries of ``banks[i]``'s trials, in ``sides.names``;
    ``flagged`` the features a comparison of the calibration half alone found different.
    """
    columns = select_gap_summaries(sides, flagged)
    explainer = Explainer(sides, columns, seed)
    before = explainer.gap()
    stage_before = explainer.gap_by_stage()
    sizes = Counter(stage_of(sides.names[j]) for j in columns)
    out: dict = {"gap_summaries": [sides.names[j] for j in columns],
                 "calibration_trials": len(sides.calibration),
                 "heldout_trials": len(sides.heldout), "gap_before": before,
                 "gap_before_by_stage": stage_before}
    fits, predictions = [], {}
    for bank, summaries in zip(banks, bank_summaries, strict=True):
        surrogate = Surrogate(bank, summaries, sides.sim, columns)
        fit, predictions[bank.candidate.type_name] = explainer.fit(surrogate, bank.candidate)
        fit.closure = _closure(before, fit.gap_after)
        fits.append((fit, bank.candidate))
    fits.sort(key=lambda fc: -np.nan_to_num(fc[0].closure, nan=-np.inf))
    best: Fit | None = fits[0][0] if fits else None
    if best is not None and (not best.closure >= HALF or best.leaves_residual(alpha)
                             or _unclosed(best, stage_before, sizes)):
        pool = fits[:PAIR_POOL]
        for i in range(len(pool)):
            for k in range(i + 1, len(pool)):
                (fa, ca), (fb, cb) = pool[i], pool[k]
                ga, pa = predictions[ca.type_name]
                gb, pb = predictions[cb.type_name]
                pair = explainer.fit_pair((ca.type_name, cb.type_name), (ga, gb), (pa, pb),
                                          (ca, cb), (grid_index(ga, fa.units[0]),
                                                     grid_index(gb, fb.units[0])))
                pair.closure = _closure(before, pair.gap_after)
                half = (pair.closure - fa.closure - fb.closure) / 2
                pair.shapley = [fa.closure + half, fb.closure + half]
                if min(pair.shapley) < PAIR_MIN_SHARE * pair.closure \
                        and not _closes_a_stage(pair, (fa, fb), stage_before, sizes):
                    continue  # a member that adds next to nothing is not named
                if _pair_better(pair, best, alpha, stage_before, sizes):
                    best = pair
    out["ranking"] = [_entry(f, 0) for f, _ in fits]
    residual = best.residual if best is not None else explainer.residual_p(None)
    disagree = [sides.names[j] for j, p in residual if p < alpha]
    unexplained = bool(disagree) or best is None or not best.closure >= HALF
    out["unexplained"] = unexplained and before > 0
    out["residual_signals"] = disagree
    out["residual_stages"] = list(dict.fromkeys(stage_of(n) for n in disagree))
    if best is None or out["unexplained"] or before <= 0:
        out["best"] = None
        out["gap_after"] = before if best is None else best.gap_after
        out["gap_after_by_stage"] = out["gap_before_by_stage"] if best is None \
            else best.gap_after_by_stage
        out["closest"] = None if best is None else _best(best)
    else:
        out["best"] = _best(best)
        out["gap_after"] = best.gap_after
        out["gap_after_by_stage"] = best.gap_after_by_stage
    out["closure_heldout"] = _closure(before, out["gap_after"])
    return out


def _unclosed(fit: Fit, before: dict[str, float], sizes: Mapping[str, int]) -> list[str]:
    """Return the stages whose held-out gap ``fit`` leaves more than half open and still
    significant: a second effect at another stage, hidden in an overall closure carried by a
    larger first one. A stage's gap is significant when its sum of squares, t^2 + u^2 over
    its k gap summaries, passes the 99th percentile of chi-squared with 2k degrees of freedom
    (what a right model gives)."""
    out = []
    for stage, gap in before.items():
        after = fit.gap_after_by_stage.get(stage, 0.0)
        k = sizes.get(stage, 0)
        if k and after > HALF * gap and after + 2 * k > stats.chi2.ppf(1 - STAGE_ALPHA, 2 * k):
            out.append(stage)
    return out


def _closes_a_stage(pair: Fit, members: tuple[Fit, Fit], before: dict[str, float],
                    sizes: Mapping[str, int]) -> bool:
    """Return whether the pair closes a stage that its stronger member alone leaves open: the
    weaker may add little to an overall closure that the stronger carries, and still be all
    there is at its own stage."""
    stronger = max(members, key=lambda f: np.nan_to_num(f.closure, nan=-np.inf))
    return bool(set(_unclosed(stronger, before, sizes)) - set(_unclosed(pair, before, sizes)))


def _pair_better(pair: Fit, best: Fit, alpha: float, before: dict[str, float],
                 sizes: Mapping[str, int]) -> bool:
    """Return whether a pair explains more than ``best``: it closes PAIR_GAIN more of the gap,
    or, closing no less, it clears a significant residual or closes a stage that ``best``
    leaves open. A second effect has to earn its place; otherwise the simpler model stands."""
    closure = np.nan_to_num(best.closure, nan=-np.inf)
    if pair.closure >= closure + PAIR_GAIN:
        return True
    if pair.closure < closure - 1e-3:
        return False
    cleared = best.leaves_residual(alpha) and not pair.leaves_residual(alpha)
    return cleared or \
        len(_unclosed(pair, before, sizes)) < len(_unclosed(best, before, sizes))


def _closure(before: float, after: float) -> float:
    return float(1 - after / before) if before > 0 else float("nan")


def _entry(fit: Fit, member: int, share: float | None = None) -> dict:
    entry = {"effect": fit.effects[member], "params": fit.params[member],
             "interval": fit.interval[member], "closure_heldout": fit.closure}
    if share is not None:
        entry["shapley_closure"] = share
    return entry


def _best(fit: Fit) -> dict | list[dict]:
    if len(fit.effects) == 1:
        return _entry(fit, 0)
    return [_entry(fit, i, fit.shapley[i] if fit.shapley else None)
            for i in range(len(fit.effects))]
