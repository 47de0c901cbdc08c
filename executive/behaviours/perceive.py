"""Perceive: survey the workspace from home; label every object on the floor."""

from __future__ import annotations

from ..skills.perception import Detection, footprint
from ..skills.stages.perceive import look
from . import keys
from .stage import Stage


class Perceive(Stage):
    """SUCCESS with the labelled scene on the blackboard; FAILURE perceive.empty when nothing
    stands on the floor, camera.depth_hole when the frame lacks depth."""

    stage = "perceive"
    title = "perceive"
    table_row = "segmentation"

    def run(self) -> dict:
        ctx = self.context
        skipped = self.bb.get(keys.SKIPPED) if self.bb.exists(keys.SKIPPED) else []
        scene = look(ctx.robot, ctx.classifier, ctx.rng, ignore=skipped, signals=self.signals)
        scene = self.spoil(scene)
        self.bb.set(keys.SCENE, scene)
        return {"detections": [_detection(d) for d in scene.detections]}

    def describe(self, outputs: dict) -> str:
        return f"{len(outputs['detections'])} objects on the floor"


def _detection(d: Detection) -> dict:
    """Return what the log keeps of a detection: enough to lay the object out again."""
    length, width, yaw = footprint(d)
    return {"centroid": d.centroid.round(4).tolist(), "label": d.label,
            "confidence": round(d.confidence, 3), "height_m": round(d.height_m, 4),
            "footprint_m": [round(length, 4), round(width, 4)], "yaw_rad": round(yaw, 4),
            "pixels": int(d.mask.sum())}
