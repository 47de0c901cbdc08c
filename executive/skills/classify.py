"""Object classes from appearance: colour and shape features of a detection, a small MLP.

The colours are read relative to the floor around the object (``floor_balanced``): a change of
exposure or a colour cast scales the object and the floor alike, so the ratio holds where raw
colours do not. The model is fitted on simulated frames under randomised lighting and camera
poses (``executive train classifier``); its weights ship in ``executive/models/classifier.pt``
with the feature scaling, the class names, the feature set and a record of how it was made.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np
import torch
from torch import nn

from .perception import Detection

CLASSIFIER_PATH = Path(__file__).resolve().parent.parent / "models" / "classifier.pt"
HUE_BINS, SAT_BINS, VAL_BINS = 18, 4, 4
RATIO_BINS = 8
"""Bins of the floor-relative brightness histogram, over RATIO_RANGE."""
RATIO_RANGE = (0.0, 1.6)
RING_PX = (3, 10)
"""The floor ring around a detection: pixels between these distances (px) from its mask."""
MIN_RING_PX = 20
"""Fewer floor pixels than this around a detection: the frame's whole background stands in."""
FLOOR_CHROMA = 0.04
"""Ring pixels further than this from the frame's median chromaticity are not floor."""
FRAME_SAMPLE_PX = 8
"""The frame's median chromaticity is taken over every this-many-th pixel each way."""
HIDDEN = 64


class ModelFileError(Exception):
    """A model file is missing or unreadable; the message names the file."""


def read_model_file(path: Path, file_format: str, kind: str, make_with: str) -> dict:
    """Return the dictionary saved at ``path`` with ``"format": file_format``. Raises
    ModelFileError naming the file when it is missing (saying it is made ``make_with``, a
    command), unreadable, or not a ``kind`` model file."""
    path = Path(path)
    if not path.is_file():
        raise ModelFileError(f"{path}: no such {kind} model file (make it with `{make_with}`)")
    try:
        blob = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # torch raises many kinds for a damaged file
        raise ModelFileError(f"{path}: not a readable model file ({err})") from None
    if not isinstance(blob, dict) or blob.get("format") != file_format:
        raise ModelFileError(f"{path}: not a {kind} model file")
    return blob


# -- features --------------------------------------------------------------------------------


def _crop(detection: Detection, margin_px: int) -> tuple[slice, slice]:
    """Return the rows and columns of the detection's bounding box grown by ``margin_px``."""
    u0, v0, u1, v1 = detection.bbox_px
    h, w = detection.mask.shape
    return (slice(max(0, v0 - margin_px), min(h, v1 + margin_px)),
            slice(max(0, u0 - margin_px), min(w, u1 + margin_px)))


def _chromaticity(rgb: np.ndarray) -> np.ndarray:
    """Return each colour of ``rgb`` (..., 3) over the sum of its channels."""
    rgb = rgb.astype(np.float64)
    return rgb / np.maximum(rgb.sum(axis=-1, keepdims=True), 1.0)


def floor_colour(detection: Detection, rgb: np.ndarray) -> np.ndarray:
    """Return the median RGB (3,) of the floor ring around the detection's mask: the pixels
    RING_PX[0] to RING_PX[1] from it, not in it, whose chromaticity is within FLOOR_CHROMA of
    the frame's median one (most of a frame is floor; this leaves out a neighbour or the rest
    of an object cut in two). With fewer than MIN_RING_PX such pixels (an object filling the
    frame) the median of a sample of the frame's pixels outside the mask is returned."""
    lo, hi = RING_PX
    rows, cols = _crop(detection, hi + 1)
    mask = detection.mask[rows, cols].astype(np.uint8)
    outer = cv2.dilate(mask, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * hi + 1,) * 2))
    inner = cv2.dilate(mask, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * lo + 1,) * 2))
    ring = rgb[rows, cols][(outer > 0) & (inner == 0)]
    sample = rgb[::FRAME_SAMPLE_PX, ::FRAME_SAMPLE_PX][
        ~detection.mask[::FRAME_SAMPLE_PX, ::FRAME_SAMPLE_PX]]
    if len(sample) == 0:
        sample = rgb.reshape(-1, 3)
    reference = np.median(_chromaticity(sample), axis=0)
    floor = ring[np.linalg.norm(_chromaticity(ring) - reference, axis=1) < FLOOR_CHROMA]
    if len(floor) < MIN_RING_PX:
        floor = sample
    return np.median(floor, axis=0).astype(np.float64)


