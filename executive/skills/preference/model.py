"""A saved preference model: the crop VAE, the operator's labelled grasps as latents, and the
Gaussian processes fitted on them.

``PreferenceModel.from_labels`` reads a label file (``labels.read_labels``), crops each
labelled grasp out of its frame, encodes the crops and fits what the labels allow: the
good/bad classifier when a label says good or bad, the score regression with two scores or
more, the correction regression with two corrections or more. ``save`` writes the VAE's weights
and the labelled latents to one file (``executive.preference_model/1``); ``load`` refits the
GPs from them (well under a second).

A grasp's preference is the mean of what is known of it: the probability that it is good and
its predicted score. ``rank`` orders grasps by it, best first.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from ..classify import ModelFileError, read_model_file
from .crops import crop_width_px, grasp_crop
from .gp import CorrectionGP, GoodBadGP, ScoreGP, corrected_grasp, nearest_candidate
from .labels import LabelFrame, read_frame, read_labels
from .vae import CropVAE, TrainedVAE

FORMAT = "executive.preference_model/1"
PREFERENCE_PATH = Path(__file__).resolve().parent.parent.parent / "models" / \
    "preference_model.pt"
"""Where ``executive train preference --labels FILE`` writes the model by default, and where the
``human_guided`` policy looks for it (not shipped: without it the policy keeps Dex-Net MM's
order)."""
MIN_REGRESSION_LABELS = 2


def to_grasp_frame(correction_px: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Return image-frame corrections (N, 3 as du, dv, dtheta) in each grasp's own frame
    (along its jaw axis at ``angle`` (N,), across it, dtheta): the frame the crop is cut in."""
    c = np.atleast_2d(np.asarray(correction_px, np.float64))
    cos, sin = np.cos(angle), np.sin(angle)
    return np.column_stack([cos * c[:, 0] + sin * c[:, 1], -sin * c[:, 0] + cos * c[:, 1],
                            c[:, 2]])


@dataclass(frozen=True)
class LabelledLatents:
    """The labelled grasps as the VAE sees them: ``latents`` (N, D) raw latent means; ``good``
    (N,) 1, 0 or NaN (not given); ``score`` (N,) or NaN; ``correction`` (N, 3) in the grasp's
    frame (``to_grasp_frame``) or NaN."""

    latents: np.ndarray
    good: np.ndarray
    score: np.ndarray
    correction: np.ndarray

    def __len__(self) -> int:
        return len(self.latents)

    @classmethod
    def empty(cls, dims: int) -> LabelledLatents:
        """Return a set with no label."""
        return cls(np.zeros((0, dims)), np.zeros(0), np.zeros(0), np.zeros((0, 3)))


