"""The grasp policies, each described once: its sampler, its network's weights, how its training
data is made, and its row of Dex-Net MM Fig. 6.

A name is resolved here, once, at the edge (a mission file, a command-line flag), and the
``PolicySpec`` is handed down: planners, the dataset generator, the trainer and the grasp
benchmark take the spec, never the string.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path

from .pca import PcaPlanner
from .planner import GraspPlanner
from .sampler import AntipodalSampler, DepthOffsetSampler, HeightOffsetSampler

MODELS = Path(__file__).resolve().parent.parent.parent / "models"
"""Where the committed network weights live."""


@dataclass(frozen=True)
class DataConfig:
    """How a policy's training data is made (Dex-Net MM Sect. IV-D and its baseline)."""

    policy: str
    elevation_deg: tuple[float, float]
    perturb_m: float
    views: int = 10
    grasps_per_view: int = 260
    distance_m: tuple[float, float] = (0.75, 1.25)
    objects: tuple[int, int] = (3, 10)
    perturbations: int = 10


@dataclass(frozen=True)
class PolicySpec:
    """One grasp policy: what samples its grasps, what scores them, how it is trained.

    ``sampler`` and ``data`` are None for a policy with nothing to learn (PCA), and for one
    that ``build`` makes from other parts (``human_guided``: Dex-Net MM re-ranked).
    """

    name: str
    description: str
    paper_fig6: Mapping[str, float]
    """Grasp success per shape-complexity level in the paper (L1, L2, L3)."""
    sampler: Callable[[], AntipodalSampler] | None = None
    data: DataConfig | None = None
    build: Callable[[int, Path | None], GraspPlanner] | None = None
    """Makes the planner from (seed, model path) when the policy is neither PCA nor a plain
    Dex-Net policy."""

    @property
    def learned(self) -> bool:
        """Return True when the policy scores grasps with a trained GQ-CNN."""
        return self.sampler is not None

    @property
    def model_path(self) -> Path:
        """Return where the policy's committed weights live (learned policies only)."""
        return MODELS / f"gqcnn_{self.name}.pt"

    def with_data(self, **changes: object) -> PolicySpec:
        """Return the spec with its training data changed (``views=2``, say)."""
        assert self.data is not None, f"policy {self.name} has no training data"
        return replace(self, data=replace(self.data, **changes))

    def planner(self, seed: int = 0, model: Path | None = None) -> GraspPlanner:
        """Return a planner of this policy; ``seed`` fixes a sampling planner's draws and
        ``model`` replaces the committed weights (for ``human_guided``: the preference model
        or label file). Raises ModelFileError when a learned policy's weights are missing or
        unreadable."""
        # Imported here: only a learned planner needs torch, and missions validate without it.
        from .dexnet import DexNetPlanner

        if self.build is not None:
            return self.build(seed, model)
        if self.sampler is None:
            return PcaPlanner()
        return DexNetPlanner(self.name, self.sampler(), model or self.model_path, seed=seed)


def _human_guided(seed: int, model: Path | None) -> GraspPlanner:
    """Return Dex-Net MM re-ranked by the preference model at ``model`` (a ``.pt`` model or a
    ``.jsonl`` label file; by default ``executive/models/preference_model.pt``, and Dex-Net
    MM's order when there is none there). Raises ModelFileError for weights that cannot be
    read, LabelFileError naming the line of a bad label."""
    from .human_guided import HumanGuidedPlanner, load_preference

    preference, why = load_preference(model)
    return HumanGuidedPlanner(POLICIES["dexnet_mm"].planner(seed), preference, why)


POLICIES: Mapping[str, PolicySpec] = {
    "dexnet_mm": PolicySpec(
        "dexnet_mm", "Dex-Net MM: world-frame height offset, 3 mm edges, tilted cameras and "
        "labels robust to 2.5 mm", {"L1": 1.0, "L2": 1.0, "L3": 0.857}, HeightOffsetSampler,
        DataConfig("dexnet_mm", (10.0, 15.0), 0.0025)),
    "dexnet4": PolicySpec(
        "dexnet4", "Dex-Net 4.0: camera-ray depth offset, 5 mm edges, a vertical camera and "
        "exact labels", {"L1": 0.54, "L2": 0.85, "L3": 0.686}, DepthOffsetSampler,
        DataConfig("dexnet4", (0.0, 0.0), 0.0)),
    "pca": PolicySpec(
        "pca", "the centroid baseline: jaws across the footprint's principal axis",
        {"L1": 0.875, "L2": 0.775, "L3": 0.486}),
    "human_guided": PolicySpec(
        "human_guided", "Dex-Net MM's candidates re-ranked by an operator's preference learned "
        "from a few labels (VAE latents, Gaussian processes)", {}, build=_human_guided),
}
LEARNED_POLICIES = tuple(name for name, spec in POLICIES.items() if spec.learned)


def policy_named(name: str) -> PolicySpec:
    """Return the policy called ``name``. Raises ValueError naming the known ones."""
    if name not in POLICIES:
        raise ValueError(f"unknown grasp policy '{name}'; expected one of {list(POLICIES)}")
    return POLICIES[name]
