"""Align graspable cylinder: bring the base so the cylinder stands over the grasp, look again
from close, and refine the grasp on the close view."""

from __future__ import annotations

from ..skills.stages.align import align
from . import keys
from .stage import Stage


class AlignCylinder(Stage):
    """SUCCESS with the refined grasp; FAILURE control.base_error (object not where it should
    be), perceive.misclassify (the close view disagrees), control.ik_fail (out of reach)."""

    stage = "align"
    title = "align graspable cylinder"
    table_row = "execution"

    def run(self) -> dict:
        ctx = self.context
        refined, close = align(ctx.robot, self.bb.get(keys.CANDIDATE),
                               self.bb.get(keys.TARGET), ctx.planner, ctx.classifier,
                               ctx.rng, self.bb.get(keys.EXCLUDED), signals=self.signals)
        self.bb.set(keys.CANDIDATE, refined)
        return {**refined.as_dict(), "close_label": close.label}

    def skip_reason(self) -> str | None:
        controller = self.context.controller
        if controller.whole_body:
            return f"the {controller.name} controller reaches with the whole body"
        return None

    def describe(self, outputs: dict) -> str:
        return outputs.get("skipped", "cylinder over the grasp")
