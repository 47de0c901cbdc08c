"""The HSR-like robot description, generated as URDF text.

Kinematics follow the Toyota HSR's published figures (joint limits, the arm lift with the torso
following at half, the head camera ~0.97 m above the floor with the lift down); link geometry is
simple boxes and cylinders so that collision checks and rendering stay cheap.

The omnidirectional base is three virtual joints (``base_x``, ``base_y``, ``base_yaw``) on a fixed
root, so that pybullet's inverse kinematics solves for base and arm together (whole-body IK).
Each finger has two prismatic joints: one along the closing axis and one along the hand axis,
which the jaw-arc effect drives so that the finger tips follow an arc as the jaws close.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..robot.hsr import (
    ARM_FLEX_OFFSET_M,
    ARM_LIFT_ORIGIN_Z_M,
    BASE_RADIUS_M,
    FINGER_LENGTH_M,
    JOINT_LIMITS,
    TCP_FROM_PALM_M,
)

HARD_STOP_MARGIN = {"torso_lift": 0.02, "arm_lift": 0.02, "head_pan": 0.05, "head_tilt": 0.05,
                    "arm_flex": 0.05, "arm_roll": 0.05, "wrist_flex": 0.05, "wrist_roll": 0.05}
"""How far beyond its software limit (``JOINT_LIMITS``) each joint's hard stop lies (m or rad):
the controller never commands past the software limit, but a joint may be pushed past it (a
sag under load at the lift's lower end, say) until the stop."""

HEAD_TILT_AXIS = (0.0, -1.0, 0.0)
"""The head-tilt joint's axis in its own frame: a positive tilt raises the gaze."""


def hard_limits(joint: str) -> tuple[float, float]:
    """Return the positions of ``joint``'s hard stops (lower, upper)."""
    lo, hi = JOINT_LIMITS[joint]
    margin = HARD_STOP_MARGIN.get(joint, 0.0)
    return lo - margin, hi + margin


@dataclass(frozen=True)
class _Link:
    name: str
    mass: float
    visual: str = ""
    collision: str = ""


def _box(size: tuple[float, float, float], xyz=(0.0, 0.0, 0.0), rgba="0.85 0.85 0.85 1") -> str:
    return _geom(f'<box size="{size[0]} {size[1]} {size[2]}"/>', xyz, rgba)


def _cyl(radius: float, length: float, xyz=(0.0, 0.0, 0.0), rgba="0.85 0.85 0.85 1") -> str:
    return _geom(f'<cylinder radius="{radius}" length="{length}"/>', xyz, rgba)


def _geom(shape: str, xyz, rgba: str) -> str:
    origin = f'<origin xyz="{xyz[0]} {xyz[1]} {xyz[2]}"/>'
    material = "c" + rgba.replace(" ", "_").replace(".", "")
    return (
        f'{origin}<geometry>{shape}</geometry>'
        f'<material name="{material}"><color rgba="{rgba}"/></material>'
    )


def _link(name: str, mass: float, geom: str = "", collide: bool = True) -> str:
    inertia = max(mass, 1e-3) * 0.01
    body = (
        f'<link name="{name}"><inertial><mass value="{mass}"/>'
        f'<inertia ixx="{inertia}" iyy="{inertia}" izz="{inertia}" ixy="0" ixz="0" iyz="0"/>'
        "</inertial>"
    )
    if geom:
        body += f"<visual>{geom}</visual>"
        if collide:
            # Collision geometry carries no material.
            body += "<collision>" + geom.split("<material")[0] + "</collision>"
    return body + "</link>"


def _joint(name: str, kind: str, parent: str, child: str, xyz, axis="0 0 1") -> str:
    limit = ""
    if kind in ("prismatic", "revolute"):
        lo, hi = hard_limits(name)
        limit = f'<limit lower="{lo}" upper="{hi}" effort="1000" velocity="2"/>'
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz[0]} {xyz[1]} {xyz[2]}"/><axis xyz="{axis}"/>{limit}</joint>'
    )


