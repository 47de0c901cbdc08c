"""Grasp: descend and close the jaws on the planned grasp."""

from __future__ import annotations

from ..skills.perception import largest_span, span_along
from ..skills.stages.grasp import grasp, grasp_whole_body, grip_force_for
from . import keys
from .stage import Stage


class Grasp(Stage):
    """SUCCESS when the jaws close on something; FAILURE grasp.miss (closed on nothing) or
    grasp.collision (blocked on the way down)."""

    stage = "grasp"
    title = "grasp"
    table_row = "execution"

    def run(self) -> dict:
        ctx = self.context
        candidate = self.bb.get(keys.CANDIDATE)
        target = self.bb.get(keys.TARGET)
        self.signals.note("seen_width_mm", 1e3 * span_along(target, candidate.pose.theta), 2)
        self.signals.note("opening_mm", 1e3 * candidate.width_m, 2)
        span = largest_span(target)
        force = grip_force_for(span)
        self.signals.note("seen_size_mm", 1e3 * span, 2)
        self.signals.note("grip_force_n", force, 1)
        if ctx.controller.whole_body:
            width = grasp_whole_body(ctx.robot, candidate, ctx.controller, target.height_m,
                                     self.signals, force)
        else:
            width = grasp(ctx.robot, candidate, target.height_m, self.signals, force)
        self.bb.set(keys.HELD_WIDTH, width)
        return {"width_m": width}

    def describe(self, outputs: dict) -> str:
        return f"jaws closed to {outputs['width_m'] * 1e3:.0f} mm on the object"
