"""Verify lift: lift 30 cm and hold 5 s with the object still between the jaws."""

from __future__ import annotations

from ..skills.stages.verify import verify_lift
from . import keys
from .stage import Stage


class VerifyLift(Stage):
    """SUCCESS when the jaws still hold something after the hold; FAILURE grasp.slip."""

    stage = "verify"
    title = "verify lift"
    table_row = "execution"

    def run(self) -> dict:
        return {"width_m": verify_lift(self.context.robot, self.bb.get(keys.HELD_WIDTH),
                                       self.signals)}

    def describe(self, outputs: dict) -> str:
        return f"held 5 s at 30 cm, jaws at {outputs['width_m'] * 1e3:.0f} mm"