def _pixels(detection: Detection, rgb: np.ndarray) -> np.ndarray:
    """Return the (N, 3) RGB of the detection's pixels (read within its bounding box, or over
    the whole frame when the box does not hold the whole mask)."""
    rows, cols = _crop(detection, 1)
    inside = detection.mask[rows, cols]
    if np.count_nonzero(inside) < np.count_nonzero(detection.mask):
        return rgb[detection.mask]
    return rgb[rows, cols][inside]


def floor_balanced(detection: Detection, rgb: np.ndarray) -> np.ndarray:
    """Return the (N, 3) colours of the detection's pixels over the floor's colour around it
    (``floor_colour``), channel by channel: 1 is as bright as the floor. A gain or colour cast
    applied to the whole frame leaves them unchanged (up to rounding and saturation)."""
    floor = np.maximum(floor_colour(detection, rgb), 1.0)
    return _pixels(detection, rgb).astype(np.float64) / floor


def soft_histogram(values: np.ndarray, bins: int, value_range: tuple[float, float],
                   weights: np.ndarray | None = None, circular: bool = False) -> np.ndarray:
    """Return the (bins,) histogram of ``values`` over ``value_range`` in which each value
    shares its weight between the two nearest bin centres, linearly: a value moving a little
    moves the histogram a little (a hard histogram jumps when it crosses an edge). Values
    outside the range count in the end bins, or, ``circular``, wrap around."""
    lo, hi = value_range
    weights = np.ones(len(values)) if weights is None else np.asarray(weights, np.float64)
    t = (np.asarray(values, np.float64) - lo) / (hi - lo) * bins - 0.5
    if not circular:
        t = np.clip(t, 0, bins - 1)
    left = np.floor(t)
    share = t - left
    left = left.astype(np.int64)
    right = left + 1
    if circular:
        left, right = left % bins, right % bins
    else:
        right = np.minimum(right, bins - 1)
    return (np.bincount(left, weights * (1 - share), bins)
            + np.bincount(right, weights * share, bins))


def features(detection: Detection, rgb: np.ndarray) -> np.ndarray:
    """Return the appearance feature vector (FEATURES,) of a detection: histograms of hue,
    saturation and brightness of its floor-balanced colours (``floor_balanced``), their mean,
    chromaticity and brightness percentiles, the share of saturated pixels, its height and the
    extents of its footprint. Short of saturation, nothing in it depends on the frame's
    overall gain or colour cast (the share of saturated pixels says when that falls short)."""
    raw = _pixels(detection, rgb)
    ratio = raw / np.maximum(floor_colour(detection, rgb), 1.0)
    hsv = cv2.cvtColor(np.clip(ratio / RATIO_RANGE[1], 0, 1).astype(np.float32)[None],
                       cv2.COLOR_RGB2HSV)[0].astype(np.float64)
    hue, sat = hsv[:, 0] / 360.0, hsv[:, 1]
    value = ratio.max(axis=1)
    hue_hist = soft_histogram(hue, HUE_BINS, (0, 1), weights=sat + 1e-3, circular=True)
    mean = ratio.mean(axis=0)
    parts = [
        hue_hist / max(hue_hist.sum(), 1e-9),
        soft_histogram(sat, SAT_BINS, (0, 1)) / len(sat),
        soft_histogram(value, RATIO_BINS, RATIO_RANGE) / len(value),
        mean,
        mean / max(mean.sum(), 1e-6),
        np.percentile(value, (10, 50, 90)),
        [float(np.mean(raw.max(axis=1) >= 250))],
        np.array([detection.height_m, *_extents(detection.footprint)]) * 10.0,
    ]
    return np.concatenate(parts).astype(np.float32)


def features_v1(detection: Detection, rgb: np.ndarray) -> np.ndarray:
    """Return the first feature set (FEATURES_V1,): colour histograms over the detection's raw
    pixels, their mean colour, its height and the extents of its footprint. Kept so model
    files made with it still load and label; it does not hold under a change of lighting."""
    raw = _pixels(detection, rgb)
    hsv = cv2.cvtColor(raw[None], cv2.COLOR_RGB2HSV)[0].astype(np.float64)
    hue, sat, val = hsv[:, 0] / 180.0, hsv[:, 1] / 255.0, hsv[:, 2] / 255.0
    hue_hist = np.histogram(hue, HUE_BINS, (0, 1), weights=sat + 1e-3)[0]
    parts = [
        hue_hist / max(hue_hist.sum(), 1e-9),
        np.histogram(sat, SAT_BINS, (0, 1))[0] / len(sat),
        np.histogram(val, VAL_BINS, (0, 1))[0] / len(val),
        raw.mean(axis=0) / 255.0,
        np.array([detection.height_m, *_extents(detection.footprint)]) * 10.0,
    ]
    return np.concatenate(parts).astype(np.float32)


