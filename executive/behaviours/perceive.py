"""Perceive: survey the workspace from home; label every object on the floor and keep each
one's track; look again, from close, where a track says an object should be and none was seen."""

from __future__ import annotations

import numpy as np

from ..skills.failures import SkillFailure
from ..skills.perception import Detection, footprint
from ..skills.stages.perceive import Scene, in_view, look_closer, survey, sweep_views
from . import keys
from .stage import Stage

SWEEP_MIN_PIXELS = 80
"""From the sweep's viewpoints, under a metre from any part of the workspace, the smallest
object (a 3 cm clump of chips) covers some 200 pixels; the workspace's marked border seen at a
grazing angle leaves specks of 25-35."""


class Perceive(Stage):
    """SUCCESS with the scene of objects still to clear on the blackboard; FAILURE
    perceive.empty when none is seen and no track is left unresolved, camera.depth_hole when
    the frame lacks depth.

    Detections of objects given up on are left out, by their track or, failing that, by
    being within 10 cm of one. When the survey shows no object to clear
    while live tracks remain (a thin object can vanish from the survey view), the robot looks
    again from close at each one's predicted place, nearest first; a track unseen there too
    ends as lost, and the log says so (``lost_tracks``). When nothing is left to clear and
    no track is live, the robot sweeps the workspace once from its sides before it says so
    (``sweep_found``: objects to clear seen from each viewpoint): an object the survey never
    showed is found there, and a sweep that found nothing is not repeated until something is.
    """

    stage = "perceive"
    title = "perceive"
    table_row = "segmentation"
    _swept = False
    """Whether the last sweep found nothing, and nothing has been found since."""

    def run(self) -> dict:
        ctx = self.context
        scene = self.spoil(survey(ctx.robot, ctx.classifier, ctx.rng, signals=self.signals))
        active = self._associate(scene)
        looked, lost = [], []
        while not active and ctx.tracks.live():
            base = ctx.robot.base_pose()[:2]
            track = min(ctx.tracks.live(),
                        key=lambda t: float(np.hypot(*(t.position[:2] - base))))
            close = look_closer(ctx.robot, ctx.classifier, ctx.rng, track.position[:2],
                                self.signals)
            active = self._associate(close)
            found = any(d.track == track.id for d in active)
            looked.append({"track": track.id, "xy": track.position[:2].round(4).tolist(),
                           "found": found})
            if track.state == "active" and not found:
                ctx.tracks.end(track.id, "lost")
            if track.state == "lost":
                lost.append(track.id)
            if active:
                scene = close
        if not active and not self._swept:
            swept = []
            for _ in sweep_views(ctx.robot):
                view = survey(ctx.robot, ctx.classifier, ctx.rng, signals=self.signals)
                view = Scene(tuple(d for d in view.detections
                                   if int(d.mask.sum()) >= SWEEP_MIN_PIXELS), view.observation)
                active = self._associate(view)
                swept.append(len(active))
                if active:
                    scene = view
                    break
            self.signals.note("sweep_found", swept)
        self._swept = not active
        if not active:
            raise SkillFailure("perceive.empty", "no object stands on the workspace floor"
                               + (f"; tracks {lost} unseen where they were" if lost else ""))
        scene = Scene(tuple(active), scene.observation)
        self.bb.set(keys.SCENE, scene)
        outputs = {"detections": [_detection(d) for d in scene.detections]}
        if looked:
            outputs["looked_again"] = looked
        if lost:
            outputs["lost_tracks"] = lost
        return outputs

    def _associate(self, scene: Scene) -> list[Detection]:
        """Return the scene's detections of objects still to clear, each with its track."""
        tracks = self.context.tracks
        seen = tracks.observe(scene.detections,
                              in_view(scene.observation, self.context.robot.base_pose()[:2]))
        return [d for d in seen if tracks.get(d.track).state == "active"
                and not tracks.near_given_up(d.centroid)]

    def describe(self, outputs: dict) -> str:
        return f"{len(outputs['detections'])} objects on the floor"


def _detection(d: Detection) -> dict:
    """Return what the log keeps of a detection: enough to lay the object out again."""
    length, width, yaw = footprint(d)
    return {"centroid": d.centroid.round(4).tolist(), "label": d.label,
            "confidence": round(d.confidence, 3), "height_m": round(d.height_m, 4),
            "footprint_m": [round(length, 4), round(width, 4)], "yaw_rad": round(yaw, 4),
            "pixels": int(d.mask.sum()), "track": d.track}
