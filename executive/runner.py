"""Running a mission: the world from its file, the tree, the tick loop, and the records.

The runner is the one place that sees both sides: it builds the world (truth) and the robot's
interface, ticks the tree, and scores what happened against the truth for the report. Ground
truth it adds to the trial log goes under each record's ``truth`` key.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import py_trees

from .behaviours import keys
from .behaviours.context import MissionContext
from .behaviours.stage import Stage
from .behaviours.tree import build_root
from .fault_seam import FaultSeam
from .faults import FaultInjector, FaultSpec
from .mission import Mission
from .record.report import build_report
from .record.trial_log import TrialLog
from .recovery import RecoveryMachine
from .robot.site import bin_centres
from .skills.classify import CLASSIFIER_PATH, AppearanceClassifier
from .world.catalogue.objects import BENCHMARK, by_id
from .world.catalogue.scene import choose_machine_shop, lay_out, scatter
from .world.reality import load_reality
from .world.simulated_robot import SimulatedRobot
from .world.world import World

MAX_TICKS = 20_000


@dataclass
class RunOptions:
    """How to run a mission, beyond what its file says."""

    seed: int | None = None
    inject: tuple[FaultSpec, ...] = ()
    log_path: str | None = None
    rerun_path: str | None = None
    on_tick: Callable[[py_trees.trees.BehaviourTree], None] | None = None
    on_record: Callable[[dict], None] | None = None
    log_truth: bool = True
    """Whether the trial log carries the seed and each record's ``truth`` (for scoring). A log
    collected as "real" data carries neither: ``on_truth`` receives them instead."""
    on_truth: Callable[[dict], None] | None = None
    layout: tuple[tuple[str, float, float, float], ...] | None = None
    """Lay the scene out as given, (catalogue id, x, y, yaw of the longer side) per object,
    instead of drawing it from the mission: to rebuild a scene a robot observed."""
    on_scene: Callable[[object, Sequence[int]], None] | None = None
    """Called once the scene is laid out, with the world's truth view and the objects' bodies
    (for experiments that score against where things really were)."""


@dataclass
class MissionRun:
    """What a run left: the report, the log, and the tree for drawing."""

    report: dict
    log: TrialLog
    tree: py_trees.trees.BehaviourTree
    ticks: int = 0
    tick_overhead_ms: float = 0.0
    extra: dict = field(default_factory=dict)


def build_scene(world: World, mission: Mission, rng: np.random.Generator) -> list[int]:
    """Place the mission's objects on the workspace floor; return their bodies."""
    spec = mission.world
    if spec.ids:
        chosen = [by_id(i) for i in spec.ids]
    elif spec.objects == "machine_shop":
        chosen = choose_machine_shop(spec.per_class, rng)
    else:
        chosen = [o for o in BENCHMARK if o.level in spec.levels]
    return scatter(world, chosen, rng)


def run_mission(mission: Mission, options: RunOptions | None = None) -> MissionRun:
    """Run ``mission`` to its end; return the report, the trial log and the tree.

    Raises ModelFileError when the classifier or grasp model file cannot be read.
    """
    options = options or RunOptions()
    seed = mission.world.seed if options.seed is None else options.seed
    mission = replace(mission, faults=mission.faults + tuple(options.inject))
    classifier = AppearanceClassifier.load(Path(mission.classifier) if mission.classifier
                                           else CLASSIFIER_PATH)
    py_trees.blackboard.Blackboard.clear()
    world = World(seed=seed, reality=load_reality(mission.world.reality))
    rng = np.random.default_rng(seed)
    if options.layout is not None:
        bodies = lay_out(world, [(by_id(i), x, y, yaw) for i, x, y, yaw in options.layout])
    else:
        bodies = build_scene(world, mission, rng)
    if options.on_scene is not None:
        options.on_scene(world.truth, bodies)
    root = build_root()
    header = {"mission": mission.name, "objects": len(bodies), "policy": mission.policy.name,
              "controller": mission.controller.name, "stages": stage_names(root)}
    if options.log_truth:
        header["seed"] = seed
    log = TrialLog(options.log_path, header)
    recorder = None
    if options.rerun_path:
        from .record.rerun_log import RerunRecorder

        recorder = RerunRecorder(options.rerun_path, mission.name)
    try:
        return _tick_to_end(mission, world, root, bodies, seed, log, recorder, classifier,
                            options)
    finally:
        log.close()
        if recorder is not None:
            recorder.close()
        world.close()


