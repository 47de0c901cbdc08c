"""Which kind of tool a detected object is, told from its shape: what the object chooser reads.

The thesis's object selection reads a detector's class and its confidence (Mask R-CNN's). Here
the detector gives every preference tool the same bin class, ``tool``, so a small MLP on the
shape a survey view shows of an object (``selection.shape_features`` without the distance)
names its kind - scoop, ladle, spatula, brush or hammer - with a probability for each. It is
fitted on simulated survey views (``executive train tool-kinds``); the weights ship in
``executive/models/tool_kinds.pt`` with the feature scaling, the kinds and a record of how they
were made.

``describe`` turns a scene's objects into what ``ObjectChooser`` learns from: each object's kind
probabilities and its distance from the robot, and the recogniser's confidence in each (its
most likely kind's probability), the confidence that decides when to ask the operator again.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from torch import nn

from ..classify import read_model_file
from .selection import FEATURES, shape_features

TOOL_KINDS_PATH = Path(__file__).resolve().parent.parent.parent / "models" / "tool_kinds.pt"
FILE_FORMAT = "executive.tool_kinds/1"
SHAPE = len(FEATURES) - 1
"""The shape features the recogniser reads: every feature but the last, the distance."""
HIDDEN = 32


def build_network(kinds: int, hidden: int = HIDDEN) -> nn.Module:
    """Return the recogniser's network: SHAPE features -> ``hidden`` -> ``hidden`` -> kinds."""
    return nn.Sequential(nn.Linear(SHAPE, hidden), nn.ReLU(), nn.Linear(hidden, hidden),
                         nn.ReLU(), nn.Linear(hidden, kinds))


@dataclass
class ToolKinds:
    """A fitted recogniser: the network, the feature scaling, the kinds' names and a record of
    how it was made (``info``: the command that reproduces it, its data, held-out figures)."""

    network: nn.Module
    mean: np.ndarray
    scale: np.ndarray
    kinds: tuple[str, ...]
    info: dict = field(default_factory=dict)

    def probabilities(self, shape: np.ndarray) -> np.ndarray:
        """Return each kind's probability (N, len(kinds)) for shape feature rows ``shape``
        (N, SHAPE), or (N, len(FEATURES)) rows whose last column, the distance, is ignored."""
        x = np.asarray(shape, np.float32)[:, :SHAPE]
        with torch.no_grad():
            logits = self.network(torch.from_numpy((x - self.mean) / self.scale))
            return torch.softmax(logits, dim=1).numpy().astype(np.float64)

    def save(self, path: Path) -> None:
        """Write the recogniser and its record to ``path``."""
        path.parent.mkdir(parents=True, exist_ok=True)
        torch.save({"format": FILE_FORMAT, "state": self.network.state_dict(),
                    "mean": self.mean.tolist(), "scale": self.scale.tolist(),
                    "kinds": list(self.kinds), "info": self.info}, path)

    @classmethod
    def load(cls, path: Path = TOOL_KINDS_PATH) -> ToolKinds:
        """Return the recogniser stored at ``path``. Raises ModelFileError naming the file
        when it is missing, unreadable or not a recogniser of this shape."""
        blob = read_model_file(path, FILE_FORMAT, "tool-kind",
                               "executive train tool-kinds")
        kinds = tuple(blob["kinds"])
        network = build_network(len(kinds), int(blob["state"]["0.weight"].shape[0]))
        network.load_state_dict(blob["state"])
        network.eval()
        return cls(network, np.asarray(blob["mean"], np.float32),
                   np.asarray(blob["scale"], np.float32), kinds, dict(blob.get("info", {})))


@dataclass(frozen=True)
class Described:
    """A scene's objects as the chooser sees them: ``rows`` (K, kinds + 1), each object's kind
    probabilities and then its distance from the robot (m); ``confidence`` (K,), the
    recogniser's probability of each object's most likely kind; ``kinds``, their names."""

    rows: np.ndarray
    confidence: np.ndarray
    kinds: tuple[str, ...]


def describe(points: Sequence[np.ndarray], reference_xy: Sequence[float],
             recogniser: ToolKinds) -> Described:
    """Return the objects whose observed surface points are ``points`` (each (N, 3), world
    frame, floor at z = 0), seen by a robot at ``reference_xy``, as ``Described``. Raises
    ValueError for an object of fewer than 10 points."""
    features = np.array([shape_features(p, reference_xy) for p in points])
    probabilities = recogniser.probabilities(features)
    return Described(np.column_stack([probabilities, features[:, -1]]),
                     probabilities.max(axis=1), recogniser.kinds)
