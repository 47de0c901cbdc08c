"""Fitting the appearance classifier on simulated frames under randomised appearance.

Each scene holds machine-shop objects (two per class, each colour jittered a little within its
catalogue colour) under the ``hsr`` reality's camera noise plus, in most scenes, a ``lighting``
effect drawn from one training range (gain, colour cast, light tilt; the light's azimuth is the
effect's own draw). The camera poses are the mission's, jittered: the survey from home 34 deg
from vertical, a wider view from anywhere behind the workspace, and close views 14 deg from
vertical with the graspable cylinder over an object (``skills/stages/align.py``). Every
detection is labelled with the class of the object whose pixels it mostly covers (the frame's
ground-truth segmentation, used for labels only), and an MLP is fitted on ``features``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
import torch
from torch import nn

from ..geometry import apply, planar
from ..pool import map_tasks
from ..robot.site import CLASSES, workspace_bounds
from ..skills.classify import FEATURE_SETS, FEATURE_VERSION, AppearanceClassifier, build_network
from ..skills.control import LOOK, cylinder_axis_in_base
from ..skills.perception import Detection, segment
from ..world.catalogue.objects import ObjectSpec
from ..world.catalogue.scene import choose_machine_shop, scatter
from ..world.effects import Lighting
from ..world.reality import Reality, load_reality, reality_path
from ..world.simulated_robot import SimulatedRobot
from ..world.world import World

SURVEY_TILT_DEG = 34.0
CLOSE_TILT_DEG = 14.0
TRAINING_LIGHTING = {"gain": (0.6, 1.4), "cast": (0.0, 0.1), "light_tilt_deg": (0.0, 60.0)}
"""The one range every training scene's lighting is drawn from, uniformly per parameter."""
UNLIT_SHARE = 0.25
"""The share of training scenes with no lighting effect (the ``hsr`` reality alone)."""
COLOUR_JITTER = 0.04
"""Each object's colour is scaled by up to this fraction overall and half of it per channel:
well inside the gaps between the catalogue's classes (the nearest, an aluminium extrusion and a
white PVC pipe, are ~13 % apart in brightness)."""
CLOSE_VIEWS = 4
"""Close views per training scene, each over an object drawn at random."""
CLOSE_OFFSET_M = 0.02
"""Standard deviation of where the cylinder stands from the object in a training close view."""
SCENE_SEED_STRIDE = 10_000
"""Training scene i of seed s is world seed s * SCENE_SEED_STRIDE + i."""


@dataclass(frozen=True)
class SceneTask:
    """One training scene: its seed."""

    seed: int


@dataclass(frozen=True)
class Labelled:
    """A detection in a frame and the true class of the object it covers."""

    detection: Detection
    rgb: np.ndarray
    cls: str


def lit_reality(lighting: dict[str, float] | None) -> Reality:
    """Return the ``hsr`` reality plus a ``lighting`` effect with parameters ``lighting``
    (none for None). Raises ValueError for a parameter the effect does not have."""
    effects = list(load_reality(reality_path("hsr")).effects)
    if lighting is not None:
        effects.append(Lighting(**lighting))
    return Reality(effects)


def draw_lighting(rng: np.random.Generator) -> dict[str, float] | None:
    """Return a training scene's lighting parameters from TRAINING_LIGHTING, or None (no
    lighting effect) for UNLIT_SHARE of scenes."""
    if rng.uniform() < UNLIT_SHARE:
        return None
    return {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in TRAINING_LIGHTING.items()}


def jitter_colour(spec: ObjectSpec, rng: np.random.Generator) -> ObjectSpec:
    """Return ``spec`` with its colour scaled by a random factor within COLOUR_JITTER."""
    scale = (1 + COLOUR_JITTER * rng.uniform(-1, 1)) * \
        (1 + 0.5 * COLOUR_JITTER * rng.uniform(-1, 1, 3))
    rgb = np.clip(np.asarray(spec.rgba[:3]) * scale, 0, 1)
    return replace(spec, rgba=(*map(float, rgb), spec.rgba[3]))


