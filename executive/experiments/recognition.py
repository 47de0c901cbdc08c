"""Recognition under appearance shift: classifiers scored on the mission's views of unseen
scenes, under several lighting conditions.

Each scene (two machine-shop objects per class, scattered) is viewed as a mission views it:
the survey from home 34 deg from vertical, then, for each object the survey found (up to
``close_views``), a close view 14 deg from vertical with the graspable cylinder over where the
survey saw it; the survey's every detection and each close view's detection nearest its target
(the one ``align`` classifies) are scored against the class of the object they cover (ground
truth, for scoring only). Every condition renders the same scene seeds (common random numbers),
which lie in a range no training run uses (``scene_seeds``), and every classifier is scored on
the very same detections.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..pool import map_tasks
from ..robot.site import CLASSES
from ..skills.classify import AppearanceClassifier
from ..skills.perception import nearest
from ..training.classifier import (
    CLOSE_TILT_DEG,
    SURVEY_TILT_DEG,
    Labelled,
    cylinder_over,
    head_to,
    lit_reality,
    look_from,
)
from ..world.catalogue.scene import choose_machine_shop, scatter
from ..world.reality import Reality, load_reality, reality_path
from ..world.simulated_robot import SimulatedRobot
from ..world.world import World

EVAL_SEED_BASE = 1_000_000
"""Scene i of bench seed S is world seed EVAL_SEED_BASE + S * EVAL_SEED_STRIDE + i: above
every training scene (``train classifier`` seeds below 100 use world seeds below it)."""
EVAL_SEED_STRIDE = 1_000
MAX_SCENES = EVAL_SEED_STRIDE
GOAL_IN_RANGE, GOAL_OUT_OF_RANGE = 0.99, 0.97


@dataclass(frozen=True)
class Condition:
    """One way the scenes are lit: a packaged reality, plus a lighting effect with
    ``lighting``'s parameters when given, and the accuracy asked of a classifier there."""

    name: str
    lighting: dict[str, float] | None = None
    reality: str = "hsr"
    goal: float = GOAL_OUT_OF_RANGE

    def make_reality(self) -> Reality:
        """Return the reality this condition renders under."""
        if self.lighting is None:
            return load_reality(reality_path(self.reality))
        if self.reality != "hsr":
            raise ValueError(f"{self.name}: a lighting is added to the hsr reality only")
        return lit_reality(self.lighting)


def _lit(name: str, gain: float = 1.0, cast: float = 0.04, tilt: float = 30.0) -> Condition:
    return Condition(name, {"gain": gain, "cast": cast, "light_tilt_deg": tilt})


CONDITIONS: tuple[Condition, ...] = (
    Condition("hsr", goal=GOAL_IN_RANGE),
    Condition("workshop", reality="workshop", goal=GOAL_IN_RANGE),
    _lit("gain_0.6", gain=0.6),
    _lit("gain_1.4", gain=1.4),
    _lit("gain_0.45", gain=0.45),
    _lit("gain_1.6", gain=1.6),
    _lit("cast_0.15", cast=0.15),
    _lit("tilt_75", tilt=75.0),
)
"""The packaged conditions: no lighting effect (``hsr``), the ``workshop`` reality's, then
lighting at the training range's edges (gain 0.6 and 1.4: ``TRAINING_LIGHTING``) and beyond
them (gain 0.45 and 1.6, cast 0.15, light tilt 75 deg), one parameter at a time."""


@dataclass(frozen=True)
class Sample:
    """One scored detection: where it came from, its true class and what a classifier said."""

    condition: str
    classifier: str
    view: str
    truth: str
    predicted: str
    seed: int = 0


@dataclass(frozen=True)
class SceneTask:
    """One scene under one condition, scored by the classifiers at ``models`` (name, path)."""

    condition: Condition
    seed: int
    models: tuple[tuple[str, str], ...]
    close_views: int | None = None


def scene_seeds(scenes: int, seed: int) -> list[int]:
    """Return the world seeds of the bench's ``scenes`` scenes for bench seed ``seed``.

    Raises ValueError for no scenes or more than MAX_SCENES.
    """
    if not 1 <= scenes <= MAX_SCENES:
        raise ValueError(f"scenes must be 1 to {MAX_SCENES}, got {scenes}")
    return [EVAL_SEED_BASE + seed * EVAL_SEED_STRIDE + i for i in range(scenes)]


def mission_views(world: World, robot: SimulatedRobot, rng: np.random.Generator,
                  classes: dict[int, str], close_views: int | None = None
                  ) -> list[tuple[str, Labelled]]:
    """Return the labelled detections of a mission's views of the scene, each with its view
    ("survey" or "close"): the survey from home, then a close view over each of the first
    ``close_views`` (default all) objects the survey found, keeping the detection nearest the
    target."""
    head_to(robot, SURVEY_TILT_DEG)
    survey = look_from(world, robot, rng, classes, np.zeros(3))
    found = [("survey", s) for s in survey]
    targets = [s.detection.centroid[:2] for s in survey][:close_views]
    head_to(robot, CLOSE_TILT_DEG)
    for xy in targets:
        close = look_from(world, robot, rng, classes, cylinder_over(robot, xy, 0.0))
        pick = nearest([c.detection for c in close], xy)
        found += [("close", c) for c in close if c.detection is pick]
    return found


