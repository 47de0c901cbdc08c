"""The base of every stage behaviour: faults, time budget, logging and the failure protocol."""

from __future__ import annotations

import time
from typing import Any, ClassVar

import py_trees
from py_trees.common import Status

from ..robot.errors import DeadlineExceeded, MotionTimeout
from ..skills.failures import SkillFailure
from ..skills.signals import Signals
from . import keys
from .context import MissionContext


class Stage(py_trees.behaviour.Behaviour):
    """One stage of the declutter loop.

    Subclasses set ``stage`` and implement ``run()``, which calls one skill through
    ``self.context`` (handing it ``self.signals`` to note what it observes), reads and writes
    ``self.bb`` and returns what to log. ``update()``:

    - SUCCESS when ``run()`` returns; ``feedback_message`` says what was done;
    - FAILURE when the skill raised SkillFailure, a motion was blocked, or the stage overran
      its time budget (``STAGE.timeout``); the failure goes on the blackboard and
      ``feedback_message`` says what was observed.
    """

    stage: ClassVar[str] = ""
    title: ClassVar[str] = ""
    """The node's name in the tree view."""
    table_row: ClassVar[str] = ""
    """The row of Dex-Net MM Table III this stage's time counts under."""

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name or self.title or self.stage)
        self.bb = keys.attach(self)
        self.context: MissionContext | None = None

    def setup(self, **kwargs: Any) -> None:
        """Take the mission context (``context=``) the stage's skill works through."""
        self.context = kwargs["context"]

    def run(self) -> dict:
        """Do the stage's work; return the observable outputs to log. Each stage defines it."""
        return {}

    def skip_reason(self) -> str | None:
        """Return why the stage has nothing to do this time (it then succeeds at once), or
        None when it runs."""
        return None

    def spoil(self, value: object) -> object:
        """Return the skill's result as an injected skill fault armed on it leaves it."""
        return self.context.faults.at(self.stage, "result", value)

    def describe(self, outputs: dict) -> str:
        """Return the feedback message for a success."""
        return "done"

    def initialise(self) -> None:
        self._started = False

    def update(self) -> Status:
        """RUNNING on the first visit (the tree view shows the stage about to run); on the
        next, run the stage and return SUCCESS or FAILURE as described above."""
        if not self._started:
            self._started = True
            self.feedback_message = "starting"
            return Status.RUNNING
        ctx = self.context
        assert ctx is not None, f"{self.name}: setup(context=...) was not called"
        entered = time.perf_counter()
        attempt = self.bb.get(keys.ATTEMPT) if self.bb.exists(keys.ATTEMPT) else 1
        fired = ctx.faults.arm(self.stage, self._object())
        started_s, wall = ctx.robot.time_s, time.perf_counter()
        ctx.set_deadline(started_s + ctx.timeouts_s.get(self.stage, 600.0))
        record: dict = {"type": "stage", "stage": self.stage, "attempt": attempt,
                        "object": self._object(), "faults": fired}
        self.signals = Signals()
        try:
            skipped = self.skip_reason()
            if skipped is None:
                ctx.faults.at(self.stage, "start")
                outputs = self.run()
            else:
                outputs = {"skipped": skipped}
            status, record["outcome"] = Status.SUCCESS, "success"
            record["outputs"] = outputs
            self.feedback_message = self.describe(outputs)
        except SkillFailure as failure:
            status = self._fail(record, failure.kind, failure.message)
        except DeadlineExceeded:
            status = self._fail(record, f"{self.stage}.timeout", f"ran past its "
                                f"{ctx.timeouts_s.get(self.stage, 600.0):.0f} s budget")
        except MotionTimeout as err:
            status = self._fail(record, f"{self.stage}.timeout", str(err))
        finally:
            ctx.set_deadline(None)
            ctx.faults.disarm()
        record["signals"] = self.signals.values
        record["sim_s"] = ctx.robot.time_s - started_s
        record["compute_ms"] = 1e3 * (time.perf_counter() - wall)
        record["t_s"] = ctx.robot.time_s
        # Robot time: simulated motion plus the thinking the robot's computer really did.
        ctx.stage_times.setdefault(self.stage, []).append(
            record["sim_s"] + record["compute_ms"] / 1e3)
        ctx.log(record)
        ctx.busy_s += time.perf_counter() - entered
        return status

    def _fail(self, record: dict, kind: str, message: str) -> Status:
        record["outcome"] = "failure"
        record["failure"] = {"kind": kind, "message": message}
        self.bb.set(keys.FAILURE, (kind, message, self.stage))
        self.feedback_message = f"{kind}: {message}"
        return Status.FAILURE

    def _object(self) -> int:
        return self.bb.get(keys.OBJECT) if self.bb.exists(keys.OBJECT) else 0
