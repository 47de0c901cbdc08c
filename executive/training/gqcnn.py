"""Fitting a GQ-CNN on labelled grasp data (``executive grasp dataset`` makes it).

Scenes are split, not grasps: a tenth of the scenes is held out, so the held-out figures are
on heaps the network never saw. Labels are robust success rates in [0, 1], fitted as soft
targets of the two-class output; crops are flipped at random (a grasp mirrored along or across
its axis is the same grasp). The record saved with the weights says how it was made.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import torch
from rich.console import Console
from rich.progress import Progress

from ..skills.grasping.gqcnn import GQCNN, TrainedGQCNN, network_inputs
from ..skills.grasping.policies import PolicySpec
from .grasp_dataset import load

HELD_OUT_FRACTION = 0.1
POSITIVE = 0.5
"""A grasp counts as good when its robust success rate is at least this."""


def split_scenes(scene: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Return a boolean mask of the rows whose scene is held out."""
    scenes = np.unique(scene)
    held = rng.choice(scenes, max(1, int(round(HELD_OUT_FRACTION * len(scenes)))),
                      replace=False)
    return np.isin(scene, held)


def evaluate(network: GQCNN, crops: np.ndarray, depth: np.ndarray,
             label: np.ndarray) -> dict:
    """Return accuracy, precision and recall at POSITIVE, and the mean soft cross-entropy."""
    quality = np.concatenate([network.quality(crops[k:k + 4096].astype(np.float32),
                                              depth[k:k + 4096])
                              for k in range(0, len(label), 4096)])
    predicted, actual = quality >= POSITIVE, label >= POSITIVE
    tp = int(np.sum(predicted & actual))
    q = np.clip(quality, 1e-6, 1 - 1e-6)
    return {"accuracy": float(np.mean(predicted == actual)),
            "precision": tp / max(int(predicted.sum()), 1),
            "recall": tp / max(int(actual.sum()), 1),
            "loss": float(-np.mean(label * np.log(q) + (1 - label) * np.log(1 - q))),
            "grasps": int(len(label)), "positive_fraction": float(actual.mean())}


def train_gqcnn(data_dir: Path, policy: PolicySpec, epochs: int = 8, seed: int = 0,
                batch: int = 256, rate: float = 1e-3) -> TrainedGQCNN:
    """Fit a GQ-CNN on the shards under ``data_dir``; return it with its training record.
    Raises FileNotFoundError when there is no data."""
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    data = load(data_dir)
    held = split_scenes(data["scene"], rng)
    train_idx, test_idx = np.nonzero(~held)[0], np.nonzero(held)[0]
    network = GQCNN()
    optimiser = torch.optim.Adam(network.parameters(), lr=rate)
    schedule = torch.optim.lr_scheduler.CosineAnnealingLR(optimiser, epochs)
    crops, depth, label = data["crops"], data["depth"], data["label"]
    start = time.perf_counter()
    with Progress(transient=True, console=Console(stderr=True)) as bar:
        job = bar.add_task(f"training {policy.name}", total=epochs * len(train_idx))
        for _ in range(epochs):
            network.train()
            train_idx = train_idx[rng.permutation(len(train_idx))]
            for k in range(0, len(train_idx), batch):
                rows = np.sort(train_idx[k:k + batch])
                image, pose = network_inputs(_flip(crops[rows].astype(np.float32), rng),
                                             depth[rows])
                target = torch.from_numpy(label[rows]).float()
                log_p = torch.log_softmax(network(image, pose), dim=1)
                loss = -(target * log_p[:, 1] + (1 - target) * log_p[:, 0]).mean()
                optimiser.zero_grad()
                loss.backward()
                optimiser.step()
                bar.advance(job, len(rows))
            schedule.step()
    network.eval()
    info = {"policy": policy.name, "data": _dataset_record(data_dir), "epochs": epochs,
            "seed": seed,
            "train_grasps": int(len(train_idx)), "train_s": time.perf_counter() - start,
            "held_out": evaluate(network, crops[test_idx], depth[test_idx], label[test_idx]),
            "train": evaluate(network, crops[train_idx[:20000]], depth[train_idx[:20000]],
                              label[train_idx[:20000]])}
    return TrainedGQCNN(network, info)


def _dataset_record(data_dir: Path) -> dict:
    """Return how the dataset was made (from its dataset.json), without local paths."""
    described = data_dir / "dataset.json"
    if not described.is_file():
        return {}
    record = json.loads(described.read_text())
    return {k: record[k] for k in ("policy", "scenes", "seed", "grasps", "positive", "config")
            if k in record}


def _flip(crops: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Return the crops, each mirrored along and/or across the jaw axis at random."""
    along = rng.random(len(crops)) < 0.5
    across = rng.random(len(crops)) < 0.5
    crops[along] = crops[along, :, ::-1]
    crops[across] = crops[across, ::-1, :]
    return crops