def stage_names(root: py_trees.behaviour.Behaviour) -> list[str]:
    """Return the names of the stages in the tree under ``root``, in the order they run."""
    return list(dict.fromkeys(n.stage for n in root.iterate() if isinstance(n, Stage)))


def _tick_to_end(mission: Mission, world: World, root: py_trees.behaviour.Behaviour,
                 bodies: Sequence[int], seed: int, log: TrialLog, recorder,
                 classifier: AppearanceClassifier, options: RunOptions) -> MissionRun:
    robot = SimulatedRobot(world)
    tree = py_trees.trees.BehaviourTree(root)
    reader = tree.root.attach_blackboard_client("runner", namespace=keys.NAMESPACE)
    for key in (keys.TARGET, keys.CANDIDATE, keys.CANDIDATES, keys.SCENE):
        reader.register_key(key, access=py_trees.common.Access.READ)

    identities: dict[int, tuple[object, dict]] = {}
    truths: list[dict] = []

    def record(entry: dict) -> None:
        truth = _truth(world, bodies, reader, identities)
        if entry.get("type") == "stage":
            truths.append(truth)
        if options.log_truth:
            entry["truth"] = truth
        elif options.on_truth is not None:
            options.on_truth(truth)
        log.write(entry)
        if recorder is not None:
            recorder.stage(entry, world, robot, _stage_view(reader))
        if options.on_record is not None:
            options.on_record(entry)

    context = MissionContext(
        robot=robot, classifier=classifier, planner=mission.policy.planner(seed),
        controller=mission.controller,
        recovery=RecoveryMachine(dict(mission.recovery.table),
                                 mission.recovery.max_attempts_per_object,
                                 mission.recovery.max_failures),
        faults=FaultSeam(FaultInjector(mission.faults, seed + 7919), world.faults),
        bins=bin_centres(), timeouts_s=mission.timeouts_s, rng=np.random.default_rng(seed + 1),
        log=record, set_deadline=lambda t: setattr(world, "deadline_s", t))
    tree.setup(context=context)
    robot.move_joints({"arm_lift": 0.0})
    tick_wall = 0.0
    ticks = 0
    while root.status not in (py_trees.common.Status.SUCCESS, py_trees.common.Status.FAILURE):
        if ticks >= MAX_TICKS:
            raise RuntimeError(f"the tree did not finish in {MAX_TICKS} ticks")
        start = time.perf_counter()
        tree.tick()
        tick_wall += time.perf_counter() - start
        ticks += 1
        if recorder is not None:
            recorder.tree(tree, world.time_s)
        if options.on_tick is not None:
            options.on_tick(tree)
    world.restore_friction()
    world.settle(1.0)
    report = build_report(mission, seed, world, bodies, log, context, root.status.value,
                          truths)
    overhead_ms = 1e3 * max(tick_wall - context.busy_s, 0.0) / max(ticks, 1)
    report["tick_overhead_ms"] = overhead_ms
    report["ticks"] = ticks
    return MissionRun(report, log, tree, ticks, overhead_ms)


def _stage_view(reader):
    """Return what the blackboard holds for the recording (a ``rerun_log.StageView``)."""
    from .record.rerun_log import StageView

    def value(key: str):
        return reader.get(key) if reader.exists(key) else None

    return StageView(value(keys.SCENE), value(keys.TARGET), value(keys.CANDIDATE),
                     value(keys.CANDIDATES))


def _truth(world: World, bodies: Sequence[int], reader,
           identities: dict[int, tuple[object, dict]]) -> dict:
    """Return the ground truth to file beside a record: which object the target is.

    A target is matched to the nearest true object when it is first chosen, while the object
    still stands where it was seen; later records of the same target reuse that match.
    """
    target = reader.get(keys.TARGET) if reader.exists(keys.TARGET) else None
    if target is None:
        return {}
    # Keyed by id() but holding the target too: a freed target's id may be reused by a new one.
    known = identities.get(id(target))
    if known is None or known[0] is not target:
        truth = world.truth
        live = [b for b in bodies if b in truth.bodies()]
        nearest = min(live, key=lambda b: float(np.hypot(*(truth.object_position(b)[:2]
                                                           - target.centroid[:2]))))
        spec = truth.spec(nearest)
        identities[id(target)] = (target, {"object": spec.id, "class": spec.cls})
    return dict(identities[id(target)][1])
