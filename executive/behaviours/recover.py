"""Recover: ask the recovery state machine what a failure leads to, and carry it out."""

from __future__ import annotations

import time
from typing import Any

import py_trees
from py_trees.common import Status

from ..robot.errors import DeadlineExceeded, MotionTimeout
from . import keys
from .context import MissionContext

BACK_OFF_M = 0.25
PUSHING_STAGES = ("align", "grasp", "verify")
"""A failure in these stages may have pushed the object: its track's gate widens."""
DROPPED_M = 0.8
"""An object let go of on the way to a bin, other than by a watched drop, lies somewhere
under the path the hand took."""


class Recover(py_trees.behaviour.Behaviour):
    """Takes the failure off the blackboard and applies the machine's decision; the target's
    track is widened where the failure may have moved the object, and ended when it is given up.

    Returns SUCCESS when the mission goes on (another attempt, the next object, or finished:
    the loop's guard then ends it), FAILURE when the decision is to abort.
    """

    def __init__(self, name: str = "recover") -> None:
        super().__init__(name)
        self.bb = keys.attach(self)
        self.context: MissionContext | None = None

    def setup(self, **kwargs: Any) -> None:
        """Take the mission context (``context=``)."""
        self.context = kwargs["context"]

    def update(self) -> Status:
        entered = time.perf_counter()
        try:
            return self._recover()
        finally:
            self.context.busy_s += time.perf_counter() - entered

    def _recover(self) -> Status:
        ctx = self.context
        kind, message, stage = self.bb.get(keys.FAILURE)
        attempt = self.bb.get(keys.ATTEMPT)
        decision = ctx.recovery.decide(kind, attempt)
        ctx.log({"type": "recovery", "stage": "recover", "object": self.bb.get(keys.OBJECT),
                 "attempt": attempt, "failure": {"kind": kind, "message": message, "stage": stage},
                 "action": decision.action, "reason": decision.reason, "t_s": ctx.robot.time_s,
                 "outcome": "decided"})
        self.feedback_message = f"{kind} -> {decision.action}: {decision.reason}"
        self.bb.set(keys.FAILURE, None)
        if decision.action == "abort":
            self.bb.set(keys.ABORTED, True)
            return Status.FAILURE
        if decision.action == "finish":
            self.bb.set(keys.FINISHED, True)
            return Status.SUCCESS
        self._apply(decision.action, kind, stage)
        try:
            ctx.set_deadline(ctx.robot.time_s + ctx.timeouts_s.get("return", 120.0))
            ctx.retreat(BACK_OFF_M if decision.action == "back_off_retry" else 0.0)
        except (MotionTimeout, DeadlineExceeded) as err:
            self.bb.set(keys.ABORTED, True)
            self.feedback_message = f"recovery motion failed ({err}): abort"
            return Status.FAILURE
        finally:
            ctx.set_deadline(None)
        return Status.SUCCESS

    def _apply(self, action: str, kind: str, stage: str) -> None:
        ctx = self.context
        track = getattr(ctx.recovery.ledger.target, "track", None)
        if track is not None:
            if stage in PUSHING_STAGES:
                ctx.tracks.disturb(track)
            elif stage == "transport" and kind != "transport.drop":
                # A drop's track already predicts where the hand lost it (Transport).
                ctx.tracks.disturb(track, DROPPED_M)
            if action == "skip_object":
                ctx.tracks.end(track, "given_up")
        candidate = self.bb.get(keys.CANDIDATE) if self.bb.exists(keys.CANDIDATE) else None
        ctx.recovery.apply(action, None if candidate is None else candidate.pose)
        keys.publish(self.bb, ctx.recovery.ledger)
