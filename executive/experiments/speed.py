"""How fast the world runs: simulated seconds per wall second for a pick-and-place, and the
cost of one rendered frame."""

from __future__ import annotations

import time

import numpy as np

from ..skills.control import CONTROLLERS, GraspPose, carry_over, go_to, lift
from ..world.catalogue.objects import by_id
from ..world.reality import Reality
from ..world.simulated_robot import SimulatedRobot
from ..world.world import World

OBJECT_ID = "battery_box_1"


def pick_and_place(world: World) -> bool:
    """Grasp the first object in the scene, drop it in its bin, return home; return whether
    it ended in the right bin. The grasp pose comes from the truth: this times motion only."""
    truth = world.truth
    body = truth.bodies()[0]
    robot = SimulatedRobot(world)
    x, y, _ = truth.object_position(body)
    lo, hi = truth.object_aabb(body)
    robot.command_gripper(0.135)
    # Placed at yaw 0, the battery box is narrowest across y.
    grasp = GraspPose(x, y, max(0.5 * (hi[2] - lo[2]), 0.01), np.pi / 2)
    CONTROLLERS["cylinder"].reach(robot, grasp)
    robot.command_gripper(0.0)
    lift(robot, 0.3)
    target_bin = next(b for b in world.bins if b.cls == truth.spec(body).cls)
    carry_over(robot, np.asarray(target_bin.center_xy))
    robot.command_gripper(0.135)
    robot.wait(0.5)
    go_to(robot, np.zeros(3))
    return truth.bin_of(body) is target_bin


def speed(reality: Reality, seed: int = 0, frames: int = 10) -> dict:
    """Return the realtime factor of a pick-and-place and the median ms per rendered frame."""
    with World(seed=seed, reality=reality) as world:
        world.add_object(by_id(OBJECT_ID), 0.8, 0.1, 0.0)
        world.settle(0.5)
        sim0, wall0 = world.time_s, time.perf_counter()
        placed = pick_and_place(world)
        sim_s, wall_s = world.time_s - sim0, time.perf_counter() - wall0
        render_ms = []
        for _ in range(frames):
            t = time.perf_counter()
            world.capture()
            render_ms.append(1e3 * (time.perf_counter() - t))
    return {"realtime_factor": sim_s / wall_s, "sim_s": sim_s, "wall_s": wall_s,
            "placed_in_bin": placed, "render_ms": float(np.median(render_ms))}
