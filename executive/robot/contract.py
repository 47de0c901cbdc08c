"""The robot contract: what a skill may observe of the robot and command it to do.

A simulated HSR (``world/simulated_robot.py``) and a physical one implement the same protocol;
skills and behaviours import only this package, so they run on either.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Protocol

import numpy as np

from .hsr import GRIP_FORCE_N
from .observation import ContactForce, JawWidth, JointReadings, Observation


class RobotInterface(Protocol):
    """The robot as its software sees it: sensors, estimates and commands.

    Motions raise ``errors.MotionTimeout`` when they do not arrive in time, and
    ``errors.DeadlineExceeded`` when the robot's clock passes the current stage's deadline.
    """

    @property
    def time_s(self) -> float:
        """Return the robot's clock (seconds since start)."""
        ...

    def base_pose(self) -> np.ndarray:
        """Return the tracker's estimate of the base pose (x, y, yaw)."""
        ...

    def base_covariance(self) -> np.ndarray:
        """Return the tracker's 3x3 covariance of the base pose."""
        ...

    def joints(self) -> JointReadings:
        """Return the joint encoder readings, the base joints replaced by the tracker's
        estimate."""
        ...

    def gripper_width(self) -> JawWidth:
        """Return the jaw opening in metres from the finger encoders."""
        ...

    def capture(self) -> Observation:
        """Return a camera frame; its pose comes from the believed base and the encoders."""
        ...

    def model_transform(self, link: str, q: Mapping[str, float] | None = None) -> np.ndarray:
        """Return T_world_link from the robot's kinematic model at ``q`` (default: now);
        joints missing from ``q`` take their current readings."""
        ...

    def solve_ik(self, position: Sequence[float], quaternion: Sequence[float],
                 weights: Mapping[str, float], rest: Mapping[str, float] | None = None
                 ) -> JointReadings:
        """Return a whole-body joint solution putting the grasp point at the pose; ``weights``
        penalise each joint's motion, joints not named are held, the solve starts from the
        current readings updated with ``rest``."""
        ...

    def move_base(self, delta: Sequence[float], hold_width_m: float | None = None) -> None:
        """Move the base by (dx, dy, dyaw) in its own frame. Raises MotionTimeout. With
        ``hold_width_m`` the jaws are watched on the way: the base halts where it is as soon
        as they close under that width, and HoldLost is raised (what they held fell there)."""
        ...

    def move_joints(self, targets: Mapping[str, float], timeout_s: float = 20.0,
                    stop_force_n: float | None = None) -> bool:
        """Drive arm, head and torso joints to ``targets``; with ``stop_force_n``, stop as soon
        as the wrist sensor feels a push above it. Returns True when a contact stopped the
        motion. Raises MotionTimeout."""
        ...

    def contact_force(self) -> ContactForce:
        """Return the push on the hand in newtons, tared at the start of the last guarded
        move."""
        ...

    def command_gripper(self, width_m: float, follow_surface: bool = False,
                        grip_force_n: float = GRIP_FORCE_N) -> JawWidth:
        """Open or close the jaws towards ``width_m``; return the measured width. With
        ``follow_surface`` the arm lift, made compliant, keeps the finger tips lightly on what
        they rest on while the jaws move. A close to grasp squeezes with ``grip_force_n``."""
        ...

    def wait(self, seconds: float) -> None:
        """Let ``seconds`` of robot time pass."""
        ...

    def localise(self, sigma_xy_m: float = 0.01, sigma_yaw_rad: float = 0.005,
                 scans: int = 5) -> np.ndarray:
        """Correct the base estimate with ``scans`` localisation fixes while standing still;
        return the first fix's residual: the fix less the pose believed before it (dx, dy,
        dyaw, world frame), which is how far odometry had drifted."""
        ...
