"""Transport: carry the held object over the bin of its class."""

from __future__ import annotations

from contextlib import suppress

import numpy as np

from ...robot.contract import RobotInterface
from ...robot.errors import HoldLost
from .. import control
from ..failures import SkillFailure
from ..signals import DISCARD, Signals
from .verify import holding_width, lost_hold

BIN_LANE_M = 0.8
"""The base drives to this far in front of a bin's centre before stepping up to it: far enough
that the hand, turning there, sweeps open floor 0.25 m short of the bins' walls, where a part
that falls can be picked up again (at 0.6 m it swept the walls' tops)."""


def bin_for(label: str, bins: dict[str, tuple[float, float]]) -> np.ndarray:
    """Return the centre of the bin for class ``label``."""
    return np.asarray(bins[label], dtype=float)


class Dropped(SkillFailure):
    """transport.drop, with where the hand was when the jaws were found empty."""

    def __init__(self, message: str, fell_at_xy: np.ndarray) -> None:
        super().__init__("transport.drop", message)
        self.fell_at_xy = fell_at_xy
        """World (x, y) of the grasp point, as the robot believes it, when the fall was seen:
        the object lies on the floor about there."""


def transport(robot: RobotInterface, bin_xy: np.ndarray, held_width_m: float,
              signals: Signals = DISCARD) -> float:
    """Carry the held object over ``bin_xy``; return the jaw width on arrival. Notes the
    jaws' width at the end of each leg (``leg_widths_mm``: along the lane, up to the bin).

    The base drives along the lane in front of the bins, re-localises there (notes
    ``lane_fix_residual_mm``, how far odometry had drifted), then steps up to the bin facing
    it, so it never cuts a corner through a neighbouring bin. The jaws are watched all the
    way: should they close on nothing, the base halts where it is. Raises Dropped
    (transport.drop, noting ``fell_at_xy_m``) when the object fell on the way.
    """
    # Carry in the cylinder posture, whatever posture a whole-body grasp left the arm in, so
    # that aligning the cylinder over the bin puts the object over it.
    q = robot.joints()
    carry = {"arm_lift": control.CARRY_LIFT_M}
    if any(abs(q[j] - v) > 1e-3 for j, v in control.CYLINDER_POSTURE.items()):
        carry.update(control.CYLINDER_POSTURE, wrist_roll=q["wrist_roll"])
    robot.move_joints(carry)
    lane = np.array([bin_xy[0] + BIN_LANE_M, bin_xy[1], np.pi])
    watch = holding_width(held_width_m)
    width = robot.gripper_width()
    widths: list[float] = []
    legs = (lambda: control.go_to(robot, lane, hold_width_m=watch),
            lambda: control.align_cylinder(robot, bin_xy, hold_width_m=watch))
    for leg in legs:
        # A halt on a lost hold is read from the width below; the hand stopped where it fell.
        with suppress(HoldLost):
            leg()
        if not widths:
            # The base has turned half a circle since the last fix at home: re-localise before
            # stepping up to the bin, so that the release lands inside it.
            residual = robot.localise()
            signals.note("lane_fix_residual_mm", 1e3 * residual[:2], 2)
        width = robot.gripper_width()
        widths.append(1e3 * width)
        signals.note("leg_widths_mm", widths, 2)
        if lost_hold(width, held_width_m):
            fell = robot.model_transform("hand_tcp_link")[:2, 3]
            signals.note("fell_at_xy_m", fell, 3)
            raise Dropped(f"jaws closed from {held_width_m * 1e3:.0f} to {width * 1e3:.0f} mm "
                          f"on the way to the bin: the object fell about ({fell[0]:.2f}, "
                          f"{fell[1]:.2f}) m", fell)
    return width
