"""Align graspable cylinder: bring the base so the cylinder stands over the grasp, look again
from close, and refine the grasp on the close view."""

from __future__ import annotations

from ..skills.stages.align import align
from . import keys
from .stage import Stage


class AlignCylinder(Stage):
    """SUCCESS with the refined grasp and the target's class pooled over the survey and close
    views; FAILURE control.base_error (object not where it should be), perceive.misclassify
    (the pooled class is ambiguous), control.ik_fail (out of reach)."""

    stage = "align"
    title = "align graspable cylinder"
    table_row = "execution"

    def run(self) -> dict:
        ctx = self.context
        target = self.bb.get(keys.TARGET)
        refined, close = align(ctx.robot, self.bb.get(keys.CANDIDATE), target, ctx.planner,
                               ctx.classifier, ctx.rng, self.bb.get(keys.EXCLUDED),
                               signals=self.signals, tracks=ctx.tracks)
        self.bb.set(keys.CANDIDATE, refined)
        # The bin is the pooled class of every view of the object, the close one included.
        self.bb.set(keys.TARGET, target.with_label(close.label, close.confidence,
                                                   target.posterior))
        return {**refined.as_dict(), "close_label": close.label,
                "close_confidence": round(close.confidence, 3)}

    def skip_reason(self) -> str | None:
        controller = self.context.controller
        if controller.whole_body:
            return f"the {controller.name} controller reaches with the whole body"
        return None

    def describe(self, outputs: dict) -> str:
        return outputs.get("skipped", "cylinder over the grasp")
