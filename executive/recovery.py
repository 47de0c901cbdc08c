"""The recovery state machine: what a detected failure leads to.

Everything it decides is in the data below. ``TRANSITIONS`` are the machine's states and events;
a ``RecoveryTable`` maps each failure kind to a ladder of rungs - an action and how many times
to take it for one object before climbing to the next rung. Budgets bound it: an object whose
attempts reach ``max_attempts_per_object`` is skipped, a mission whose failures reach
``max_failures`` is aborted. ``describe()`` prints it all.

The machine also keeps the mission's per-object bookkeeping, in one ``ObjectLedger``: which
object is being worked on (the tracked target), its attempt, the grasps excluded on it and the
objects given up on. Stages tell it what happened (``chose``, ``placed``, ``apply``).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

ACTIONS = {
    "re_perceive": "look at the workspace again and start the object over",
    "replan_excluding": "plan again, excluding the grasp that failed",
    "realign_base": "align the graspable cylinder with the object again",
    "back_off_retry": "back the base away, then start the object over",
    "skip_object": "leave this object and go on with the others",
    "finish": "end the mission: the workspace is clear",
    "abort": "stop the mission",
}

STATES = ("executing", "recovering", "finished", "aborted")
TRANSITIONS = (
    # state, event, next state
    ("executing", "stage failed", "recovering"),
    ("executing", "object placed", "executing"),
    ("recovering", "re_perceive | replan_excluding | realign_base | back_off_retry | "
                   "skip_object", "executing"),
    ("recovering", "finish", "finished"),
    ("recovering", "abort", "aborted"),
)


@dataclass(frozen=True)
class Rung:
    """Take ``action`` up to ``times`` times for one object (0: without limit)."""

    action: str
    times: int = 1


RecoveryTable = Mapping[str, tuple[Rung, ...]]

DEFAULT_TABLE: dict[str, tuple[Rung, ...]] = {
    "perceive.empty": (Rung("re_perceive", 1), Rung("finish", 0)),
    "camera.depth_hole": (Rung("re_perceive", 2), Rung("abort", 0)),
    "perceive.misclassify": (Rung("re_perceive", 2), Rung("skip_object", 0)),
    # One view can hide every grasp (a box edge-on, its rim lost in the depth): look again.
    "plan.no_grasp": (Rung("re_perceive", 1), Rung("skip_object", 0)),
    "control.ik_fail": (Rung("realign_base", 2), Rung("skip_object", 0)),
    "control.base_error": (Rung("realign_base", 2), Rung("skip_object", 0)),
    "grasp.miss": (Rung("replan_excluding", 2), Rung("back_off_retry", 1), Rung("skip_object", 0)),
    "grasp.collision": (Rung("back_off_retry", 1), Rung("replan_excluding", 1),
                        Rung("skip_object", 0)),
    "grasp.slip": (Rung("replan_excluding", 2), Rung("skip_object", 0)),
    "transport.drop": (Rung("re_perceive", 2), Rung("skip_object", 0)),
    "drop.outside_bin": (Rung("skip_object", 0),),
    "timeout": (Rung("back_off_retry", 1), Rung("abort", 0)),
}
"""Failure kind -> ladder. ``timeout`` covers every ``STAGE.timeout``."""


@dataclass(frozen=True)
class Decision:
    """What the machine chose for a failure, and why."""

    kind: str
    action: str
    reason: str


SAME_OBJECT_M = 0.08
"""Without tracks, a detection this close to the target is taken to be the same object."""


@dataclass(frozen=True)
class ObjectRecord:
    """What the ledger keeps of an object worked on and left for another: its index, the
    attempt it is at and the grasps excluded on it."""

    object: int
    attempt: int
    excluded: tuple = ()


@dataclass
class ObjectLedger:
    """Where the mission stands with its objects.

    Objects are told apart by their track (``Detection.track``): an object left for another
    and chosen again takes up its index, attempt and exclusions where they were, however far
    it moved. A target without a track is the same object as one within SAME_OBJECT_M.
    """

    object: int = 1
    """The index of the object being worked on, from 1."""
    attempt: int = 1
    """The attempt at it, from 1."""
    target: Any = None
    """The tracked target (a detection with a ``centroid``), or None between objects."""
    excluded: list = field(default_factory=list)
    """Grasp poses that failed on the target."""
    skipped: list = field(default_factory=list)
    """Centroids of the objects given up on."""
    by_track: dict = field(default_factory=dict)
    """Track id -> ObjectRecord of the objects worked on and left for another."""
    issued: int = 0
    """The highest object index handed out."""

    def same_object(self, target: Any) -> bool:
        """Return True when ``target`` (a detection) is the tracked target, seen again."""
        if self.target is None:
            return False
        mine, theirs = _track(self.target), _track(target)
        if mine is not None and theirs is not None:
            return mine == theirs
        return float(np.hypot(*(self.target.centroid[:2] - target.centroid[:2]))) < SAME_OBJECT_M

    def switch_to(self, target: Any) -> None:
        """Make ``target``, another object than the current one, the object worked on: the
        current one's record is kept; the new one takes up its own record, or starts at
        attempt 1 under a new index when the current index is spoken for."""
        if self.target is not None and _track(self.target) is not None:
            self.by_track[_track(self.target)] = ObjectRecord(self.object, self.attempt,
                                                              tuple(self.excluded))
        record = self.by_track.get(_track(target))
        if record is not None:
            self.object, self.attempt, self.excluded = (record.object, record.attempt,
                                                        list(record.excluded))
            return
        taken = any(r.object == self.object for r in self.by_track.values())
        if self.attempt > 1 or taken:
            self.object = max(self.issued, self.object) + 1
        self.attempt = 1
        self.excluded = []
        self.issued = max(self.issued, self.object)

    def next_object(self) -> None:
        """Move on to the next object: a new index, attempt 1, nothing excluded, no target."""
        self.by_track.pop(_track(self.target), None)
        self.issued = max(self.issued, self.object)
        self.object = self.issued + 1
        self.attempt = 1
        self.excluded = []
        self.target = None


def _track(target: Any) -> int | None:
    return None if target is None else getattr(target, "track", None)


@dataclass
class RecoveryMachine:
    """Decides the recovery for each failure; counts what it did."""

    table: RecoveryTable = field(default_factory=lambda: dict(DEFAULT_TABLE))
    max_attempts_per_object: int = 4
    max_failures: int = 30
    state: str = "executing"
    transitions: Counter = field(default_factory=Counter)
    failures: int = 0
    ledger: ObjectLedger = field(default_factory=ObjectLedger)
    _used: Counter = field(default_factory=Counter)

    def new_object(self) -> None:
        """Start counting an object's recoveries afresh."""
        self._used.clear()

    def chose(self, target: Any) -> bool:
        """Track ``target`` (a detection) as the object worked on; return True when it is the
        one tried before. A different object is taken up where it was left (its track's record)
        or as the next object at attempt 1; its recoveries are counted afresh."""
        same = self.ledger.same_object(target)
        if not same:
            self.ledger.switch_to(target)
            self.new_object()
        self.ledger.target = target
        return same

    def placed(self) -> None:
        """Record a success: the machine stays executing and the next object starts."""
        self.state = "executing"
        self.ledger.next_object()

    def apply(self, action: str, failed_grasp: Any = None) -> None:
        """Update the bookkeeping for a recovery ``action``: ``skip_object`` gives the target
        up; ``replan_excluding`` excludes ``failed_grasp`` (a pose); any other action on a
        target is its next attempt."""
        ledger = self.ledger
        if action == "skip_object":
            if ledger.target is not None:
                ledger.skipped = [*ledger.skipped, ledger.target.centroid]
            ledger.next_object()
            return
        if action == "replan_excluding" and failed_grasp is not None:
            ledger.excluded = [*ledger.excluded, failed_grasp]
        if ledger.target is not None:
            ledger.attempt += 1

    def decide(self, kind: str, attempts: int) -> Decision:
        """Return the recovery for a failure of ``kind`` on an object tried ``attempts`` times,
        and move to the state it leads to."""
        self.failures += 1
        self.state = "recovering"
        ladder = self.table.get(kind) or self.table.get(kind.rsplit(".", 1)[-1]) or (
            Rung("skip_object", 0),)
        if self.failures >= self.max_failures:
            decision = Decision(kind, "abort", f"{self.failures} failures reach the mission's "
                                f"budget of {self.max_failures}")
        elif attempts >= self.max_attempts_per_object and kind != "perceive.empty":
            decision = Decision(kind, "skip_object", f"{attempts} attempts reach the object's "
                                f"budget of {self.max_attempts_per_object}")
        else:
            decision = self._climb(kind, ladder)
        self.transitions[f"{kind} -> {decision.action}"] += 1
        self.state = {"finish": "finished", "abort": "aborted"}.get(decision.action, "executing")
        return decision

    def _climb(self, kind: str, ladder: tuple[Rung, ...]) -> Decision:
        for rung in ladder:
            used = self._used[(kind, rung.action)]
            if rung.times == 0 or used < rung.times:
                self._used[(kind, rung.action)] += 1
                limit = "no limit" if rung.times == 0 else f"{used + 1} of {rung.times}"
                return Decision(kind, rung.action, f"{ACTIONS[rung.action]} ({limit})")
        return Decision(kind, "skip_object", f"every rung for {kind} is used up")

    def describe(self) -> str:
        """Return the machine as text: states, transitions, ladders and budgets."""
        lines = ["states: " + ", ".join(STATES), "transitions:"]
        lines += [f"  {s:<11} --[{e}]--> {n}" for s, e, n in TRANSITIONS]
        lines.append("recovery per failure kind (action x times for one object; * = no limit):")
        width = max(len(k) for k in self.table)
        for kind, ladder in self.table.items():
            steps = " -> ".join(f"{r.action} x{r.times or '*'}" for r in ladder)
            lines.append(f"  {kind:<{width}}  {steps}")
        lines.append(f"budgets: {self.max_attempts_per_object} attempts per object, "
                     f"{self.max_failures} failures per mission")
        return "\n".join(lines)
