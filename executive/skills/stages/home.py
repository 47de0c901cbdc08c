"""Return: back away, drive to the survey pose and correct the base estimate there; and the
safe retreat a recovery starts from."""

from __future__ import annotations

import numpy as np

from ...robot.contract import RobotInterface
from .. import control

HOME = np.zeros(3)
"""The survey pose (x, y, yaw) the robot returns to after every object."""


def return_home(robot: RobotInterface) -> None:
    """Back away from whatever is in front, drive to the survey pose and correct the base
    estimate there."""
    back_off(robot, 0.2)
    control.go_to(robot, HOME)
    robot.localise()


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
