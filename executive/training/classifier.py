"""Fitting the appearance classifier on simulated frames.

Scenes of machine-shop objects (two per class) are rendered from survey and close-up views under
the ``workshop`` reality's lighting and noise; every detection is labelled with the class of the
object whose pixels it covers (ground truth, used for labels only), and an MLP is fitted.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

from ..pool import map_tasks
from ..robot.site import CLASSES, workspace_bounds
from ..skills.classify import AppearanceClassifier, build_network, features
from ..skills.control import LOOK
from ..skills.perception import segment
from ..world.catalogue.scene import choose_machine_shop, scatter
from ..world.reality import load_reality, reality_path
from ..world.simulated_robot import SimulatedRobot
from ..world.world import World

SURVEY_TILTS_DEG = (14.0, 24.0, 34.0)


@dataclass(frozen=True)
class SceneTask:
    """One training scene: its seed."""

    seed: int


def scene_samples(task: SceneTask) -> tuple[np.ndarray, np.ndarray]:
    """Return (features, class indices) of every detection in one scene's views."""
    reality = load_reality(reality_path("workshop"))
    rng = np.random.default_rng(task.seed)
    rows, labels = [], []
    with World(seed=task.seed, reality=reality) as world:
        specs = choose_machine_shop(2, rng)
        bodies = scatter(world, specs, rng)
        cls_of = {b: CLASSES.index(s.cls) for b, s in zip(bodies, specs, strict=True)}
        robot = SimulatedRobot(world)
        for tilt in SURVEY_TILTS_DEG:
            world.teleport_base((rng.uniform(-0.1, 0.5), rng.uniform(-0.3, 0.3),
                                 rng.uniform(-0.3, 0.3)))
            robot.move_joints({**LOOK, "head_tilt": -np.deg2rad(90 - tilt)})
            frame = world.capture()
            obs = robot.observation_of(frame)
            for det in segment(obs, workspace_bounds(), robot.base_pose()[:2], rng):
                ids, counts = np.unique(frame.segmentation[det.mask], return_counts=True)
                body = int(ids[np.argmax(counts)])
                if body in cls_of:
                    rows.append(features(det, obs.rgb))
                    labels.append(cls_of[body])
    return np.array(rows, np.float32).reshape(-1, len(rows[0]) if rows else 0), np.array(labels)


def fit(x: np.ndarray, y: np.ndarray, seed: int, epochs: int = 400) -> AppearanceClassifier:
    """Return a classifier fitted to features ``x`` and class indices ``y``."""
    torch.manual_seed(seed)
    mean, scale = x.mean(axis=0), x.std(axis=0) + 1e-3
    network = build_network(len(CLASSES))
    optimiser = torch.optim.Adam(network.parameters(), lr=1e-2, weight_decay=1e-4)
    inputs = torch.from_numpy((x - mean) / scale).float()
    targets = torch.from_numpy(y).long()
    loss_fn = nn.CrossEntropyLoss()
    for _ in range(epochs):
        optimiser.zero_grad()
        loss = loss_fn(network(inputs), targets)
        loss.backward()
        optimiser.step()
    network.eval()
    return AppearanceClassifier(network, mean.astype(np.float32), scale.astype(np.float32),
                                CLASSES)


def train_classifier(scenes: int, seed: int = 0, workers: int = 1,
                     held_out: float = 0.25) -> tuple[AppearanceClassifier, dict]:
    """Return a classifier fitted on ``scenes`` simulated scenes and its held-out accuracy.

    The last ``held_out`` fraction of scenes is kept out of fitting and scored; the returned
    classifier is then refitted on all scenes.
    """
    tasks = [SceneTask(seed * 10_000 + i) for i in range(scenes)]
    parts = map_tasks(scene_samples, tasks, workers=workers, progress="rendering scenes")
    split = max(1, int(round(scenes * (1 - held_out))))
    x_fit = np.concatenate([p[0] for p in parts[:split]])
    y_fit = np.concatenate([p[1] for p in parts[:split]])
    x_test = np.concatenate([p[0] for p in parts[split:]])
    y_test = np.concatenate([p[1] for p in parts[split:]])
    probe = fit(x_fit, y_fit, seed)
    names, _ = probe.predict(x_test)
    accuracy = float(np.mean([CLASSES.index(n) == t for n, t in zip(names, y_test, strict=True)]))
    model = fit(np.concatenate([x_fit, x_test]), np.concatenate([y_fit, y_test]), seed)
    return model, {"samples": int(len(y_fit) + len(y_test)), "held_out_samples": int(len(y_test)),
                   "held_out_accuracy": accuracy}
