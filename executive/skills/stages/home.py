"""Return: back away, drive to the survey pose and correct the base estimate there; and the
safe retreat a recovery starts from."""

from __future__ import annotations

import numpy as np

from ...robot.contract import RobotInterface
from .. import control
from ..signals import DISCARD, Signals

HOME = np.zeros(3)
"""The survey pose (x, y, yaw) the robot returns to after every object."""


def return_home(robot: RobotInterface, signals: Signals = DISCARD) -> None:
    """Back away from whatever is in front, drive to the survey pose and correct the base
    estimate there. Notes the localisation fix's residual there (``localisation_residual_mm``
    as dx, dy; ``localisation_residual_deg``): how far odometry drifted on the way."""
    back_off(robot, 0.2)
    control.go_to(robot, HOME)
    residual = robot.localise()
    signals.note("localisation_residual_mm", 1e3 * residual[:2], 2)
    signals.note("localisation_residual_deg", np.degrees(residual[2]), 3)


def back_off(robot: RobotInterface, distance_m: float = 0.15) -> None:
    """Raise the arm and move the base straight back by ``distance_m``."""
    robot.move_joints(control.LOOK)
    robot.move_base((-distance_m, 0.0, 0.0))


def release_and_retreat(robot: RobotInterface, back_off_m: float = 0.0) -> None:
    """Open the jaws, raise the arm, back away by ``back_off_m`` and drive home: the safe
    start for another attempt after a failure."""
    robot.command_gripper(0.135)
    robot.move_joints(control.LOOK)
    if back_off_m > 0:
        robot.move_base((-back_off_m, 0.0, 0.0))
    control.go_to(robot, HOME)
    robot.localise()
