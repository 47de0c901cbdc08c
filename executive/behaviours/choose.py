"""Choose: the object nearest the robot, and whether it is the one tried before."""

from __future__ import annotations

from ..skills.stages.choose import choose_nearest
from . import keys
from .stage import Stage


class ChooseNearest(Stage):
    """SUCCESS with the nearest detection as the target. Never fails: perceive guarantees at
    least one object."""

    stage = "choose"
    title = "choose nearest object"
    table_row = "segmentation"

    def run(self) -> dict:
        ctx = self.context
        target = choose_nearest(self.bb.get(keys.SCENE), ctx.robot)
        same = ctx.recovery.chose(target)
        keys.publish(self.bb, ctx.recovery.ledger)
        return {"centroid": target.centroid.round(4).tolist(), "label": target.label,
                "same_as_before": same}

    def describe(self, outputs: dict) -> str:
        return f"{outputs['label']} at {outputs['centroid'][:2]}"
