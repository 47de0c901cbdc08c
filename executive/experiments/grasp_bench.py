"""Dex-Net MM Fig. 6: grasp success per policy on the 25 benchmark objects, by level.

The protocol of Sect. V-A: each object alone in front of the robot, the camera pointed at it,
a grasp planned, the graspable-cylinder controller executing it (the base brings the cylinder
over the grasp, the robot looks again from close and re-plans, then only the lift and the wrist
move); success is the object lifted 30 cm and held 5 s. Motion error and depth noise come from
the reality (``hsr`` by default). Every policy meets the same objects at the same places with
the same seeds, so the policies differ in their grasps alone.
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..pool import map_tasks
from ..robot.errors import MotionTimeout
from ..robot.observation import Observation
from ..skills.classify import AppearanceClassifier
from ..skills.control import GraspPose
from ..skills.failures import SkillFailure
from ..skills.grasping import POLICIES, GraspCandidate, GraspPlanner, PolicySpec
from ..skills.perception import Detection, largest_span
from ..skills.stages.align import align
from ..skills.stages.choose import choose_nearest
from ..skills.stages.grasp import grasp as grasp_object
from ..skills.stages.grasp import grip_force_for
from ..skills.stages.perceive import look
from ..skills.stages.plan import plan
from ..skills.stages.verify import verify_lift
from ..world.catalogue.objects import BENCHMARK
from ..world.reality import load_reality, reality_path
from ..world.simulated_robot import SimulatedRobot
from ..world.world import World

PLACE_X_M = (0.60, 0.75)
PLACE_Y_M = (-0.12, 0.12)


@dataclass(frozen=True)
class GraspTrial:
    """One attempt: which policy, which benchmark object, which attempt, the reality."""

    policy: PolicySpec
    object_index: int
    attempt: int
    seed: int
    reality: tuple[str, ...]
    """The reality's files or packaged names, in order: the whole reality."""


class TimedPlanner:
    """A planner that records how long each of its plans takes."""

    def __init__(self, planner: GraspPlanner) -> None:
        self.planner = planner
        self.name = planner.name
        self.times_ms: list[float] = []

    def plan(self, detection: Detection, obs: Observation,
             exclude: Sequence[GraspPose] = ()) -> list[GraspCandidate]:
        """Return the wrapped planner's grasps, timing the call."""
        start = time.perf_counter()
        try:
            return self.planner.plan(detection, obs, exclude)
        finally:
            self.times_ms.append((time.perf_counter() - start) * 1e3)


def placement(rng: np.random.Generator) -> tuple[float, float, float]:
    """Return where a trial sets its object down: (x, y, yaw) drawn from ``rng``."""
    return (float(rng.uniform(*PLACE_X_M)), float(rng.uniform(*PLACE_Y_M)),
            float(rng.uniform(-np.pi, np.pi)))


def trial_seed(base: int, object_index: int, attempt: int) -> int:
    """Return the seed of one object's attempt: the same for every policy."""
    return base * 10_000 + object_index * 10 + attempt


def run_trial(trial: GraspTrial) -> dict:
    """Run one attempt; return its outcome, the planning times and what the grasp was."""
    spec = BENCHMARK[trial.object_index]
    rng = np.random.default_rng(trial.seed)
    reality = load_reality([reality_path(r) for r in trial.reality])
    outcome: dict = {"policy": trial.policy.name, "object": spec.id, "level": spec.level,
                     "attempt": trial.attempt, "seed": trial.seed}
    planner = TimedPlanner(trial.policy.planner(seed=trial.seed))
    classifier = AppearanceClassifier.load()
    with World(seed=trial.seed, reality=reality) as world:
        outcome["place"] = list(placement(rng))
        body = world.add_object(spec, *outcome["place"])
        world.settle(0.5)
        lo, hi = world.truth.object_aabb(body)
        robot = SimulatedRobot(world)
        grasp: GraspCandidate | None = None
        try:
            scene = look(robot, classifier, rng)
            target = choose_nearest(scene, robot)
            first = plan(planner, target, scene.observation)
            grasp, _ = align(robot, first, target, planner, classifier, rng,
                                  check_class=False)
            held = grasp_object(robot, grasp, target.height_m,
                                grip_force_n=grip_force_for(largest_span(target)))
            verify_lift(robot, held)
            outcome["result"] = "success" if body in world.truth.held_objects() else "not_held"
        except SkillFailure as failure:
            outcome["result"] = failure.kind
        except MotionTimeout:
            outcome["result"] = "control.timeout"
        if grasp is not None:
            outcome["grasp"] = grasp.as_dict()
            outcome["grasp_above_top_m"] = float(grasp.pose.z - hi[2])
            outcome["tips_above_floor_m"] = float(grasp.pose.z - 0.005 - lo[2])
    outcome["plan_ms"] = planner.times_ms
    return outcome


def grasp_bench(policies: Sequence[PolicySpec], attempts: int = 5, seed: int = 0,
                workers: int = 1, reality: Sequence[str] = ("hsr",),
                objects: list[int] | None = None) -> dict:
    """Return per policy the success rate by level and overall, planning times and the
    failures by kind, with the paper's Fig. 6 beside."""
    indices = list(range(len(BENCHMARK))) if objects is None else objects
    trials = [GraspTrial(policy, i, a, trial_seed(seed, i, a), tuple(reality))
              for i in indices for a in range(attempts) for policy in policies]
    results = map_tasks(run_trial, trials, workers, progress="grasp trials")
    summary = {"attempts": attempts, "seed": seed, "reality": "+".join(reality), "policies": {},
               "paper_fig6": {p.name: dict(p.paper_fig6) for p in POLICIES.values()},
               "trials": results}
    for policy in policies:
        mine = [r for r in results if r["policy"] == policy.name]
        rates = {}
        for level in (1, 2, 3):
            at_level = [r for r in mine if r["level"] == level]
            if at_level:
                rates[f"L{level}"] = float(np.mean([r["result"] == "success" for r in at_level]))
        times = [t for r in mine for t in r["plan_ms"]]
        failures = Counter(r["result"] for r in mine if r["result"] != "success")
        per_object = Counter(r["object"] for r in mine if r["result"] == "success")
        failed = {}
        for r in mine:
            if r["result"] != "success":
                failed.setdefault(r["object"], Counter())[r["result"]] += 1
        below_top = [-1e3 * r["grasp_above_top_m"] for r in mine if "grasp" in r]
        summary["policies"][policy.name] = {
            **rates, "overall": float(np.mean([r["result"] == "success" for r in mine])),
            "grasp_below_top_mm_p50": float(np.median(below_top)) if below_top else None,
            "plan_ms_p50": float(np.percentile(times, 50)) if times else None,
            "plan_ms_p95": float(np.percentile(times, 95)) if times else None,
            "failures": dict(failures),
            "successes_per_object": {r["object"]: per_object.get(r["object"], 0)
                                     for r in mine},
            "failures_per_object": {o: dict(kinds) for o, kinds in failed.items()},
        }
    return summary
