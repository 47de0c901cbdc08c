"""Object classes from appearance: colour and shape features of a detection, a small MLP.

The model is fitted on simulated frames (``executive train classifier``); its weights ship in
``executive/models/classifier.pt`` with the feature scaling and the class names.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import torch
from torch import nn

from .perception import Detection

CLASSIFIER_PATH = Path(__file__).resolve().parent.parent / "models" / "classifier.pt"
HUE_BINS, SAT_BINS, VAL_BINS = 18, 4, 4
FEATURES = HUE_BINS + SAT_BINS + VAL_BINS + 3 + 4


class ModelFileError(Exception):
    """A model file is missing or unreadable; the message names the file."""


def features(detection: Detection, rgb: np.ndarray) -> np.ndarray:
    """Return the appearance feature vector of a detection: colour histograms over its pixels,
    its mean colour, its height and the extents of its footprint."""
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)[detection.mask].astype(np.float64)
    hue, sat, val = hsv[:, 0] / 180.0, hsv[:, 1] / 255.0, hsv[:, 2] / 255.0
    # Hue means little for grey pixels: weight it by saturation.
    hue_hist = np.histogram(hue, HUE_BINS, (0, 1), weights=sat + 1e-3)[0]
    parts = [
        hue_hist / max(hue_hist.sum(), 1e-9),
        np.histogram(sat, SAT_BINS, (0, 1))[0] / len(sat),
        np.histogram(val, VAL_BINS, (0, 1))[0] / len(val),
        rgb[detection.mask].mean(axis=0) / 255.0,
        np.array([detection.height_m, *_extents(detection.footprint)]) * 10.0,
    ]
    return np.concatenate(parts).astype(np.float32)


def _extents(xy: np.ndarray) -> tuple[float, float, float]:
    """Return the footprint's length and width along its principal axes, and their ratio."""
    centred = xy - xy.mean(axis=0)
    axes = np.linalg.svd(centred, full_matrices=False)[2] if len(xy) > 2 else np.eye(2)
    spans = np.ptp(centred @ axes.T, axis=0) if len(xy) > 1 else np.zeros(2)
    return float(spans[0]), float(spans[1]), float(spans[1] / max(spans[0], 1e-6))


def build_network(classes: int) -> nn.Module:
    """Return the classifier network: features -> 64 -> classes."""
    return nn.Sequential(nn.Linear(FEATURES, 64), nn.ReLU(), nn.Linear(64, classes))


@dataclass
class AppearanceClassifier:
    """A fitted classifier: the network, the feature scaling and the class names."""

    network: nn.Module
    mean: np.ndarray
    scale: np.ndarray
    classes: tuple[str, ...]

    def predict(self, x: np.ndarray) -> tuple[list[str], np.ndarray]:
        """Return the class names and probabilities (N, C) of feature rows ``x`` (N, F)."""
        with torch.no_grad():
            logits = self.network(torch.from_numpy((x - self.mean) / self.scale).float())
            probs = torch.softmax(logits, dim=1).numpy()
        return [self.classes[i] for i in probs.argmax(axis=1)], probs

    def label(self, detection: Detection, rgb: np.ndarray) -> Detection:
        """Return the detection labelled with its most likely class, that probability and the
        probability of every class."""
        names, probs = self.predict(features(detection, rgb)[None])
        return detection.with_label(names[0], float(probs[0].max()),
                                    tuple(round(float(p), 6) for p in probs[0]))

    def save(self, path: Path) -> None:
        """Write the classifier to ``path``."""
        path.parent.mkdir(parents=True, exist_ok=True)
        torch.save({"state": self.network.state_dict(), "mean": self.mean.tolist(),
                    "scale": self.scale.tolist(), "classes": list(self.classes)}, path)

    @classmethod
    def load(cls, path: Path = CLASSIFIER_PATH) -> AppearanceClassifier:
        """Return the classifier stored at ``path``.

        Raises ModelFileError naming the file when it is missing, corrupt or of another shape.
        """
        try:
            blob = torch.load(path, map_location="cpu", weights_only=True)
            classes = tuple(blob["classes"])
            network = build_network(len(classes))
            network.load_state_dict(blob["state"])
        except FileNotFoundError:
            raise ModelFileError(f"{path}: classifier model file not found; "
                                 "make it with 'executive train classifier'") from None
        except Exception as err:  # torch raises many kinds for a damaged file
            raise ModelFileError(f"{path}: not a classifier model file ({err})") from None
        network.eval()
        return cls(network, np.asarray(blob["mean"], np.float32),
                   np.asarray(blob["scale"], np.float32), classes)
