"""Fitting the tool-kind recogniser on simulated survey views of preference tools.

Each scene lays two to five preference tools of random families (fresh variants) on a bare
floor at random, non-overlapping poses, and one view from where the robot stands looks at them
as the survey does: from 0.3 m in front of ``SURVEY_FROM_XY``, 1 m up, at the floor's centre,
through the ``hsr`` reality's sensor. Every tool seen by 30 pixels or more gives its observed
surface points (the frame's ground-truth segmentation picks them, as a detector's mask would)
and, for training, its family. The first-object bench draws its scenes the same way with the
camera where it stands; training scenes jitter the camera by up to ``CAMERA_JITTER_M`` each way,
and take world seeds of their own (``TRAINING_SEED_BASE``), apart from the bench's.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..geometry import apply
from ..pool import map_tasks
from ..robot.camera import XTION, deproject_at
from ..skills.preference.selection import shape_features
from ..skills.preference.tool_kinds import SHAPE, ToolKinds, build_network
from ..world.catalogue.preference import FAMILIES, family_of, preference_variant
from ..world.catalogue.shapes import ObjectSpec
from ..world.oracle.heap import look_at
from ..world.oracle.scripted_operator import ObjectPose, ToolScene
from ..world.reality import load_reality, reality_path
from .classifier import fit_network
from .preference_data import place_tools

SURVEY_FROM_XY = (-0.7, 0.0)
"""Where the robot stands, looking at tools laid about the origin."""
TOOLS_PER_SCENE = (2, 5)
MIN_SEEN_PX = 30
CAMERA_JITTER_M = 0.1
TRAINING_SEED_BASE = 8_000_000
"""Training scene n of seed s is world seed TRAINING_SEED_BASE + SEED_STRIDE * s + n."""
SEED_STRIDE = 10_000
EPOCHS = 600
WEIGHT_DECAY = 1e-3


@dataclass(frozen=True)
class SurveyedTool:
    """One tool a survey saw: its observed surface points (N, 3, world), its spec and its true
    pose (ground truth: for the scripted operator and the training labels only)."""

    points: np.ndarray
    spec: ObjectSpec
    pose: ObjectPose


def survey_tools(seed: int, camera_jitter_m: float = 0.0) -> list[SurveyedTool]:
    """Return the tools of world seed ``seed``'s scene that the survey view sees (see the
    module docstring), fewer than two when the scene's tools did not find room or were not
    seen. The camera is moved by up to ``camera_jitter_m`` each way, from a stream of its own,
    so the scene is the same at any jitter."""
    rng = np.random.default_rng(seed)
    reality = load_reality(reality_path("hsr"))
    reality.reset(seed)
    tools = [preference_variant(FAMILIES[int(rng.integers(len(FAMILIES)))], rng)
             for _ in range(int(rng.integers(TOOLS_PER_SCENE[0], TOOLS_PER_SCENE[1] + 1)))]
    tools, placements = place_tools(tools, rng)
    if len(tools) < 2:
        return []
    eye = np.array([SURVEY_FROM_XY[0] + 0.3, 0.0, 1.0])
    eye += np.random.default_rng([seed, 1]).uniform(-1, 1, 3) * camera_jitter_m
    T = look_at(eye, np.zeros(3))
    seen = []
    with ToolScene(tools, placements, rng) as scene:
        view = scene.rgbd(T, reality)
        for body in scene.bodies:
            v, u = np.nonzero((view.segmentation == body) & (view.depth_m > 0))
            if len(u) < MIN_SEEN_PX:
                continue
            camera = deproject_at(np.column_stack([u, v]).astype(np.float64),
                                  view.depth_m[v, u].astype(np.float64), XTION)
            seen.append(SurveyedTool(apply(T, camera), scene.spec_of[body], scene.pose(body)))
    return seen


def kind_samples(seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Return one training scene's shape features (K, SHAPE) and family indices (K,)."""
    tools = survey_tools(seed, CAMERA_JITTER_M)
    x = np.array([shape_features(t.points, SURVEY_FROM_XY)[:SHAPE] for t in tools],
                 np.float32).reshape(len(tools), SHAPE)
    return x, np.array([FAMILIES.index(family_of(t.spec)) for t in tools], np.int64)


def fit(x: np.ndarray, y: np.ndarray, seed: int) -> ToolKinds:
    """Return a recogniser fitted to shape features ``x`` and family indices ``y``."""
    network, mean, scale = fit_network(lambda: build_network(len(FAMILIES)), x, y, seed,
                                       EPOCHS, WEIGHT_DECAY)
    return ToolKinds(network, mean, scale, FAMILIES)


def train_tool_kinds(scenes: int, seed: int = 0, workers: int = 1,
                     held_out: float = 0.25) -> tuple[ToolKinds, dict]:
    """Return a recogniser fitted on ``scenes`` training scenes, its record (``info``: scene
    seeds, samples, held-out accuracy and confusion) stored in it, and that record with the
    seconds rendering and the whole took.

    The last ``held_out`` share of scenes is scored by a recogniser fitted on the rest; the one
    returned is refitted on all of them. Raises ValueError for fewer than two scenes.
    """
    if scenes < 2:
        raise ValueError(f"need at least two scenes (one held out), got {scenes}")
    start = time.perf_counter()
    seeds = [TRAINING_SEED_BASE + SEED_STRIDE * seed + i for i in range(scenes)]
    parts = map_tasks(kind_samples, seeds, workers=workers, progress="rendering scenes")
    render_s = time.perf_counter() - start
    split = min(scenes - 1, max(1, int(round(scenes * (1 - held_out)))))
    x_fit, y_fit = (np.concatenate(a) for a in zip(*parts[:split], strict=True))
    x_test, y_test = (np.concatenate(a) for a in zip(*parts[split:], strict=True))
    predicted = fit(x_fit, y_fit, seed).probabilities(x_test).argmax(axis=1)
    confusion = np.zeros((len(FAMILIES), len(FAMILIES)), int)
    np.add.at(confusion, (y_test, predicted), 1)
    model = fit(np.concatenate([x_fit, x_test]), np.concatenate([y_fit, y_test]), seed)
    model.info = {
        "scenes": scenes, "seed": seed, "scene_seeds": [seeds[0], seeds[-1]],
        "samples": int(len(y_fit) + len(y_test)), "held_out_samples": int(len(y_test)),
        "held_out_accuracy": float(np.mean(predicted == y_test)),
        "held_out_confusion": {"rows_true_columns_predicted": list(FAMILIES),
                               "counts": confusion.tolist()},
        "camera_jitter_m": CAMERA_JITTER_M, "epochs": EPOCHS}
    # Timings stay out of the model's record: the same seed writes the same file.
    return model, {**model.info, "render_s": round(render_s, 1),
                   "train_s": round(time.perf_counter() - start, 1)}
