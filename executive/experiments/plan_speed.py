"""How long a grasp plan takes on the close-up frames the grasp experiment plans on, timed
alone in one process (the bench's own figures share the cores with its other trials).

Each benchmark object is placed as the grasp experiment's first attempt places it; the robot
looks, plans, stands the graspable cylinder over the grasp and looks again from close, as in a
trial of Dex-Net MM. That close-up frame and detection are kept, and every policy plans on them
``repeats`` times; the first plan of each policy (which warms caches) is not counted.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Sequence

import numpy as np

from ..robot.observation import Observation
from ..skills.classify import AppearanceClassifier
from ..skills.control import GraspPose
from ..skills.grasping import GraspCandidate, GraspPlanner, PolicySpec
from ..skills.perception import Detection
from ..skills.stages.align import align
from ..skills.stages.choose import choose_nearest
from ..skills.stages.perceive import look
from ..skills.stages.plan import plan
from ..world.catalogue.objects import BENCHMARK
from ..world.reality import load_reality, reality_path
from ..world.simulated_robot import SimulatedRobot
from ..world.world import World
from .grasp_bench import placement, trial_seed


class KeepingPlanner:
    """A planner that keeps what it was last asked to plan on."""

    def __init__(self, planner: GraspPlanner) -> None:
        self.planner = planner
        self.name = planner.name
        self.last: tuple[Detection, Observation] | None = None

    def plan(self, detection: Detection, obs: Observation,
             exclude: Sequence[GraspPose] = ()) -> list[GraspCandidate]:
        """Return the wrapped planner's grasps, keeping the detection and frame."""
        self.last = (detection, obs)
        return self.planner.plan(detection, obs, exclude)


def close_up(index: int, seed: int, reality: Sequence[str]) -> tuple[Detection, Observation]:
    """Return the close-up detection and frame of benchmark object ``index`` as the grasp
    experiment's first attempt of Dex-Net MM sees it. Raises SkillFailure when the object is
    not found or the close view fails."""
    from ..skills.grasping import POLICIES

    trial = trial_seed(seed, index, 0)
    rng = np.random.default_rng(trial)
    keeper = KeepingPlanner(POLICIES["dexnet_mm"].planner(seed=trial))
    with World(seed=trial, reality=load_reality([reality_path(r) for r in reality])) as world:
        world.add_object(BENCHMARK[index], *placement(rng))
        world.settle(0.5)
        robot = SimulatedRobot(world)
        classifier = AppearanceClassifier.load()
        scene = look(robot, classifier, rng)
        target = choose_nearest(scene, robot)
        first = plan(keeper, target, scene.observation)
        align(robot, first, target, keeper, classifier, rng, check_class=False)
    assert keeper.last is not None
    return keeper.last


def plan_speed(policies: Sequence[PolicySpec], objects: Sequence[int], repeats: int = 3,
               seed: int = 0, reality: Sequence[str] = ("hsr",)) -> dict:
    """Return per policy the p50 and p95 planning time in ms over ``repeats`` plans on each
    object's close-up frame, and the frames that could not be made."""
    from ..skills.failures import SkillFailure

    frames, skipped = [], []
    for index in objects:
        try:
            frames.append(close_up(index, seed, reality))
        except SkillFailure as failure:
            skipped.append({"object": BENCHMARK[index].id, "why": failure.kind})
    out: dict = {"frames": len(frames), "repeats": repeats, "skipped": skipped, "policies": {}}
    for policy in policies:
        planner = policy.planner(seed=seed)
        times = []
        for detection, obs in frames:
            _timed(planner, detection, obs)  # warm
            times += [_timed(planner, detection, obs) for _ in range(repeats)]
        out["policies"][policy.name] = {
            "plan_ms_p50": float(np.percentile(times, 50)) if times else None,
            "plan_ms_p95": float(np.percentile(times, 95)) if times else None}
    return out


def _timed(planner: GraspPlanner, detection: Detection, obs: Observation) -> float:
    """Return how long one plan took, in ms (a plan that finds nothing counts too)."""
    from ..skills.grasping import NoGrasp

    start = time.perf_counter()
    with contextlib.suppress(NoGrasp):
        planner.plan(detection, obs)
    return (time.perf_counter() - start) * 1e3
