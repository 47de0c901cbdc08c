"""Dex-Net MM Table I: end-effector error of each controller over a grid of target poses.

Each trial starts the robot at home, puts a small red marker on the floor at the target, asks
the controller to bring the grasp point over it, and measures where the grasp point really is.
The cylinder controller finds the marker again in the camera after its coarse base move, as
the paper's robot re-perceives its target object.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import cv2
import numpy as np

from ..geometry import apply
from ..pool import map_tasks
from ..robot.camera import deproject
from ..robot.site import workspace_bounds
from ..skills.control import CONTROLLERS, READY, Controller, GraspPose
from ..world.reality import Reality
from ..world.simulated_robot import SimulatedRobot
from ..world.world import World

MARKER_RADIUS_M = 0.015
TARGET_Z_M = 0.03


@dataclass(frozen=True)
class Trial:
    """One reach: which controller, which target, which seed and reality."""

    controller: Controller
    target: GraspPose
    seed: int
    reality: Reality


def target_grid(trials: int, seed: int = 0) -> list[GraspPose]:
    """Return ``trials`` targets on a grid over the near half of the workspace, each with a
    seeded random jaw angle."""
    (x0, x1), (y0, y1) = workspace_bounds()
    side = max(2, int(np.ceil(np.sqrt(trials))))
    xs = np.linspace(x0 + 0.05, x0 + 0.45, side)
    ys = np.linspace(y0 + 0.3, y1 - 0.3, side)
    rng = np.random.default_rng(seed)
    points = [(x, y) for x in xs for y in ys][:trials]
    return [GraspPose(x, y, TARGET_Z_M, float(rng.uniform(-np.pi / 2, np.pi / 2)))
            for x, y in points]


def locate_red_marker(robot: SimulatedRobot) -> np.ndarray | None:
    """Return the world position of the red marker seen in a fresh frame, or None."""
    obs = robot.capture()
    hsv = cv2.cvtColor(obs.rgb, cv2.COLOR_RGB2HSV)
    mask = cv2.inRange(hsv, (0, 120, 60), (8, 255, 255)) | cv2.inRange(
        hsv, (172, 120, 60), (180, 255, 255))
    v, u = np.nonzero(mask)
    if len(u) < 10:
        return None
    pixels = np.stack([u, v], axis=1).astype(float)
    points = deproject(obs.depth_m, obs.intrinsics, pixels)
    points = points[points[:, 2] > 0]
    if len(points) == 0:
        return None
    return apply(obs.T_world_camera, np.median(points, axis=0))


def run_trial(trial: Trial) -> tuple[float, float]:
    """Return the (x, y) error in metres of the true grasp point against the target."""
    with World(seed=trial.seed, reality=trial.reality) as world:
        x, y = trial.target.position[:2]
        world.add_marker((x, y, 0.001), MARKER_RADIUS_M)
        robot = SimulatedRobot(world)
        robot.move_joints(READY)
        trial.controller.reach(robot, trial.target, relocate=lambda: locate_red_marker(robot))
        error = world.truth.tcp_transform()[:3, 3] - trial.target.position
        return float(error[0]), float(error[1])


def imprecision(trials: int, reality: Reality, seed: int = 0, workers: int = 1,
                controllers: Iterable[Controller] = tuple(CONTROLLERS.values()),
                progress: bool = False) -> dict:
    """Return per controller the RMS x, y and euclidean error in mm, with the paper's figures.

    The x and y errors are RMS over trials; the euclidean error is the RMS distance, the way a
    standard deviation of position error is usually reported.
    """
    targets = target_grid(trials, seed)
    controllers = list(controllers)
    tasks = [Trial(c, t, seed * 100_003 + i, reality)
             for c in controllers for i, t in enumerate(targets)]
    errors = map_tasks(run_trial, tasks, workers=workers, progress="reaching" if progress else None)
    result: dict = {"trials": trials, "controllers": {}}
    for k, controller in enumerate(controllers):
        e = np.array(errors[k * trials:(k + 1) * trials]) * 1e3
        paper = controller.paper_table_i_mm
        result["controllers"][controller.name] = {
            "err_x_mm": float(np.sqrt(np.mean(e[:, 0] ** 2))),
            "err_y_mm": float(np.sqrt(np.mean(e[:, 1] ** 2))),
            "err_mm": float(np.sqrt(np.mean(np.sum(e**2, axis=1)))),
            "paper_err_x_mm": paper[0], "paper_err_y_mm": paper[1], "paper_err_mm": paper[2],
        }
    return result