def score_scene(task: SceneTask) -> tuple[list[Sample], dict[str, list[float]]]:
    """Return every scored detection of one scene under its condition, for every classifier,
    and each classifier's labelling times (ms per detection). Raises ModelFileError for a
    model that does not load."""
    classifiers = {name: AppearanceClassifier.load(Path(path)) for name, path in task.models}
    rng = np.random.default_rng(task.seed)
    samples, times = [], {name: [] for name in classifiers}
    with World(seed=task.seed, reality=task.condition.make_reality()) as world:
        specs = choose_machine_shop(2, rng)
        bodies = scatter(world, specs, rng)
        classes = {b: s.cls for b, s in zip(bodies, specs, strict=True)}
        robot = SimulatedRobot(world)
        for view, seen in mission_views(world, robot, rng, classes, task.close_views):
            for name, classifier in classifiers.items():
                start = time.perf_counter()
                label = classifier.label(seen.detection, seen.rgb).label
                times[name].append(1e3 * (time.perf_counter() - start))
                samples.append(Sample(task.condition.name, name, view, seen.cls, str(label),
                                      task.seed))
    return samples, times


def confusion(samples: Sequence[Sample], classes: Sequence[str] = CLASSES) -> list[list[int]]:
    """Return the confusion matrix of ``samples``: row = true class, column = predicted class,
    both in ``classes``' order. Raises ValueError for a class not in ``classes``."""
    index = {c: i for i, c in enumerate(classes)}
    matrix = np.zeros((len(classes), len(classes)), int)
    for s in samples:
        if s.truth not in index or s.predicted not in index:
            raise ValueError(f"class {s.truth!r} or {s.predicted!r} not in {list(classes)}")
        matrix[index[s.truth], index[s.predicted]] += 1
    return matrix.tolist()


def accuracy(samples: Sequence[Sample]) -> float | None:
    """Return the fraction of ``samples`` whose prediction is their true class (None: none)."""
    if not samples:
        return None
    return sum(s.truth == s.predicted for s in samples) / len(samples)


def aggregate(samples: Sequence[Sample], conditions: Sequence[Condition],
              classifiers: Sequence[str], classes: Sequence[str] = CLASSES) -> dict:
    """Return, per condition and classifier, the detections scored, the accuracy over them
    and over survey and close views apart, whether it meets the condition's goal, the
    confusion matrix (``confusion``) and the detections got wrong (seed, view, truth,
    predicted)."""
    result = {}
    for condition in conditions:
        rows = {}
        for name in classifiers:
            mine = [s for s in samples if s.condition == condition.name and s.classifier == name]
            overall = accuracy(mine)
            rows[name] = {
                "detections": len(mine), "accuracy": overall,
                "survey_accuracy": accuracy([s for s in mine if s.view == "survey"]),
                "close_accuracy": accuracy([s for s in mine if s.view == "close"]),
                "meets_goal": overall is not None and overall >= condition.goal,
                "confusion": confusion(mine, classes),
                "wrong": [[s.seed, s.view, s.truth, s.predicted] for s in mine
                          if s.truth != s.predicted]}
        result[condition.name] = {"lighting": condition.lighting, "reality": condition.reality,
                                  "goal": condition.goal, "classifiers": rows}
    return result


def recognition_bench(models: Sequence[tuple[str, Path]], scenes: int, seed: int,
                      conditions: Sequence[Condition] = CONDITIONS, workers: int = 1,
                      close_views: int | None = None) -> dict:
    """Score the classifiers ``models`` (name, model file) on ``scenes`` unseen scenes under
    each of ``conditions``; return the figures (``aggregate``) with the scene seeds, each
    model's training record and whether its training scenes overlap these, and its labelling
    time per detection (p50 / p95 ms).

    Raises ValueError for a bad scene count, ModelFileError for a model that does not load.
    """
    seeds = scene_seeds(scenes, seed)
    loaded = {name: AppearanceClassifier.load(Path(path)) for name, path in models}
    tasks = [SceneTask(c, s, tuple((n, str(p)) for n, p in models), close_views)
             for c in conditions for s in seeds]
    start = time.perf_counter()
    parts = map_tasks(score_scene, tasks, workers=workers, progress="recognition scenes")
    samples = [s for part, _ in parts for s in part]
    times = {name: [t for _, ts in parts for t in ts[name]] for name in loaded}
    about = {}
    for name, path in models:
        info = loaded[name].info
        trained = info.get("scene_seeds")
        about[name] = {
            "path": str(path), "feature_set": loaded[name].feature_version,
            "trained_scene_seeds": trained, "held_out_accuracy": info.get("held_out_accuracy"),
            "command": info.get("command"),
            "overlaps_training": bool(trained) and trained[0] <= seeds[-1]
            and seeds[0] <= trained[1],
            "label_ms_p50": float(np.percentile(times[name], 50)) if times[name] else None,
            "label_ms_p95": float(np.percentile(times[name], 95)) if times[name] else None}
    return {"scenes": scenes, "seed": seed, "scene_seeds": [seeds[0], seeds[-1]],
            "close_views": close_views, "wall_s": round(time.perf_counter() - start, 1),
            "classes": list(CLASSES), "classifiers": about,
            "conditions": aggregate(samples, conditions, [n for n, _ in models])}
