"""Verify lift: the paper's success test, lift and hold with the object still between the jaws."""

from __future__ import annotations

from ...robot.contract import RobotInterface
from .. import control
from ..failures import SkillFailure
from ..signals import DISCARD, Signals
from .grasp import EMPTY_JAWS_M

LOST_GRIP_M = 0.010
"""Jaws that close this far past their grip have nothing left between them."""
LIFT_CHECK_M = 0.30
"""The success test lifts the object this high (Dex-Net MM Sect. V-A)"""
HOLD_CHECK_S = 5.0
"""... and holds it this long."""


def holding_width(held_width_m: float) -> float:
    """Return the jaw width under which jaws that gripped at ``held_width_m`` hold nothing:
    LOST_GRIP_M past their grip (the jaws hold a target just inside the contact width), or
    EMPTY_JAWS_M, whichever is wider."""
    return max(held_width_m - LOST_GRIP_M, EMPTY_JAWS_M)


def lost_hold(width_m: float, held_width_m: float) -> bool:
    """Return True when the jaws have closed under ``holding_width``: the object is gone."""
    return width_m < holding_width(held_width_m)


def verify_lift(robot: RobotInterface, held_width_m: float,
                signals: Signals = DISCARD) -> float:
    """Lift 30 cm and hold 5 s (the paper's success test); return the jaw width after. Notes
    the jaws' ``lift_width_mm`` (after the lift) and ``hold_width_mm`` (after the hold).

    Raises SkillFailure grasp.slip when the jaws have closed past their grip: the object
    slipped out during the lift or the hold.
    """
    control.lift(robot, LIFT_CHECK_M)
    signals.note("lift_width_mm", 1e3 * robot.gripper_width(), 2)
    robot.wait(HOLD_CHECK_S)
    width = robot.gripper_width()
    signals.note("hold_width_mm", 1e3 * width, 2)
    if lost_hold(width, held_width_m):
        raise SkillFailure("grasp.slip", f"jaws closed from {held_width_m * 1e3:.0f} to "
                           f"{width * 1e3:.0f} mm during the {HOLD_CHECK_S:.0f} s hold: the "
                           "object slipped out")
    return width
