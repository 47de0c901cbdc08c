"""What every behaviour of a mission shares: the robot, the skills' models, the recovery
machine, the fault seam, the trial log and the stage time budgets."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..fault_seam import FaultSeam
from ..recovery import RecoveryMachine
from ..robot.contract import RobotInterface
from ..skills.classify import AppearanceClassifier
from ..skills.control import Controller
from ..skills.grasping import GraspPlanner
from ..skills.stages.home import release_and_retreat
from ..skills.tracking import TrackBook


@dataclass
class MissionContext:
    """Handed to every behaviour's ``setup(context=...)``."""

    def __post_init__(self) -> None:
        if not self.tracks.classes:
            self.tracks.classes = tuple(getattr(self.classifier, "classes", ()))
        if self.retreat is None:
            self.retreat = lambda back_off_m: release_and_retreat(self.robot, back_off_m)

    robot: RobotInterface
    classifier: AppearanceClassifier
    planner: GraspPlanner
    controller: Controller
    recovery: RecoveryMachine
    faults: FaultSeam
    bins: dict[str, tuple[float, float]]
    timeouts_s: dict[str, float]
    rng: np.random.Generator
    log: Callable[[dict], None] = lambda record: None
    stage_times: dict[str, list[float]] = field(default_factory=dict)
    set_deadline: Callable[[float | None], None] = lambda t: None
    retreat: Callable[[float], None] | None = None
    """Release, back off by the given distance and go home; by default the return stage's."""
    tracks: TrackBook = field(default_factory=TrackBook)
    """One track per object seen, kept across views and attempts."""
    busy_s: float = 0.0
    """Wall seconds spent inside stages and recoveries (the rest of a tick is the tree's)."""
