"""Scenes rebuilt from what a robot saw: the first survey's detections of each trial, each
matched to the catalogue object of its class most like it, for a paired comparison.

Only the log's observations are used (class, position, footprint, height, yaw), never a seed or
truth: the rebuilt scene is the simulation's best model of what stood there.
"""

from __future__ import annotations

from ..record.log_reader import TrialRecord
from ..world.catalogue.scene import closest_object

Layout = tuple[tuple[str, float, float, float], ...]


def observed_layout(trial: TrialRecord) -> Layout:
    """Return the layout (catalogue id, x, y, yaw) the trial's first successful survey saw.

    Raises ValueError when the trial has no successful survey.
    """
    survey = next((r for r in trial.records if r["stage"] == "perceive"
                   and r["outcome"] == "success"), None)
    if survey is None:
        raise ValueError(f"{trial.path}: no successful survey to rebuild the scene from")
    layout = []
    for d in survey["outputs"]["detections"]:
        length, width = d["footprint_m"]
        spec = closest_object(d["label"], length, width, d["height_m"])
        x, y, _ = d["centroid"]
        layout.append((spec.id, float(x), float(y), float(d["yaw_rad"])))
    return tuple(layout)
