"""How well the ray-cast labels agree with full pybullet grasp trials, on held-out heaps.

Each task drops a heap (seeds the training data never uses), samples Dex-Net MM grasps on a
tilted view, labels them with ``world.oracle.grasp_truth`` and then tries each one for real: the
heap is rebuilt in front of the HSR in a nominal world (no motion error, so the grasp is executed
where it was planned), the base stands the graspable cylinder over the grasp, and the robot
descends, closes, lifts 30 cm and holds 5 s, as in the grasp experiment. A part still held
that has turned in the jaws by more than ``PIVOT_RAD`` counts as a failure ("pivoted"): the
first turn of the base throws it out.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ..pool import map_tasks
from ..robot.camera import XTION
from ..robot.errors import MotionTimeout
from ..robot.hsr import MAX_THROW_M
from ..skills import control
from ..skills.control import GraspPose
from ..skills.failures import SkillFailure
from ..skills.grasping import GraspCandidate
from ..skills.grasping.depth_frame import DepthFrame, fill_holes, sampling_region
from ..skills.grasping.sampler import HeightOffsetSampler
from ..skills.stages.grasp import FLOOR_GRASP_TCP_M
from ..skills.stages.grasp import grasp as grasp_object
from ..skills.stages.verify import verify_lift
from ..world.oracle.grasp_truth import REASONS, judge, robust_quality
from ..world.oracle.heap import Heap, camera_pose, heap_objects
from ..world.reality import NOMINAL, load_reality, reality_path
from ..world.simulated_robot import SimulatedRobot
from ..world.world import World

HEAP_OFFSET_XY = np.array([0.8, 0.0])
"""Where the heap is rebuilt, in front of the robot at home."""
HELD_OUT_SEED = 900_000
PIVOT_RAD = 0.5
"""How far a held part may turn in the jaws over the lift and hold (the open-end wrench gripped
on its prongs' corners turns 1 rad and falls at the first base turn)."""


@dataclass(frozen=True)
class AgreementTask:
    """One held-out heap and how many of its grasps to try."""

    seed: int
    grasps: int


def physical_trial(heap: Heap, grasp: GraspPose, seed: int) -> str:
    """Return "success" when the HSR lifts and holds an object with ``grasp`` (heap frame),
    else the failure kind the executive detects."""
    with World(seed=seed, reality=NOMINAL) as world:
        bodies = {}
        for spec, position, orientation in heap.poses():
            body = world.add_object(spec, 0.0, 0.0, 0.0, z=1.0 + 0.3 * len(bodies))
            world.set_object_pose(body, (position[0] + HEAP_OFFSET_XY[0],
                                         position[1] + HEAP_OFFSET_XY[1], position[2]),
                                  orientation)
            bodies[body] = spec
        robot = SimulatedRobot(world)
        target = GraspPose(grasp.x + HEAP_OFFSET_XY[0], grasp.y + HEAP_OFFSET_XY[1], grasp.z,
                           grasp.theta)
        axis = control.cylinder_axis_in_base(robot)
        world.teleport_base((target.x - axis[0], target.y - axis[1], 0.0))
        robot.move_joints({**control.CYLINDER_POSTURE, "arm_lift": 0.5,
                           "wrist_roll": control.jaw_roll(target.theta, 0.0)})
        try:
            held = grasp_object(robot, GraspCandidate(target, MAX_THROW_M, 1.0, "trial"))
            closed = {b: _in_hand(world, b) for b in bodies}
            verify_lift(robot, held)
        except SkillFailure as failure:
            return failure.kind
        except MotionTimeout:
            return "control.timeout"
        held_parts = [b for b in world.truth.held_objects() if b in bodies]
        if not held_parts:
            return "not_held"
        turned = max(Rotation.from_matrix(closed[b].T @ _in_hand(world, b)).magnitude()
                     for b in held_parts)
        return "pivoted" if turned > PIVOT_RAD else "success"


def _in_hand(world: World, body: int) -> np.ndarray:
    """Return a body's true rotation in the grasp point's frame (3 x 3)."""
    return world.truth.tcp_transform()[:3, :3].T @ world.truth.object_rotation(body)



def heap_agreement(task: AgreementTask) -> list[dict]:
    """Return, for up to ``grasps`` grasps of one heap, the ray-cast verdict, the robust label
    and the physical trial's outcome."""
    rng = np.random.default_rng(task.seed)
    reality = load_reality(reality_path("hsr"))
    reality.reset(task.seed)
    rows = []
    with Heap(heap_objects(int(rng.integers(3, 7)), rng), rng) as heap:
        com = {b: heap.position(b) for b in heap.bodies}
        mass = {b: heap.mass(b) for b in heap.bodies}
        T = camera_pose(rng, (10.0, 15.0), (0.75, 1.25))
        depth, on_object = heap.view(T, reality)
        frame = DepthFrame(fill_holes(depth), XTION, T)
        grasps = HeightOffsetSampler().sample(frame, task.grasps, rng, sampling_region(on_object))
        if not grasps:
            return rows
        array = np.array([[g.x, g.y, g.z, g.theta] for g in grasps])
        verdict = judge(heap, array, com, mass, floor_grasp_tcp_m=FLOOR_GRASP_TCP_M)
        robust = robust_quality(heap, array, com, mass, rng, 0.0025,
                                floor_grasp_tcp_m=FLOOR_GRASP_TCP_M)
        for n, g in enumerate(grasps):
            rows.append({"seed": task.seed, "grasp": [g.x, g.y, g.z, g.theta],
                         "ray_cast": REASONS[int(verdict.reason[n])],
                         "robust": float(robust[n]),
                         "physical": physical_trial(heap, g, task.seed * 100 + n)})
    return rows


def label_agreement(heaps: int = 12, grasps_per_heap: int = 8, workers: int = 1) -> dict:
    """Return the agreement of the ray-cast verdict (and of the robust label at 0.5) with
    physical trials, the confusion counts and every row."""
    tasks = [AgreementTask(HELD_OUT_SEED + n, grasps_per_heap) for n in range(heaps)]
    rows = [r for rs in map_tasks(heap_agreement, tasks, workers, progress="heaps")
            for r in rs]
    physical = np.array([r["physical"] == "success" for r in rows])
    ray_ok = np.array([r["ray_cast"] == "ok" for r in rows])
    robust_ok = np.array([r["robust"] >= 0.5 for r in rows])
    confusion = Counter((r["ray_cast"], r["physical"]) for r in rows)
    return {"grasps": len(rows), "physical_success": float(physical.mean()) if rows else 0.0,
            "agreement": float(np.mean(physical == ray_ok)) if rows else 0.0,
            "robust_agreement": float(np.mean(physical == robust_ok)) if rows else 0.0,
            "true_positive": int(np.sum(physical & ray_ok)),
            "false_positive": int(np.sum(~physical & ray_ok)),
            "false_negative": int(np.sum(physical & ~ray_ok)),
            "true_negative": int(np.sum(~physical & ~ray_ok)),
            "confusion": {f"{a} -> {b}": n for (a, b), n in sorted(confusion.items())},
            "rows": rows}
