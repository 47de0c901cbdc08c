"""Plan grasp: the grasp policy's best grasp on the target, avoiding grasps that failed."""

from __future__ import annotations

from ..skills.stages.plan import plan_all
from . import keys
from .stage import Stage


class PlanGrasp(Stage):
    """SUCCESS with a grasp candidate; FAILURE plan.no_grasp when the policy has none left."""

    stage = "plan"
    title = "plan grasp"
    table_row = "planning"

    def run(self) -> dict:
        ctx = self.context
        scene = self.bb.get(keys.SCENE)
        ranked = plan_all(ctx.planner, self.bb.get(keys.TARGET), scene.observation,
                               self.bb.get(keys.EXCLUDED))
        candidate = ranked[0]
        self.signals.note("quality", candidate.quality)
        self.signals.note("planned_height_mm", 1e3 * candidate.pose.z, 2)
        self.signals.note("candidates", len(ranked))
        self.bb.set(keys.CANDIDATES, ranked)
        self.bb.set(keys.CANDIDATE, candidate)
        return candidate.as_dict()

    def describe(self, outputs: dict) -> str:
        return f"{outputs['planner']} grasp, quality {outputs['quality']:.2f}"
