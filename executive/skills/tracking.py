"""Object tracks: one per object seen, kept across views, attempts and nudges.

A track holds a Kalman filter over the object's position (``robot.tracker.ObjectTracker``), its
class posterior pooled over every view of it, its size, the mission's bookkeeping on it
(attempts, grasps that failed) and how it ended: ``placed`` (released over its bin), ``given_up``
(skipped by the recovery machine) or ``lost`` (unseen at its predicted place for
``LOST_AFTER_VIEWS`` views running). A live track is ``active``.

Each view's detections are matched to the live tracks by the Hungarian assignment over a cost
that adds the squared Mahalanobis distance of the position, a size term and a class term; a
pair outside the position gate or of very different size is never matched, except that a
clipped view (``Detection.clipped``: part of an object, cut by the edge of what was searched)
may be shorter than its track, and a track seen only in clipped views longer than it looked,
by any amount. An object a failed
grasp may have pushed has its track ``disturb``-ed: its covariance grows so that the gate
reaches as far as a grasp can push it, and the track keeps its attempts and exclusions there.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import linear_sum_assignment

from ..robot.tracker import ObjectTracker
from .perception import Detection, footprint

SEEN_SIGMA_M = 0.01
"""Noise of a detection's centroid (survey views at 1-1.6 m; a long object's centroid moves
with what of it is in view)."""
REST_DRIFT_M = 0.003
"""How far an untouched object may seem to move between views (base pose error)."""
PUSH_M = 0.10
"""How far a failed grasp can push an object: a grasp that misses closes the jaws across it,
and a long light object pivots about its far end (the wrench on seed 2 moved 9 cm)."""
GATE_CHI2 = 13.8
"""Position gate: the squared Mahalanobis distance (3 dof) below which a detection may be the
track's object, chi-square 99.7 %."""
SIZE_RATIO_MAX = 1.6
"""Detections longer or shorter than the track by more than this ratio are another object."""
SIZE_WEIGHT = 4.0
"""Cost of a size mismatch, per unit of log length ratio."""
CLASS_WEIGHT = 2.0
"""Cost of a class mismatch: the track's pooled probability of the detection's class, from 0
(same class, sure) to CLASS_WEIGHT (the track is sure it is another class)."""
GIVEN_UP_RADIUS_M = 0.1
"""A detection this near an object given up on is that object, whatever the association says."""
DROP_SPREAD_M = 0.08
"""Where a part falls from the jaws: the hand was watched and stopped on the fall, but the
part drops some 0.3 m from a moving hand and may bounce or roll."""
LOST_AFTER_VIEWS = 2
"""A live track unseen this many views running, at a place the camera saw, is lost."""


@dataclass
class Track:
    """One object as the robot knows it."""

    id: int
    filter: ObjectTracker
    length_m: float
    detection: Detection
    """The latest detection of it."""
    length_clipped: bool = False
    """Whether ``length_m`` comes from clipped views only: the object may be longer."""
    log_posteriors: list[np.ndarray] = field(default_factory=list)
    weights: list[float] = field(default_factory=list)
    state: str = "active"
    unseen: int = 0
    """Views running in which the camera saw its predicted place and not it."""

    @property
    def position(self) -> np.ndarray:
        """Return the filtered position (x, y, z) in the world frame the robot believes."""
        return self.filter.position

    def posterior(self) -> np.ndarray | None:
        """Return the class probabilities pooled over its views, or None without any: the
        confidence-weighted mean of the views' log probabilities, normalised (a log-linear
        pool: views of one object are not independent, so they do not multiply)."""
        if not self.log_posteriors:
            return None
        w = np.asarray(self.weights)
        pooled = (w[:, None] * np.asarray(self.log_posteriors)).sum(axis=0) / w.sum()
        p = np.exp(pooled - pooled.max())
        return p / p.sum()

    def add_view(self, detection: Detection) -> None:
        """Fold a detection's class probabilities into the pool, weighted by its confidence."""
        if detection.posterior is None:
            return
        p = np.clip(np.asarray(detection.posterior, dtype=float), 1e-6, 1.0)
        self.log_posteriors.append(np.log(p / p.sum()))
        self.weights.append(max(detection.confidence, 1e-3))


