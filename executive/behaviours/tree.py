"""The declutter tree, built from py_trees' own composites and decorators:

    declutter (sequence)
      start                         set the blackboard up
      until the workspace is clear (selector)
        object after object (repeat forever)
          next object (sequence)
            workspace not done?     guard: fails once finished or aborted, ending the repeat
            attempt, else recover (selector)
              pick and place (sequence): perceive -> choose nearest -> plan grasp ->
                  align cylinder -> grasp -> verify lift -> transport -> drop -> return
              recover               the recovery state machine's decision
        cleared?                    SUCCESS when finished, FAILURE when aborted
"""

from __future__ import annotations

from typing import Any

import py_trees
from py_trees.common import Access, Status
from py_trees.composites import Selector, Sequence
from py_trees.decorators import Repeat

from ..recovery import ObjectLedger
from . import keys
from .align import AlignCylinder
from .choose import ChooseNearest
from .drop import Drop
from .grasp import Grasp
from .home import ReturnHome
from .perceive import Perceive
from .plan import PlanGrasp
from .recover import Recover
from .transport import Transport
from .verify import VerifyLift

STAGE_BEHAVIOURS = (Perceive, ChooseNearest, PlanGrasp, AlignCylinder, Grasp, VerifyLift,
                    Transport, Drop, ReturnHome)


class Start(py_trees.behaviour.Behaviour):
    """Writes the blackboard's starting values: the recovery machine's ledger (a fresh one
    without a mission context) and the mission's flags. Always SUCCESS."""

    def __init__(self, name: str = "start") -> None:
        super().__init__(name)
        self.bb = keys.attach(self)
        self.ledger = ObjectLedger()

    def setup(self, **kwargs: Any) -> None:
        """Take the recovery machine's ledger from the mission context (``context=``)."""
        if "context" in kwargs:
            self.ledger = kwargs["context"].recovery.ledger

    def update(self) -> Status:
        keys.publish(self.bb, self.ledger)
        for key, value in ((keys.FINISHED, False), (keys.ABORTED, False),
                           (keys.FAILURE, None), (keys.CANDIDATE, None)):
            self.bb.set(key, value)
        self.feedback_message = "blackboard ready"
        return Status.SUCCESS


class NotDone(py_trees.behaviour.Behaviour):
    """SUCCESS while the mission goes on; FAILURE once it finished or aborted."""

    def __init__(self, name: str = "workspace not done?") -> None:
        super().__init__(name)
        self.bb = keys.attach(self, Access.READ, (keys.FINISHED, keys.ABORTED))

    def update(self) -> Status:
        done = self.bb.get(keys.FINISHED) or self.bb.get(keys.ABORTED)
        self.feedback_message = "finished" if done else "objects may remain"
        return Status.FAILURE if done else Status.SUCCESS


class Cleared(py_trees.behaviour.Behaviour):
    """SUCCESS when the mission finished; FAILURE when it was aborted."""

    def __init__(self, name: str = "cleared?") -> None:
        super().__init__(name)
        self.bb = keys.attach(self, Access.READ, (keys.FINISHED,))

    def update(self) -> Status:
        if self.bb.get(keys.FINISHED):
            self.feedback_message = "the workspace is clear"
            return Status.SUCCESS
        self.feedback_message = "the mission was aborted"
        return Status.FAILURE


def build_root(stages: list[py_trees.behaviour.Behaviour] | None = None
               ) -> py_trees.behaviour.Behaviour:
    """Return the root of the declutter tree (no infrastructure: drawable offline).

    ``stages`` replaces the pick-and-place stages (tests script them); by default one of each
    STAGE_BEHAVIOURS.
    """
    children = stages if stages is not None else [cls() for cls in STAGE_BEHAVIOURS]
    pick_and_place = Sequence("pick and place", memory=True, children=children)
    attempt = Selector("attempt, else recover", memory=True, children=[pick_and_place, Recover()])
    next_object = Sequence("next object", memory=True, children=[NotDone(), attempt])
    loop = Repeat("object after object", child=next_object, num_success=-1)
    until_clear = Selector("until the workspace is clear", memory=True,
                           children=[loop, Cleared()])
    return Sequence("declutter", memory=True, children=[Start(), until_clear])
