"""Drop: lower the object to just above the bin's rim and open the jaws."""

from __future__ import annotations

from ...robot.contract import RobotInterface
from ...robot.hsr import MAX_THROW_M
from .. import control
from ..signals import DISCARD, Signals

DROP_HEIGHT_M = 0.26
"""Grasp-point height when the jaws open over a bin (rims stand 0.18 m high)."""


def drop(robot: RobotInterface, signals: Signals = DISCARD) -> float:
    """Lower the held object to just above the bin's rim, open the jaws and let it fall;
    return the jaw width reached. Notes ``release_width_mm`` (the jaws once open) and
    ``reopenings`` (how many times they had to be opened again).

    A jaw that did not open (the object wedged between the pads) is opened again after a
    small lift, up to three times.
    """
    robot.move_joints({"arm_lift": control.cylinder_lift(robot, DROP_HEIGHT_M)})
    width = robot.command_gripper(MAX_THROW_M)
    reopenings = 0
    for _ in range(3):
        if width > MAX_THROW_M - 0.01:
            break
        control.lift(robot, 0.02)
        robot.command_gripper(width - 0.01)
        width = robot.command_gripper(MAX_THROW_M)
        reopenings += 1
    signals.note("release_width_mm", 1e3 * width, 2)
    signals.note("reopenings", reopenings)
    robot.wait(1.0)
    robot.move_joints({"arm_lift": control.CARRY_LIFT_M})
    return width
