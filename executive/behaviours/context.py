"""What every behaviour of a mission shares: the robot, the skills' models, the recovery
machine, the fault injector, the trial log and the stage time budgets."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..faults import FaultInjector
from ..recovery import RecoveryMachine
from ..skills.classify import AppearanceClassifier
from ..skills.grasping import GraspPlanner
from ..world.faults import WorldFaults
from ..world.interface import RobotInterface


@dataclass
class MissionContext:
    """Handed to every behaviour's ``setup(context=...)``."""

    robot: RobotInterface
    classifier: AppearanceClassifier
    planner: GraspPlanner
    controller: str
    recovery: RecoveryMachine
    injector: FaultInjector
    world_faults: WorldFaults
    bins: dict[str, tuple[float, float]]
    timeouts_s: dict[str, float]
    rng: np.random.Generator
    log: Callable[[dict], None] = lambda record: None
    stage_times: dict[str, list[float]] = field(default_factory=dict)
    set_deadline: Callable[[float | None], None] = lambda t: None
    busy_s: float = 0.0
    """Wall seconds spent inside stages and recoveries (the rest of a tick is the tree's)."""