def look_from(world: World, robot: SimulatedRobot, rng: np.random.Generator,
              classes: dict[int, str], base_pose: np.ndarray | None = None
              ) -> list[Labelled]:
    """Capture a frame (after teleporting the base to ``base_pose`` when given) and return
    every detection that mostly covers an object of ``classes`` (body id -> class), with its
    true class; detections over the floor or something else are left out."""
    if base_pose is not None:
        world.teleport_base(tuple(float(v) for v in base_pose))
    frame = world.capture()
    obs = robot.observation_of(frame)
    found = []
    for det in segment(obs, workspace_bounds(), robot.base_pose()[:2], rng):
        ids, counts = np.unique(frame.segmentation[det.mask], return_counts=True)
        body = int(ids[np.argmax(counts)])
        if body in classes:
            found.append(Labelled(det, obs.rgb, classes[body]))
    return found


def head_to(robot: SimulatedRobot, tilt_deg: float) -> None:
    """Put the arm up and the head ``tilt_deg`` from vertical (the survey posture)."""
    robot.move_joints({**LOOK, "head_tilt": -np.deg2rad(90.0 - tilt_deg)})


def cylinder_over(robot: SimulatedRobot, xy: np.ndarray, yaw: float) -> np.ndarray:
    """Return the base pose (x, y, yaw) that stands the graspable cylinder over ``xy``."""
    axis = cylinder_axis_in_base(robot)
    at = apply(planar(0.0, 0.0, yaw), np.array([*axis, 0.0]))[:2]
    return np.array([xy[0] - at[0], xy[1] - at[1], yaw])


def scene_views(task: SceneTask) -> list[Labelled]:
    """Return the labelled detections of one training scene's views (see the module)."""
    rng = np.random.default_rng(task.seed)
    reality = lit_reality(draw_lighting(rng))
    with World(seed=task.seed, reality=reality) as world:
        specs = [jitter_colour(s, rng) for s in choose_machine_shop(2, rng)]
        bodies = scatter(world, specs, rng)
        classes = {b: s.cls for b, s in zip(bodies, specs, strict=True)}
        robot = SimulatedRobot(world)
        found = []
        head_to(robot, SURVEY_TILT_DEG + rng.uniform(-4, 4))
        found += look_from(world, robot, rng, classes, np.array(
            [rng.normal(0, 0.05), rng.normal(0, 0.05), rng.normal(0, 0.1)]))
        head_to(robot, rng.uniform(14, 34))
        found += look_from(world, robot, rng, classes, np.array(
            [rng.uniform(-0.1, 0.5), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3)]))
        head_to(robot, CLOSE_TILT_DEG + rng.uniform(-2, 2))
        for body in rng.choice(bodies, min(CLOSE_VIEWS, len(bodies)), replace=False):
            xy = world.truth.object_position(int(body))[:2] + rng.normal(0, CLOSE_OFFSET_M, 2)
            found += look_from(world, robot, rng, classes,
                               cylinder_over(robot, xy, rng.normal(0, 0.1)))
    return found


def scene_samples(task: SceneTask) -> tuple[np.ndarray, np.ndarray]:
    """Return (features (N, F), class indices (N,)) of every detection in one scene's views
    (N may be 0)."""
    extract, length = FEATURE_SETS[FEATURE_VERSION]
    views = scene_views(task)
    rows = [extract(v.detection, v.rgb) for v in views]
    return (np.array(rows, np.float32).reshape(len(rows), length),
            np.array([CLASSES.index(v.cls) for v in views], np.int64))