FEATURES_V1 = HUE_BINS + SAT_BINS + VAL_BINS + 3 + 4
FEATURES = HUE_BINS + SAT_BINS + RATIO_BINS + 3 + 3 + 3 + 1 + 4
FEATURE_SETS: dict[int, tuple[Callable[[Detection, np.ndarray], np.ndarray], int]] = {
    1: (features_v1, FEATURES_V1), 2: (features, FEATURES)}
"""Feature set version -> (feature function, length). Model files say which they use;
files without the field are version 1."""
FEATURE_VERSION = 2
"""The feature set new models are fitted on."""


def _extents(xy: np.ndarray) -> tuple[float, float, float]:
    """Return the footprint's length and width along its principal axes, and their ratio."""
    centred = xy - xy.mean(axis=0)
    axes = np.linalg.svd(centred, full_matrices=False)[2] if len(xy) > 2 else np.eye(2)
    spans = np.ptp(centred @ axes.T, axis=0) if len(xy) > 1 else np.zeros(2)
    return float(spans[0]), float(spans[1]), float(spans[1] / max(spans[0], 1e-6))


# -- the model -------------------------------------------------------------------------------


def build_network(classes: int, inputs: int = FEATURES, hidden: int = HIDDEN) -> nn.Module:
    """Return the classifier network: ``inputs`` features -> ``hidden`` -> ``classes``."""
    return nn.Sequential(nn.Linear(inputs, hidden), nn.ReLU(), nn.Linear(hidden, classes))


@dataclass
class AppearanceClassifier:
    """A fitted classifier: the network, the feature scaling, the class names, the feature set
    it reads (``FEATURE_SETS``) and a record of how it was made (``info``: the command that
    reproduces it, its data and held-out figures; empty for older files)."""

    network: nn.Module
    mean: np.ndarray
    scale: np.ndarray
    classes: tuple[str, ...]
    feature_version: int = FEATURE_VERSION
    info: dict = field(default_factory=dict)

    def features(self, detection: Detection, rgb: np.ndarray) -> np.ndarray:
        """Return the feature vector this model reads for a detection in frame ``rgb``."""
        return FEATURE_SETS[self.feature_version][0](detection, rgb)

    def predict(self, x: np.ndarray) -> tuple[list[str], np.ndarray]:
        """Return the class names and probabilities (N, C) of feature rows ``x`` (N, F)."""
        with torch.no_grad():
            logits = self.network(torch.from_numpy((x - self.mean) / self.scale).float())
            probs = torch.softmax(logits, dim=1).numpy()
        return [self.classes[i] for i in probs.argmax(axis=1)], probs

    def label(self, detection: Detection, rgb: np.ndarray) -> Detection:
        """Return the detection labelled with its most likely class, that probability and the
        probability of every class."""
        names, probs = self.predict(self.features(detection, rgb)[None])
        return detection.with_label(names[0], float(probs[0].max()),
                                    tuple(round(float(p), 6) for p in probs[0]))

    def save(self, path: Path) -> None:
        """Write the classifier, its feature set and its record to ``path``."""
        path.parent.mkdir(parents=True, exist_ok=True)
        torch.save({"state": self.network.state_dict(), "mean": self.mean.tolist(),
                    "scale": self.scale.tolist(), "classes": list(self.classes),
                    "features": self.feature_version, "info": self.info}, path)

    @classmethod
    def load(cls, path: Path = CLASSIFIER_PATH) -> AppearanceClassifier:
        """Return the classifier stored at ``path`` (files without a feature set or a record,
        as the first ones were, load as feature set 1 with an empty record).

        Raises ModelFileError naming the file when it is missing, corrupt, of another shape or
        of a feature set this code does not know.
        """
        try:
            blob = torch.load(path, map_location="cpu", weights_only=True)
            classes = tuple(blob["classes"])
            version = int(blob.get("features", 1))
            if version not in FEATURE_SETS:
                raise ValueError(f"feature set {version}; this code knows "
                                 f"{', '.join(map(str, FEATURE_SETS))}")
            inputs = FEATURE_SETS[version][1]
            hidden = int(blob["state"]["0.weight"].shape[0])
            network = build_network(len(classes), inputs, hidden)
            network.load_state_dict(blob["state"])
        except FileNotFoundError:
            raise ModelFileError(f"{path}: classifier model file not found; "
                                 "make it with 'executive train classifier'") from None
        except Exception as err:  # torch raises many kinds for a damaged file
            raise ModelFileError(f"{path}: not a classifier model file ({err})") from None
        network.eval()
        return cls(network, np.asarray(blob["mean"], np.float32),
                   np.asarray(blob["scale"], np.float32), classes, version,
                   dict(blob.get("info", {})))
