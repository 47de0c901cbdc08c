"""Drop: lower the object to just above the bin's rim and open the jaws."""

from __future__ import annotations

from ...robot.contract import RobotInterface
from ...robot.hsr import MAX_THROW_M
from .. import control

DROP_HEIGHT_M = 0.26
"""Grasp-point height when the jaws open over a bin (rims stand 0.18 m high)."""


def drop(robot: RobotInterface) -> float:
    """Lower the held object to just above the bin's rim, open the jaws and let it fall;
    return the jaw width reached.

    A jaw that did not open (the object wedged between the pads) is opened again after a
    small lift, up to three times.
    """
    robot.move_joints({"arm_lift": control.cylinder_lift(robot, DROP_HEIGHT_M)})
    width = robot.command_gripper(MAX_THROW_M)
    for _ in range(3):
        if width > MAX_THROW_M - 0.01:
            break
        control.lift(robot, 0.02)
        robot.command_gripper(width - 0.01)
        width = robot.command_gripper(MAX_THROW_M)
    robot.wait(1.0)
    robot.move_joints({"arm_lift": control.CARRY_LIFT_M})
    return width
