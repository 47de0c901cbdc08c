"""Align graspable cylinder: bring the base so the cylinder stands over the grasp, look again
from close, and refine the grasp on the close view."""

from __future__ import annotations

from ..skills.failures import SkillFailure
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
        if ctx.controller.whole_body:
            return {"skipped": f"the {ctx.controller.name} controller reaches with the whole "
                               "body"}
        if self.take_injected("control.ik_fail"):
            raise SkillFailure("control.ik_fail", "no joint solution reaches the grasp "
                               "(injected fault)")
        refined, close = align(ctx.robot, self.bb.get(keys.CANDIDATE),
                                    self.bb.get(keys.TARGET), ctx.planner, ctx.classifier,
                                    ctx.rng, self.bb.get(keys.EXCLUDED))
        self.bb.set(keys.CANDIDATE, refined)
        return {**refined.as_dict(), "close_label": close.label}

    def describe(self, outputs: dict) -> str:
        return outputs.get("skipped", "cylinder over the grasp")