class PreferenceModel:
    """The VAE and GPs fitted on an operator's labels (any of them may be missing)."""

    def __init__(self, vae: TrainedVAE, labelled: LabelledLatents, kernel: str = "rbf",
                 source: str = "") -> None:
        """Fit the GPs the labels allow. Raises ValueError when the labels' arrays disagree
        in length or with the VAE's latent size."""
        n, dims = labelled.latents.shape if labelled.latents.ndim == 2 else (-1, -1)
        if dims != vae.latent_dim or any(len(a) != n for a in (
                labelled.good, labelled.score, labelled.correction)):
            raise ValueError("labelled latents do not match each other or the VAE")
        self.vae, self.labelled, self.kernel, self.source = vae, labelled, kernel, source
        x = vae.standardise(labelled.latents)
        known = ~np.isnan(labelled.good)
        self.classifier = (GoodBadGP(kernel).fit(x[known], labelled.good[known] > 0.5)
                           if known.any() else None)
        known = ~np.isnan(labelled.score)
        self.score_gp = (ScoreGP(kernel).fit(x[known], labelled.score[known])
                         if known.sum() >= MIN_REGRESSION_LABELS else None)
        known = ~np.isnan(labelled.correction).any(axis=1)
        self.correction_gp = (CorrectionGP(kernel).fit(x[known], labelled.correction[known])
                              if known.sum() >= MIN_REGRESSION_LABELS else None)

    @property
    def fitted(self) -> bool:
        """Return True when any label was given (the model can rank grasps)."""
        return self.classifier is not None or self.score_gp is not None

    def preference(self, crops: np.ndarray) -> np.ndarray:
        """Return each crop's preference (N,) in [0, 1]: the mean of its probability of being
        good and its predicted score, as far as the labels allow. Raises RuntimeError when the
        model has no label."""
        if not self.fitted:
            raise RuntimeError("the preference model has no label to rank grasps by")
        x = self.vae.standardise(self.vae.encode(crops))
        parts = []
        if self.classifier is not None:
            parts.append(self.classifier.prob_good(x))
        if self.score_gp is not None:
            parts.append(self.score_gp.predict(x))
        return np.mean(parts, axis=0)

    def rank(self, crops: np.ndarray) -> np.ndarray:
        """Return the indices of ``crops`` by preference, best first (a stable order: ties keep
        the planner's own order)."""
        return np.argsort(-self.preference(crops), kind="stable")

    def corrected_choice(self, crops: np.ndarray, grasps_px: np.ndarray) -> int:
        """Return the index of the candidate nearest the best-ranked grasp moved by its
        predicted correction: ``grasps_px`` (N, 3 as u, v, angle). Without a correction
        regression the best-ranked grasp's index."""
        best = int(self.rank(crops)[0])
        if self.correction_gp is None:
            return best
        z = self.vae.standardise(self.vae.encode(crops[best:best + 1]))
        target = corrected_grasp(np.asarray(grasps_px)[best], self.correction_gp.predict(z))
        return nearest_candidate(target[0], grasps_px)

    # -- files ------------------------------------------------------------------------------

    @classmethod
    def from_labels(cls, label_file: Path, vae: TrainedVAE, kernel: str = "rbf"
                    ) -> PreferenceModel:
        """Return the model of the labels in ``label_file``, each grasp cropped out of the
        frame its line names (0.20 m of floor across, as the VAE's training crops). Raises
        LabelFileError naming the file and line of every bad label, and FrameFileError for a
        frame that cannot be read."""
        label_file = Path(label_file)
        labels = read_labels(label_file)
        frames: dict[Path, LabelFrame] = {}
        crops, good, score, correction = [], [], [], []
        for label in labels:
            path = label.frame_path(label_file)
            if path not in frames:
                frames[path] = read_frame(path)
            frame = frames[path]
            g = label.grasp
            # A label's width_px is the jaws' span; the crop spans CROP_WIDTH_M of floor, as
            # the VAE's training crops do.
            crops.append(grasp_crop(frame.rgb, frame.depth, (g.u, g.v), g.angle,
                                    crop_width_px(frame.intrinsics[0], g.depth)))
            good.append(np.nan if label.label is None else float(label.label == "good"))
            score.append(np.nan if label.score is None else label.score)
            c = label.correction
            correction.append(np.full(3, np.nan) if c is None else to_grasp_frame(
                np.array([c.du, c.dv, c.dtheta]), np.array([g.angle]))[0])
        if not labels:
            return cls(vae, LabelledLatents.empty(vae.latent_dim), kernel, str(label_file))
        latents = vae.encode(np.stack(crops))
        return cls(vae, LabelledLatents(latents, np.array(good), np.array(score),
                                        np.array(correction)), kernel, str(label_file))

    def save(self, path: Path) -> None:
        """Write the VAE's weights, its latent spread and the labelled latents to ``path``."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        lab = self.labelled
        torch.save({"format": FORMAT, "kernel": self.kernel, "source": self.source,
                    "vae": {"latent_dim": self.vae.latent_dim,
                            "state": self.vae.network.state_dict(), "info": self.vae.info,
                            "latent_mean": _tensor(self.vae.latent_mean),
                            "latent_std": _tensor(self.vae.latent_std)},
                    "labelled": {k: torch.from_numpy(np.asarray(getattr(lab, k), np.float64))
                                 for k in ("latents", "good", "score", "correction")}}, path)

    @classmethod
    def load(cls, path: Path = PREFERENCE_PATH) -> PreferenceModel:
        """Read a model written by ``save`` and refit its GPs. Raises ModelFileError naming the
        file when it is missing, unreadable or not a preference model."""
        path = Path(path)
        blob = read_model_file(path, FORMAT, "preference",
                               "executive train preference --labels FILE")
        try:
            v = blob["vae"]
            network = CropVAE(int(v["latent_dim"]))
            network.load_state_dict(v["state"])
            network.eval()
            vae = TrainedVAE(network, dict(v["info"]), _array(v["latent_mean"]),
                             _array(v["latent_std"]))
            lab = LabelledLatents(*(blob["labelled"][k].numpy() for k in (
                "latents", "good", "score", "correction")))
            return cls(vae, lab, str(blob.get("kernel", "rbf")), str(blob.get("source", "")))
        except Exception as err:  # the state dict and the arrays raise many kinds
            raise ModelFileError(f"{path}: not a readable preference model ({err})") from None


def _tensor(a: np.ndarray | None) -> torch.Tensor | None:
    return None if a is None else torch.from_numpy(np.asarray(a, np.float64))


def _array(t: torch.Tensor | None) -> np.ndarray | None:
    return None if t is None else t.numpy()
