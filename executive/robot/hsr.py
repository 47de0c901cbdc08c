"""The Toyota HSR's published figures: joint names and limits, the gripper's throw and fingers.

What a program running on the robot may know of it: the kinematic facts of its manual, not
how a simulator models them (``world/hsr_model.py`` builds the URDF from these).
"""

from __future__ import annotations

BASE_JOINTS = ("base_x", "base_y", "base_yaw")
"""The omnidirectional base as three virtual joints: x, y in the world, yaw about z."""
ARM_JOINTS = ("arm_lift", "arm_flex", "arm_roll", "wrist_flex", "wrist_roll")
HEAD_JOINTS = ("head_pan", "head_tilt")
FINGER_JOINTS = ("finger_l", "finger_r")
ARC_JOINTS = ("finger_l_arc", "finger_r_arc")
"""Each finger's travel along the hand axis as the jaws close along their arc."""

# (name, lower, upper) of every actuated joint, in the order they appear in the URDF.
JOINT_LIMITS: dict[str, tuple[float, float]] = {
    "base_x": (-10.0, 10.0),
    "base_y": (-10.0, 10.0),
    "base_yaw": (-100.0, 100.0),  # turns freely; the limit only keeps the solver bounded
    "torso_lift": (0.0, 0.345),
    "head_pan": (-3.84, 1.75),
    "head_tilt": (-1.57, 0.52),
    "arm_lift": (0.0, 0.69),
    "arm_flex": (-2.62, 0.0),
    "arm_roll": (-2.09, 3.84),
    "wrist_flex": (-1.92, 1.22),
    "wrist_roll": (-1.92, 3.67),
    "finger_l": (0.0, 0.0675),
    "finger_r": (0.0, 0.0675),
    "finger_l_arc": (-0.02, 0.02),
    "finger_r_arc": (-0.02, 0.02),
}

MAX_THROW_M = 0.135
"""Largest distance between the jaws: each finger opens 67.5 mm from the centre."""
GRIP_FORCE_N = 20.0
"""The force a grasp squeezes with unless the program asks for less (HSR's gripper takes a
grasp force, as its ``apply_force``)."""

BASE_RADIUS_M = 0.215
ARM_LIFT_ORIGIN_Z_M = 0.340
ARM_FLEX_OFFSET_M = (0.141, 0.078)
UPPER_ARM_M = 0.345
FINGER_LENGTH_M = 0.09
TCP_FROM_PALM_M = 0.085
"""The grasp point: between the finger pads, 5 mm above the finger tips."""
