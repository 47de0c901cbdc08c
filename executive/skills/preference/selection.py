"""Which object the operator picks first, learned from demonstrations.

A demonstration is one scene's objects, each described by a row of features, with the one the
operator picked first. ``ObjectChooser`` learns a utility, linear in the features, from every
(picked, other) pair of the demonstrations: a Bradley-Terry model, whose chance that a is
picked before b is sigmoid(u(a) - u(b)), fitted by L2-regularised logistic regression on the
pairs' feature differences and their mirrors. An object's appeal is its mean chance of being
picked before every other object of its scene; the chooser picks the most appealing.

The rows the bench gives it (``tool_kinds.describe``) are the recogniser's
probability of each kind of tool and the object's distance from the robot, so the utility
learns how much the operator prefers each kind and how much nearer counts: a preference over
kinds of object, as the thesis's detector classes give it. ``shape_features`` are what the
recogniser reads. A GP classifier on the raw shape features, paired, agreed with the operator
on 68 % of held-out scenes from 20 demonstrations: the families' shapes overlap too much for
so few pairs to find them.

When to ask the operator again (the thesis lets the detector's confidence decide): a choice is
handed back to the operator when the detector's confidence in the chosen object is below
``ASK_BELOW_DETECTION`` (0.6) or the chooser's own appeal of it is below ``ASK_BELOW_APPEAL``
(0.6: it does not clearly beat the rest); the operator's answer is then one more
demonstration (``ObjectChooser.add``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.special import expit
from sklearn.linear_model import LogisticRegression

ASK_BELOW_DETECTION = 0.6
"""Below this detector confidence in the chosen object, ask the operator."""
ASK_BELOW_APPEAL = 0.6
"""Below this appeal of the chosen object (its mean chance of beating each other one), ask."""
FEATURES = ("length_m", "head_width_m", "head_length_m", "neck_width_m", "height_m",
            "area_m2", "distance_m")
WIDE_SHARE = 0.6
"""Along its length, an object is part of its head where it is wider than this share of its
widest."""
BINS = 24
MIN_SPREAD = 0.01
"""The least spread a feature is scaled by: one the demonstrations barely vary (the
probability of a kind of tool none of them shows) must not swing an unseen object's utility."""


