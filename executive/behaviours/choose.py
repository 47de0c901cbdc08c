"""Choose: the object nearest the robot, and whether it is the one tried before."""

from __future__ import annotations

import numpy as np

from ..skills.stages.choose import choose_nearest
from . import keys
from .stage import Stage

SAME_OBJECT_M = 0.08
"""A detection this close to the last target is taken to be the same object again."""


class ChooseNearest(Stage):
    """SUCCESS with the nearest detection as the target. Never fails: perceive guarantees at
    least one object."""

    stage = "choose"
    title = "choose nearest object"
    table_row = "segmentation"

    def run(self) -> dict:
        ctx = self.context
        target = choose_nearest(self.bb.get(keys.SCENE), ctx.robot)
        previous = self.bb.get(keys.TARGET) if self.bb.exists(keys.TARGET) else None
        same = previous is not None and float(
            np.hypot(*(previous.centroid[:2] - target.centroid[:2]))) < SAME_OBJECT_M
        if not same and self.bb.get(keys.ATTEMPT) > 1:
            # A different object from the one that failed: it starts at attempt 1.
            self.bb.set(keys.ATTEMPT, 1)
            self.bb.set(keys.OBJECT, self.bb.get(keys.OBJECT) + 1)
        if not same:
            self.bb.set(keys.EXCLUDED, [])
            ctx.recovery.new_object()
        self.bb.set(keys.TARGET, target)
        return {"centroid": target.centroid.round(4).tolist(), "label": target.label,
                "same_as_before": same}

    def describe(self, outputs: dict) -> str:
        return f"{outputs['label']} at {outputs['centroid'][:2]}"
