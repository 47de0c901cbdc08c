"""The ``human_guided`` policy: Dex-Net MM's candidates re-ranked by an operator's learned
preference.

Dex-Net MM plans as usual; each of its candidates is cut out of the frame as a 4 x 100 x 100
RGB-D crop (``preference.crops``, 0.20 m of floor across at the grasp's depth), encoded by the
preference VAE and scored by the GPs fitted on the operator's labels (``preference.model``):
candidates are returned by preference, best first, each carrying its preference as its quality.

Where the preference comes from: ``executive train preference --labels FILE`` fits a preference
model on a label file and writes it to ``executive/models/preference_model.pt`` (or ``--out``);
``PolicySpec.planner(model=PATH)`` takes another one, a saved model (``.pt``) or a label file
(``.jsonl``, fitted on the spot with the committed VAE). With no model at the default path, or
a model without labels, the policy keeps Dex-Net MM's own order (``fallback`` says why).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ...robot.observation import Observation
from ..control import GraspPose
from ..perception import Detection
from ..preference.crops import crop_width_px, grasp_crops
from ..preference.model import PREFERENCE_PATH, PreferenceModel
from ..preference.vae import VAE_PATH, TrainedVAE
from .depth_frame import DepthFrame, fill_holes, image_grasps
from .planner import GraspCandidate, GraspPlanner

NAME = "human_guided"


def load_preference(path: Path | None, vae_path: Path = VAE_PATH
                    ) -> tuple[PreferenceModel | None, str]:
    """Return the preference model at ``path`` (a saved ``.pt`` model or a ``.jsonl`` label
    file fitted with the VAE at ``vae_path``) and why it is None when it is: None with the
    reason when ``path`` is None and nothing is at the default PREFERENCE_PATH, or the model
    has no label. Raises ModelFileError for a model file (or VAE) that cannot be read, or a
    given path that does not exist; LabelFileError naming the line of a bad label."""
    if path is None:
        if not PREFERENCE_PATH.is_file():
            return None, (f"no preference model at {PREFERENCE_PATH}: Dex-Net MM's order "
                          "(make one with `executive train preference --labels FILE`)")
        path = PREFERENCE_PATH
    path = Path(path)
    if path.suffix == ".jsonl":
        model = PreferenceModel.from_labels(path, TrainedVAE.load(vae_path))
    else:
        model = PreferenceModel.load(path)
    if not model.fitted:
        return None, f"{path}: no label to learn from: Dex-Net MM's order"
    return model, ""


class HumanGuidedPlanner:
    """A planner that re-ranks another planner's candidates (Dex-Net MM's) by preference."""

    def __init__(self, base: GraspPlanner, preference: PreferenceModel | None,
                 fallback: str = "") -> None:
        """Re-rank ``base``'s candidates by ``preference``; with None keep ``base``'s order
        (``fallback`` saying why)."""
        self.name = NAME
        self.base = base
        self.preference = preference
        self.fallback = fallback if preference is None else ""

    def rerank(self, candidates: list[GraspCandidate], obs: Observation) -> list[GraspCandidate]:
        """Return ``candidates`` by preference, best first, each with its preference as its
        quality; unchanged in Dex-Net MM's order without a preference model."""
        if self.preference is None or not candidates:
            return candidates
        frame = DepthFrame(fill_holes(obs.depth_m), obs.intrinsics, obs.T_world_camera)
        image = image_grasps(frame, [c.pose for c in candidates])
        widths = [crop_width_px(obs.intrinsics.fx, float(d)) for d in image[:, 3]]
        crops = grasp_crops(obs.rgb, frame.depth_m, image[:, :3], widths)
        value = self.preference.preference(crops)
        order = np.argsort(-value, kind="stable")
        return [GraspCandidate(candidates[i].pose, candidates[i].width_m, float(value[i]),
                               self.name) for i in order]

    def plan(self, detection: Detection, obs: Observation,
             exclude: Sequence[GraspPose] = ()) -> list[GraspCandidate]:
        """Return Dex-Net MM's grasps on a detected object by preference, best first. Raises
        NoGrasp when Dex-Net MM has none."""
        return self.rerank(self.base.plan(detection, obs, exclude), obs)