def shape_features(points_xyz: np.ndarray, reference_xy: Sequence[float] = (0.0, 0.0)
                   ) -> np.ndarray:
    """Return the features (FEATURES order) of an object whose observed surface points are
    ``points_xyz`` (N, 3, world frame, floor at z = 0), seen by a robot at ``reference_xy``.

    The footprint's principal axis gives the length; the footprint is cut into BINS slices
    along it, the wider end is the head (slices wider than WIDE_SHARE of the widest, counted
    from that end), the neck is the median width of the rest. Raises ValueError for fewer
    than 10 points.
    """
    pts = np.asarray(points_xyz, np.float64)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 10:
        raise ValueError(f"need (N >= 10, 3) points, got shape {pts.shape}")
    xy = pts[:, :2]
    centre = xy.mean(axis=0)
    _, _, axes = np.linalg.svd(xy - centre, full_matrices=False)
    along, across = (xy - centre) @ axes[0], (xy - centre) @ axes[1]
    lo, hi = along.min(), along.max()
    length = float(hi - lo)
    edges = np.linspace(lo, hi + 1e-9, BINS + 1)
    which = np.clip(np.digitize(along, edges) - 1, 0, BINS - 1)
    width = np.zeros(BINS)
    for b in range(BINS):
        inside = across[which == b]
        if len(inside):
            width[b] = inside.max() - inside.min()
    if width[: BINS // 2].sum() > width[BINS // 2:].sum():
        width = width[::-1]  # the head at the end
    wide = width > WIDE_SHARE * width.max()
    head = int(np.argmin(wide[::-1])) if not wide.all() else BINS  # wide slices at the end
    rest = width[: BINS - head] if head < BINS else width
    bin_m = length / BINS
    distance = float(np.hypot(*(centre - np.asarray(reference_xy, np.float64))))
    return np.array([length, float(width.max()), head * bin_m,
                     float(np.median(rest[rest > 0])) if (rest > 0).any() else 0.0,
                     float(np.percentile(pts[:, 2], 95)), float(width.sum() * bin_m),
                     distance])


@dataclass(frozen=True)
class Choice:
    """The chooser's pick: the object's index, its appeal in [0, 1], the detector's confidence
    in it, and whether to ask the operator instead (see the module's docstring)."""

    index: int
    appeal: float
    detection_confidence: float
    ask_operator: bool


@dataclass
class ObjectChooser:
    """Learns the operator's first pick from demonstrations: each the scene's object feature
    rows (K, F) and the index picked. ``regularisation`` is the inverse L2 weight of the
    logistic fit (scikit-learn's C), on features scaled to unit spread over the
    demonstrations' objects (a spread under MIN_SPREAD counts as MIN_SPREAD)."""

    regularisation: float = 1.0
    demonstrations: list[tuple[np.ndarray, int]] = field(default_factory=list)
    _weights: np.ndarray | None = None
    _std: np.ndarray | None = None

    def add(self, features: np.ndarray, picked: int) -> ObjectChooser:
        """Add one demonstration (the scene's object features (K, F), the index picked) and
        refit; return self. Raises ValueError for a scene of fewer than two objects or an
        index outside it."""
        self.demonstrations.append(_demonstration(features, picked))
        return self._refit()

    def fit(self, demonstrations: Sequence[tuple[np.ndarray, int]]) -> ObjectChooser:
        """Replace the demonstrations with ``demonstrations`` and refit; return self. Raises
        ValueError as ``add`` does."""
        self.demonstrations = [_demonstration(f, picked) for f, picked in demonstrations]
        return self._refit()

    def _refit(self) -> ObjectChooser:
        every = np.concatenate([f for f, _ in self.demonstrations])
        self._std = np.maximum(every.std(axis=0), MIN_SPREAD)
        differences = []
        for f, picked in self.demonstrations:
            z = f / self._std
            differences += [z[picked] - z[other] for other in range(len(f)) if other != picked]
        x = np.array(differences)
        fit = LogisticRegression(C=self.regularisation, fit_intercept=False)
        fit.fit(np.concatenate([x, -x]), np.r_[np.ones(len(x)), np.zeros(len(x))])
        self._weights = fit.coef_[0]
        return self

    def utility(self, features: np.ndarray) -> np.ndarray:
        """Return each object's learned utility (K,): higher is picked sooner. Raises
        RuntimeError before any demonstration."""
        if self._weights is None or self._std is None:
            raise RuntimeError("the chooser has no demonstration")
        return (np.asarray(features, np.float64) / self._std) @ self._weights

    def appeal(self, features: np.ndarray) -> np.ndarray:
        """Return each object's appeal (K,): its mean probability of being picked before each
        other object of the scene (1 for a lone object). Raises RuntimeError before any
        demonstration."""
        u = self.utility(features)
        k = len(u)
        if k == 1:
            return np.ones(1)
        beats = expit(u[:, None] - u[None, :])
        return (beats.sum(axis=1) - 0.5) / (k - 1)  # less the diagonal's 0.5

    def choose(self, features: np.ndarray, detection_confidence: Sequence[float] | None = None
               ) -> Choice:
        """Return the pick among objects of ``features`` (K, F), asking the operator when the
        detector's confidence in it (1 for every object when not given) or its appeal is low.
        Raises RuntimeError before any demonstration, ValueError for no object."""
        if len(features) == 0:
            raise ValueError("no object to choose from")
        appeal = self.appeal(features)
        best = int(np.argmax(appeal))
        confidence = 1.0 if detection_confidence is None else float(detection_confidence[best])
        ask = confidence < ASK_BELOW_DETECTION or appeal[best] < ASK_BELOW_APPEAL
        return Choice(best, float(appeal[best]), confidence, bool(ask))


def _demonstration(features: np.ndarray, picked: int) -> tuple[np.ndarray, int]:
    """Return one demonstration as the chooser keeps it. Raises ValueError for a scene of fewer
    than two objects or a pick outside it."""
    f = np.asarray(features, np.float64)
    if f.ndim != 2 or len(f) < 2 or not 0 <= picked < len(f):
        raise ValueError(f"a demonstration needs two objects or more and a pick among them, "
                         f"got features {f.shape} and pick {picked}")
    return f, int(picked)