def hsr_urdf() -> str:
    """Return the URDF text of the HSR-like robot."""
    white, dark, grey = "0.93 0.93 0.93 1", "0.15 0.15 0.17 1", "0.55 0.55 0.58 1"
    finger = (0.025, 0.012, FINGER_LENGTH_M)
    parts = [
        _link("world", 0.0),
        _link("base_x_link", 1.0),
        _link("base_y_link", 1.0),
        _link("base_link", 37.0, _cyl(BASE_RADIUS_M, 0.30, (0, 0, 0.17), white)),
        _link("torso_lift_link", 4.0, _box((0.12, 0.16, 0.40), (-0.05, 0, -0.20), white)),
        _link("head_pan_link", 0.5, _box((0.08, 0.08, 0.06), (0, 0, 0.03), dark)),
        _link("head_tilt_link", 1.0, _box((0.10, 0.20, 0.12), (0, 0, 0.10), dark)),
        _link("head_rgbd_sensor_link", 0.2, _box((0.04, 0.18, 0.03), (0, 0, 0), dark), False),
        _link("arm_lift_link", 2.0, _box((0.12, 0.18, 0.10), (0.06, 0.05, 0.0), white)),
        _link("arm_flex_link", 1.5, _box((0.07, 0.07, 0.245), (0, 0, 0.1225), white)),
        _link("arm_roll_link", 1.0, _box((0.06, 0.06, 0.10), (0, 0, 0.05), white)),
        _link("wrist_flex_link", 0.5, _cyl(0.03, 0.05, (0, 0, 0.025), dark)),
        _link("wrist_roll_link", 0.4, _cyl(0.035, 0.075, (0, 0, 0.0375), grey)),
        _link("hand_palm_link", 0.3, _box((0.06, 0.15, 0.03), (0, 0, -0.015), dark)),
        _link("finger_l_arc_link", 0.05),
        _link("finger_r_arc_link", 0.05),
        _link("finger_l_link", 0.1, _box(finger, (0, 0.006, FINGER_LENGTH_M / 2), grey)),
        _link("finger_r_link", 0.1, _box(finger, (0, -0.006, FINGER_LENGTH_M / 2), grey)),
        _link("hand_tcp_link", 0.0),
        _joint("base_x", "prismatic", "world", "base_x_link", (0, 0, 0), "1 0 0"),
        _joint("base_y", "prismatic", "base_x_link", "base_y_link", (0, 0, 0), "0 1 0"),
        _joint("base_yaw", "revolute", "base_y_link", "base_link", (0, 0, 0), "0 0 1"),
        _joint("torso_lift", "prismatic", "base_link", "torso_lift_link", (0, 0, 0.752)),
        _joint("head_pan", "revolute", "torso_lift_link", "head_pan_link", (0, 0, 0)),
        _joint("head_tilt", "revolute", "head_pan_link", "head_tilt_link", (0.02, 0, 0),
               " ".join(map(str, HEAD_TILT_AXIS))),
        _joint("head_rgbd_sensor", "fixed", "head_tilt_link", "head_rgbd_sensor_link",
               (-0.0798, 0.022, 0.2152)),
        _joint("arm_lift", "prismatic", "base_link", "arm_lift_link", (0, 0, ARM_LIFT_ORIGIN_Z_M)),
        _joint("arm_flex", "revolute", "arm_lift_link", "arm_flex_link",
               (ARM_FLEX_OFFSET_M[0], ARM_FLEX_OFFSET_M[1], 0), "0 -1 0"),
        _joint("arm_roll", "revolute", "arm_flex_link", "arm_roll_link", (0, 0, 0.245)),
        _joint("wrist_flex", "revolute", "arm_roll_link", "wrist_flex_link", (0, 0, 0.10),
               "0 -1 0"),
        _joint("wrist_roll", "revolute", "wrist_flex_link", "wrist_roll_link", (0, 0, 0.05)),
        _joint("hand_palm", "fixed", "wrist_roll_link", "hand_palm_link", (0, 0, 0.075 + 0.03)),
        _joint("finger_l_arc", "prismatic", "hand_palm_link", "finger_l_arc_link", (0, 0, 0)),
        _joint("finger_r_arc", "prismatic", "hand_palm_link", "finger_r_arc_link", (0, 0, 0)),
        _joint("finger_l", "prismatic", "finger_l_arc_link", "finger_l_link", (0, 0, 0), "0 1 0"),
        _joint("finger_r", "prismatic", "finger_r_arc_link", "finger_r_link", (0, 0, 0), "0 -1 0"),
        _joint("hand_tcp", "fixed", "hand_palm_link", "hand_tcp_link", (0, 0, TCP_FROM_PALM_M)),
    ]
    # One element a line: pybullet's XML reader fails on very long lines.
    return "\n".join(['<?xml version="1.0"?>', '<robot name="hsr">', *parts, "</robot>"])


def write_hsr_urdf(folder: Path) -> Path:
    """Write the URDF into ``folder``; return its path."""
    path = Path(folder) / "hsr.urdf"
    path.write_text(hsr_urdf())
    return path