@dataclass
class TrackBook:
    """Every track of a mission, and the association of views to them."""

    classes: tuple[str, ...] = ()
    tracks: list[Track] = field(default_factory=list)

    def live(self) -> list[Track]:
        """Return the active tracks."""
        return [t for t in self.tracks if t.state == "active"]

    def get(self, track_id: int) -> Track:
        """Return the track with ``track_id``; KeyError when there is none."""
        for t in self.tracks:
            if t.id == track_id:
                return t
        raise KeyError(track_id)

    def observe(self, detections: Iterable[Detection],
                in_view: Callable[[np.ndarray], bool] = lambda p: True) -> list[Detection]:
        """Associate a view's detections with the tracks; return them, each carrying its
        track's id and pooled class. Matched tracks are updated, detections matching none start
        tracks, and each live track unmatched although ``in_view`` of its position holds
        counts one more unseen view (``LOST_AFTER_VIEWS`` of them end it as ``lost``).

        Ended tracks take part too, so that an object given up on, or already in a bin, is
        recognised as that object and not started over.
        """
        detections = list(detections)
        for t in self.live():
            t.filter.predict(REST_DRIFT_M)
        candidates = [t for t in self.tracks if t.state in ("active", "given_up")]
        pairs = self._assign(detections, candidates)
        labelled: list[Detection] = []
        matched: set[int] = set()
        for i, d in enumerate(detections):
            track = pairs.get(i)
            if track is None:
                track = self._start(d)
            elif track.state == "active":
                track.filter.update(d.centroid, SEEN_SIGMA_M**2)
                if not d.clipped:
                    track.length_m, track.length_clipped = _length(d), False
                elif track.length_clipped:
                    track.length_m = max(track.length_m, _length(d))
                track.unseen = 0
            track.detection = d
            track.add_view(d)
            matched.add(track.id)
            labelled.append(self._labelled(d, track))
        for t in self.live():
            if t.id not in matched and in_view(t.position):
                t.unseen += 1
                if t.unseen >= LOST_AFTER_VIEWS:
                    t.state = "lost"
        return labelled

    def near_given_up(self, position: np.ndarray, radius_m: float = GIVEN_UP_RADIUS_M) -> bool:
        """Return True when ``position`` lies within ``radius_m`` of an object given up on: a
        view from elsewhere, with the base's error, may fail to associate it with its track."""
        return any(float(np.hypot(*(t.position[:2] - np.asarray(position)[:2]))) < radius_m
                   for t in self.tracks if t.state == "given_up")

    def relabel(self, track_id: int, detection: Detection) -> Detection:
        """Fold a close-up view of the track's object in (position and class); return the
        detection carrying the track's id and pooled class."""
        track = self.get(track_id)
        track.filter.update(detection.centroid, SEEN_SIGMA_M**2)
        track.add_view(detection)
        track.detection = detection
        track.unseen = 0
        return self._labelled(detection, track)

    def disturb(self, track_id: int, how_far_m: float = PUSH_M) -> None:
        """Note that the object may have been pushed up to ``how_far_m``: its position gate
        grows to reach it."""
        self.get(track_id).filter.predict(how_far_m / 2.0)

    def dropped(self, track_id: int, xy: np.ndarray, spread_m: float = DROP_SPREAD_M) -> None:
        """Note that the object fell from the jaws about floor point ``xy``: its track predicts
        it there, at the height it rested at before, its gate reaching ``spread_m`` sigma
        across the floor."""
        track = self.get(track_id)
        x, y = np.asarray(xy, dtype=float)[:2]
        track.filter = ObjectTracker((x, y, track.position[2]),
                                     np.diag([spread_m**2, spread_m**2, SEEN_SIGMA_M**2]))
        track.unseen = 0

    def end(self, track_id: int, state: str) -> None:
        """End the track as ``placed``, ``given_up`` or ``lost``."""
        if state not in ("placed", "given_up", "lost"):
            raise ValueError(f"a track ends placed, given_up or lost, not {state!r}")
        track = self.get(track_id)
        track.state = state
        # An object given up on stays where it was last seen, with a tight gate: a widened one
        # would take a neighbour's detections and hide the neighbour as given up too.
        track.filter = ObjectTracker(track.position, SEEN_SIGMA_M**2)

    def _start(self, d: Detection) -> Track:
        track = Track(len(self.tracks) + 1, ObjectTracker(d.centroid, SEEN_SIGMA_M**2),
                      _length(d), d, length_clipped=d.clipped)
        self.tracks.append(track)
        return track

    def _assign(self, detections: list[Detection], tracks: list[Track]) -> dict[int, Track]:
        """Return detection index -> track for the cheapest gated assignment."""
        if not detections or not tracks:
            return {}
        big = 1e6
        cost = np.full((len(detections), len(tracks)), big)
        for i, d in enumerate(detections):
            for j, t in enumerate(tracks):
                c = _pair_cost(d, t, self.classes)
                if c is not None:
                    cost[i, j] = c
        rows, cols = linear_sum_assignment(cost)
        return {int(i): tracks[j] for i, j in zip(rows, cols, strict=True) if cost[i, j] < big}

    def _labelled(self, d: Detection, track: Track) -> Detection:
        posterior = track.posterior()
        if posterior is None or not self.classes:
            return d.with_track(track.id)
        best = int(np.argmax(posterior))
        return d.with_label(self.classes[best], float(posterior[best]),
                            d.posterior).with_track(track.id)


def _length(d: Detection) -> float:
    return max(footprint(d)[0], 1e-3)


def _pair_cost(d: Detection, t: Track, classes: tuple[str, ...]) -> float | None:
    """Return the cost of taking ``d`` to be ``t``'s object, or None when it cannot be."""
    residual = d.centroid - t.position
    innovation = t.filter.covariance + np.eye(3) * SEEN_SIGMA_M**2
    distance2 = float(residual @ np.linalg.solve(innovation, residual))
    if distance2 > GATE_CHI2:
        return None
    ratio = float(np.log(_length(d) / t.length_m))
    # A clipped view shows only part of its object, so it may be shorter than the object; an
    # object seen only clipped so far may be longer than it looked.
    if d.clipped:
        ratio = max(ratio, 0.0)
    if t.length_clipped:
        ratio = min(ratio, 0.0)
    ratio = abs(ratio)
    if ratio > np.log(SIZE_RATIO_MAX):
        return None
    cost = distance2 + SIZE_WEIGHT * ratio
    posterior = t.posterior()
    if posterior is not None and d.label in classes:
        cost += CLASS_WEIGHT * (1.0 - float(posterior[classes.index(d.label)]))
    return cost
