"""Gaussian processes on grasp latents: the operator's three kinds of label, learned from a few.

- ``GoodBadGP``: classification, the probability that the operator calls a grasp good;
- ``ScoreGP``: regression of the operator's score in [0, 1];
- ``CorrectionGP``: regression of the operator's correction (along the jaw axis, across it,
  dtheta: the grasp's own frame, in which the crop is cut), which moves a proposed grasp to the
  one the operator would have chosen; ``nearest_candidate`` then picks the
  proposed grasp closest to the corrected one (the planner's grasps are a discrete set, so a
  correction that is only roughly right still lands on the right grasp).

Each takes latents already standardised (``TrainedVAE.standardise``) and uses an isotropic
RBF (or Matern 5/2) kernel times a constant, plus a white-noise kernel for the regressions (the
classifier's likelihood already allows for mislabelled grasps), fitted by maximum likelihood
with one optimiser start: with 60 labels fitting and predicting take a fraction of a second.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from sklearn.exceptions import ConvergenceWarning
from sklearn.gaussian_process import GaussianProcessClassifier, GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, Kernel, Matern, WhiteKernel

KERNELS = ("rbf", "matern")
ANGLE_SCALE_PX = 20.0
"""How many pixels a radian of jaw angle counts as when a corrected grasp is compared with the
candidates: a quarter turn is as different as about 30 px (15 mm at 1 m)."""


def make_kernel(dims: int, kind: str = "rbf", noise: bool = True) -> Kernel:
    """Return constant x RBF (or Matern 5/2) [+ white noise] for ``dims``-dimensional
    standardised inputs, the length scale starting at sqrt(dims). Raises ValueError for an
    unknown ``kind``."""
    if kind not in KERNELS:
        raise ValueError(f"unknown kernel '{kind}'; expected one of {list(KERNELS)}")
    start = float(np.sqrt(max(dims, 1)))
    base = (RBF(start, (1e-2, 1e3)) if kind == "rbf"
            else Matern(start, (1e-2, 1e3), nu=2.5))
    kernel = ConstantKernel(1.0, (1e-2, 1e2)) * base
    return kernel + WhiteKernel(0.1, (1e-5, 1.0)) if noise else kernel


def _inputs(latents: np.ndarray) -> np.ndarray:
    """Return ``latents`` as a 2-D float64 array. Raises ValueError otherwise."""
    x = np.asarray(latents, np.float64)
    if x.ndim != 2 or len(x) == 0:
        raise ValueError(f"latents must be a non-empty (N, D) array, not shape {x.shape}")
    return x


@dataclass
class GoodBadGP:
    """A GP classifier of good (True) and bad grasps; with one class only among the labels it
    predicts that class's share (1 or 0) for every grasp."""

    kernel: str = "rbf"
    _model: GaussianProcessClassifier | None = None
    _constant: float | None = None

    def fit(self, latents: np.ndarray, good: np.ndarray) -> GoodBadGP:
        """Fit to ``latents`` (N, D) labelled ``good`` (N,) bool; return self. Raises
        ValueError when the two do not match."""
        x, y = _inputs(latents), np.asarray(good, bool)
        if y.shape != (len(x),):
            raise ValueError(f"{len(x)} latents but labels of shape {y.shape}")
        if y.all() or not y.any():
            self._model, self._constant = None, float(y[0])
            return self
        model = GaussianProcessClassifier(make_kernel(x.shape[1], self.kernel, noise=False),
                                          n_restarts_optimizer=0, random_state=0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            model.fit(x, y)
        self._model, self._constant = model, None
        return self

    def prob_good(self, latents: np.ndarray) -> np.ndarray:
        """Return the probability (N,) that each grasp is good. Raises RuntimeError before
        ``fit``."""
        x = _inputs(latents)
        if self._model is None:
            if self._constant is None:
                raise RuntimeError("the classifier has not been fitted")
            return np.full(len(x), self._constant)
        return self._model.predict_proba(x)[:, list(self._model.classes_).index(True)]

    def predict(self, latents: np.ndarray) -> np.ndarray:
        """Return whether each grasp (N,) is predicted good (probability above a half)."""
        return self.prob_good(latents) > 0.5


def most_uncertain(classifier: GoodBadGP, latents: np.ndarray,
                   labelled: np.ndarray) -> int:
    """Return the index of the grasp (a row of ``latents``) the fitted ``classifier`` is least
    sure of, its probability of good nearest a half, among those not in ``labelled``: the one
    to ask the operator about next. Raises ValueError when every grasp is labelled."""
    p = classifier.prob_good(latents)
    doubt = -np.abs(p - 0.5)
    doubt[np.asarray(labelled, dtype=np.int64)] = -np.inf
    if not np.isfinite(doubt).any():
        raise ValueError("every grasp is labelled already")
    return int(np.argmax(doubt))


def _regressor(dims: int, kind: str) -> GaussianProcessRegressor:
    return GaussianProcessRegressor(make_kernel(dims, kind), normalize_y=True,
                                    n_restarts_optimizer=0, random_state=0)


@dataclass
class ScoreGP:
    """A GP regression of the operator's score; predictions are clipped to [0, 1]."""

    kernel: str = "rbf"
    _model: GaussianProcessRegressor | None = None

    def fit(self, latents: np.ndarray, score: np.ndarray) -> ScoreGP:
        """Fit to ``latents`` (N, D) scored ``score`` (N,); return self. Raises ValueError
        when the two do not match."""
        x, y = _inputs(latents), np.asarray(score, np.float64)
        if y.shape != (len(x),):
            raise ValueError(f"{len(x)} latents but scores of shape {y.shape}")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            self._model = _regressor(x.shape[1], self.kernel).fit(x, y)
        return self

    def predict(self, latents: np.ndarray, return_std: bool = False
                ) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
        """Return the predicted score (N,) in [0, 1], and its standard deviation with
        ``return_std``. Raises RuntimeError before ``fit``."""
        if self._model is None:
            raise RuntimeError("the score regression has not been fitted")
        mean, std = self._model.predict(_inputs(latents), return_std=True)
        mean = np.clip(mean, 0.0, 1.0)
        return (mean, std) if return_std else mean


@dataclass
class CorrectionGP:
    """A GP regression of the correction (along the grasp axis, across it, dtheta) in the
    grasp's own frame (``model.to_grasp_frame``), one shared kernel, each output scaled to
    unit spread."""

    kernel: str = "rbf"
    _model: GaussianProcessRegressor | None = None

    def fit(self, latents: np.ndarray, correction: np.ndarray) -> CorrectionGP:
        """Fit to ``latents`` (N, D) corrected by ``correction`` (N, 3); return self. Raises
        ValueError when the two do not match."""
        x, y = _inputs(latents), np.asarray(correction, np.float64)
        if y.shape != (len(x), 3):
            raise ValueError(f"{len(x)} latents but corrections of shape {y.shape}")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            self._model = _regressor(x.shape[1], self.kernel).fit(x, y)
        return self

    def predict(self, latents: np.ndarray) -> np.ndarray:
        """Return the predicted corrections (N, 3). Raises RuntimeError before ``fit``."""
        if self._model is None:
            raise RuntimeError("the correction regression has not been fitted")
        return np.asarray(self._model.predict(_inputs(latents))).reshape(-1, 3)


def corrected_grasp(grasps: np.ndarray, correction: np.ndarray) -> np.ndarray:
    """Return grasps (N, 3 as x, y, angle: image or floor) moved by corrections (N, 3) given
    in each grasp's own frame (along its jaw axis, across it, dtheta)."""
    g = np.atleast_2d(np.asarray(grasps, np.float64))
    c = np.atleast_2d(np.asarray(correction, np.float64))
    cos, sin = np.cos(g[:, 2]), np.sin(g[:, 2])
    u = g[:, 0] + cos * c[:, 0] - sin * c[:, 1]
    v = g[:, 1] + sin * c[:, 0] + cos * c[:, 1]
    return np.column_stack([u, v, g[:, 2] + c[:, 2]])


def grasp_distance(a: np.ndarray, b: np.ndarray,
                   angle_scale: float = ANGLE_SCALE_PX) -> np.ndarray:
    """Return the distances between grasps ``a`` (N, 3) and ``b`` (M, 3), each (x, y, angle),
    as (N, M): the units of x and y, the jaw-angle difference (modulo a half turn) counted at
    ``angle_scale`` of them a radian (ANGLE_SCALE_PX for image grasps)."""
    a, b = np.atleast_2d(a), np.atleast_2d(b)
    d_uv = np.hypot(a[:, None, 0] - b[None, :, 0], a[:, None, 1] - b[None, :, 1])
    d_angle = np.abs((a[:, None, 2] - b[None, :, 2] + np.pi / 2) % np.pi - np.pi / 2)
    return np.hypot(d_uv, angle_scale * d_angle)


def nearest_candidate(target: np.ndarray, candidates: np.ndarray,
                      angle_scale: float = ANGLE_SCALE_PX) -> int:
    """Return the index of the candidate (M, 3) nearest the grasp ``target`` (3,), by
    ``grasp_distance``. Raises ValueError when there is no candidate."""
    candidates = np.atleast_2d(np.asarray(candidates, np.float64))
    if len(candidates) == 0 or candidates.shape[1] != 3:
        raise ValueError("no candidate grasp to move to")
    return int(np.argmin(grasp_distance(np.asarray(target)[None], candidates, angle_scale)[0]))
