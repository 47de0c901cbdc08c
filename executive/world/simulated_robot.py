"""The simulated HSR behind the robot contract (``robot/contract.py``): the only door from
skills into the world.

Readings come from the robot's own sensors and estimates (camera frames without ground-truth
segmentation, joint encoders, the base pose its tracker believes); commands go through the
reality in force. Nothing here reveals true poses or which effects act.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ..geometry import planar, wrap_angle
from ..robot.hsr import BASE_JOINTS, GRIP_FORCE_N
from ..robot.observation import Observation
from .camera import Frame
from .robot import forward_kinematics
from .world import World


class SimulatedRobot:
    """The simulated HSR as its software sees it: sensors, estimates and commands
    (implements ``robot.RobotInterface``)."""

    def __init__(self, world: World) -> None:
        self._world = world

    @property
    def time_s(self) -> float:
        """Return the robot's clock (simulated seconds since start)."""
        return self._world.time_s

    def base_pose(self) -> np.ndarray:
        """Return the tracker's estimate of the base pose (x, y, yaw)."""
        return self._world.tracker.pose

    def base_covariance(self) -> np.ndarray:
        """Return the tracker's 3x3 covariance of the base pose."""
        return self._world.tracker.covariance

    def joints(self) -> dict[str, float]:
        """Return the joint encoder readings, the base joints replaced by the tracker's estimate."""
        q = self._world.measured_joints()
        q.update(zip(BASE_JOINTS, self.base_pose(), strict=True))
        return q

    def gripper_width(self) -> float:
        """Return the jaw opening in metres from the finger encoders."""
        return self._world.measured_gripper_width()

    def capture(self) -> Observation:
        """Return a camera frame; its pose comes from the believed base and the encoders."""
        return self.observation_of(self._world.capture())

    def observation_of(self, frame: Frame) -> Observation:
        """Return what the robot sees of a rendered frame: no segmentation, believed pose."""
        T_world_base_true = self._world.truth.base_transform()
        T_base_camera = np.linalg.inv(T_world_base_true) @ frame.T_world_camera
        x, y, yaw = self.base_pose()
        return Observation(frame.rgb, frame.depth_m, frame.intrinsics,
                           planar(x, y, yaw) @ T_base_camera, frame.time_s)

    def model_transform(self, link: str, q: Mapping[str, float] | None = None) -> np.ndarray:
        """Return T_world_link from the robot's kinematic model at ``q`` (default: now).

        Joints missing from ``q`` take their current readings.
        """
        config = self.joints()
        config.update(q or {})
        return forward_kinematics(self._world.robot, link, config)

    def solve_ik(self, position: Sequence[float], quaternion: Sequence[float],
                 weights: Mapping[str, float], rest: Mapping[str, float] | None = None
                 ) -> dict[str, float]:
        """Return a whole-body joint solution putting the grasp point at the pose.

        ``weights`` penalise each joint's motion (larger moves it less); joints not named
        are held. The solve starts from the current readings, updated with ``rest``.
        """
        seed = self.joints()
        seed.update(rest or {})
        return self._world.robot.solve_ik("hand_tcp_link", position, quaternion, seed, weights)

    def move_base(self, delta: Sequence[float], hold_width_m: float | None = None) -> None:
        """Move the base by (dx, dy, dyaw) in its own frame. Raises MotionTimeout. With
        ``hold_width_m``, halts as soon as the finger encoders read the jaws closed under it,
        and raises HoldLost."""
        self._world.move_base(delta, hold_width_m=hold_width_m)

    def move_joints(self, targets: Mapping[str, float], timeout_s: float = 20.0,
                    stop_force_n: float | None = None) -> bool:
        """Drive arm, head and torso joints to ``targets``; with ``stop_force_n``, stop as soon
        as the wrist sensor feels a push on the hand above it (a guarded move). Returns True
        when a contact stopped the motion. Raises MotionTimeout."""
        return self._world.move_joints(targets, timeout_s, stop_force_n=stop_force_n)

    def contact_force(self) -> float:
        """Return the push on the hand in newtons, from the wrist force-torque sensor tared
        at the start of the last guarded move."""
        return self._world.contact_force()

    def command_gripper(self, width_m: float, follow_surface: bool = False,
                        grip_force_n: float = GRIP_FORCE_N) -> float:
        """Open or close the jaws towards ``width_m``; return the measured width. With
        ``follow_surface`` the arm lift, made compliant, keeps the finger tips lightly on what
        they rest on while the jaws move. A close to grasp squeezes with ``grip_force_n``."""
        return self._world.command_gripper(width_m, follow_surface=follow_surface,
                                           grip_force_n=grip_force_n)

    def wait(self, seconds: float) -> None:
        """Let ``seconds`` of robot time pass."""
        self._world.wait(seconds)

    def localise(self, sigma_xy_m: float = 0.01, sigma_yaw_rad: float = 0.005,
                 scans: int = 5) -> np.ndarray:
        """Correct the base estimate with localisation fixes (scan matching against the map),
        ``scans`` of them while standing still for a second.

        Each fix is the true pose plus noise of the given size, as a laser localiser reports it.
        Returns the first fix less the pose believed before it (dx, dy, dyaw).
        """
        residual = np.zeros(3)
        for scan in range(scans):
            self._world.wait(1.0 / scans)
            fix = self._world.localisation_fix(sigma_xy_m, sigma_yaw_rad)
            if scan == 0:
                residual = fix - self._world.tracker.pose
                residual[2] = wrap_angle(residual[2])
            self._world.tracker.update(fix, sigma_xy_m, sigma_yaw_rad)
        return residual