def fit_network(build: Callable[[], nn.Module], x: np.ndarray, y: np.ndarray, seed: int,
                epochs: int, weight_decay: float) -> tuple[nn.Module, np.ndarray, np.ndarray]:
    """Return a classifier network made by ``build`` (its weights drawn under ``seed``) and
    fitted to features ``x`` (N, F) and class indices ``y`` (N,) by full-batch Adam with
    cross-entropy, on one thread, so the same inputs and seed give the same weights; with the
    feature scaling it was fitted under (mean, scale; float32). The network is left in
    evaluation mode."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        torch.manual_seed(seed)
        network = build()
        mean, scale = x.mean(axis=0), x.std(axis=0) + 1e-3
        optimiser = torch.optim.Adam(network.parameters(), lr=1e-2,
                                     weight_decay=weight_decay)
        inputs = torch.from_numpy((x - mean) / scale).float()
        targets = torch.from_numpy(y).long()
        loss_fn = nn.CrossEntropyLoss()
        for _ in range(epochs):
            optimiser.zero_grad()
            loss = loss_fn(network(inputs), targets)
            loss.backward()
            optimiser.step()
    finally:
        torch.set_num_threads(threads)
    network.eval()
    return network, mean.astype(np.float32), scale.astype(np.float32)


def fit(x: np.ndarray, y: np.ndarray, seed: int, epochs: int = 400,
        weight_decay: float = 1e-3) -> AppearanceClassifier:
    """Return a classifier fitted to features ``x`` and class indices ``y`` (``fit_network``).
    The weight decay of 1e-3 (1e-4 before) keeps it smoother past the training range: gain 1.6
    on held-out scenes rose from 96 % to 98 %."""
    network, mean, scale = fit_network(lambda: build_network(len(CLASSES)), x, y, seed,
                                       epochs, weight_decay)
    return AppearanceClassifier(network, mean, scale, CLASSES)


def train_classifier(scenes: int, seed: int = 0, workers: int = 1,
                     held_out: float = 0.25) -> tuple[AppearanceClassifier, dict]:
    """Return a classifier fitted on ``scenes`` simulated scenes, its record (``info``: the
    scene seeds, samples, held-out accuracy, the training ranges) stored in it, and that record
    with the seconds rendering and the whole took (``render_s``, ``train_s``).

    The last ``held_out`` fraction of scenes is kept out of fitting and scored; the returned
    classifier is then refitted on all scenes. Raises ValueError for fewer than two scenes.
    """
    if scenes < 2:
        raise ValueError(f"need at least two scenes (one held out), got {scenes}")
    start = time.perf_counter()
    tasks = [SceneTask(seed * SCENE_SEED_STRIDE + i) for i in range(scenes)]
    parts = map_tasks(scene_samples, tasks, workers=workers, progress="rendering scenes")
    render_s = time.perf_counter() - start
    split = min(scenes - 1, max(1, int(round(scenes * (1 - held_out)))))
    x_fit = np.concatenate([p[0] for p in parts[:split]])
    y_fit = np.concatenate([p[1] for p in parts[:split]])
    x_test = np.concatenate([p[0] for p in parts[split:]])
    y_test = np.concatenate([p[1] for p in parts[split:]])
    probe = fit(x_fit, y_fit, seed)
    names, _ = probe.predict(x_test)
    accuracy = float(np.mean([CLASSES.index(n) == t for n, t in zip(names, y_test, strict=True)]))
    model = fit(np.concatenate([x_fit, x_test]), np.concatenate([y_fit, y_test]), seed)
    model.info = {
        "scenes": scenes, "seed": seed,
        "scene_seeds": [tasks[0].seed, tasks[-1].seed],
        "samples": int(len(y_fit) + len(y_test)), "held_out_samples": int(len(y_test)),
        "held_out_accuracy": accuracy, "feature_set": FEATURE_VERSION,
        "lighting": {k: list(v) for k, v in TRAINING_LIGHTING.items()},
        "unlit_share": UNLIT_SHARE, "colour_jitter": COLOUR_JITTER}
    # Timings stay out of the model's record: the same seed writes the same file.
    return model, {**model.info, "render_s": round(render_s, 1),
                   "train_s": round(time.perf_counter() - start, 1)}
