"""Motion: joints and base driven along minimum-jerk trajectories, through the reality in force,
after the command latency."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np

from ..geometry import compose_planar
from ..robot.errors import MotionTimeout
from ..robot.hsr import BASE_JOINTS, FINGER_JOINTS, JOINT_LIMITS
from ..robot.tracker import BaseTracker
from .faults import WorldFaults
from .physics import TIME_STEP_S
from .reality import Reality
from .robot import MAX_ACCELERATION, MAX_VELOCITY, Robot


def minimum_jerk(tau: np.ndarray | float) -> np.ndarray | float:
    """Return the minimum-jerk progress s(tau) in [0, 1] for tau in [0, 1]."""
    tau = np.clip(tau, 0.0, 1.0)
    return tau**3 * (10 - 15 * tau + 6 * tau**2)


def trajectory_duration(delta: np.ndarray, v_max: np.ndarray, a_max: np.ndarray) -> float:
    """Return how long a minimum-jerk move of ``delta`` takes within the limits (peak speed
    1.875 delta / T, peak acceleration 5.77 delta / T^2)."""
    d = np.abs(delta)
    return float(max(0.05, np.max(1.875 * d / v_max), np.max(np.sqrt(5.774 * d / a_max))))


class Motion:
    """Arm, head, torso and base motion. Mixed into World, which sets the attributes below and
    supplies ``step``, ``wait``, ``measured_joints`` and ``contact_force``."""

    robot: Robot
    reality: Reality
    tracker: BaseTracker
    faults: WorldFaults
    _motion_rng: np.random.Generator
    _joint_offsets: dict[str, float]
    _wrist_tare: float

    def teleport_base(self, pose: Sequence[float]) -> None:
        """Put the base at ``pose`` (x, y, yaw) at once, and tell the tracker (set-up only)."""
        self.robot.reset(dict(zip(BASE_JOINTS, pose, strict=True)))
        self.tracker.reset(pose)

    def move_joints(self, targets: Mapping[str, float], timeout_s: float = 20.0,
                    tolerance: float = 2e-3, stop_force_n: float | None = None) -> bool:
        """Drive arm, head and torso joints to commanded ``targets`` and wait until they arrive.

        The reality decides where the joints really settle; the encoders report the command.
        With ``stop_force_n`` the motion is guarded: it stops where it is as soon as the wrist
        sensor feels a push on the hand of more than that many newtons (tared at the start).
        Returns True when a contact stopped the motion. Raises MotionTimeout when the joints
        have not arrived after ``timeout_s``.
        """
        self._latency()
        commanded = self.faults.on_joint_command(self, dict(targets))
        if "arm_lift" in commanded:
            commanded.setdefault("torso_lift", commanded["arm_lift"] / 2)
        reached = {j: float(np.clip(q, *JOINT_LIMITS[j]))
                   for j, q in self.reality.joint_targets(commanded, self._motion_rng).items()}
        for joint, q in commanded.items():
            self._joint_offsets[joint] = reached[joint] - q
        if stop_force_n is None:
            return self._follow(reached, timeout_s, tolerance)
        self._wrist_tare = self.robot.wrist_force()
        return self._follow(reached, timeout_s, tolerance,
                            lambda: self.contact_force() > stop_force_n)

    def raise_lift_unseen(self, rise_m: float) -> None:
        """Raise the arm lift by ``rise_m`` while its encoder keeps reading the old command
        (a fault). Raises MotionTimeout."""
        self.move_joints({"arm_lift": self.measured_joints()["arm_lift"] + rise_m})
        self._joint_offsets["arm_lift"] += rise_m

    def move_base(self, delta: Sequence[float], timeout_s: float = 60.0) -> None:
        """Move the base by ``delta`` = (dx, dy, dyaw) in its own frame, as odometry measures it.

        The reality decides how far the base really goes; odometry (and so the tracker)
        records the commanded motion. Raises MotionTimeout when the base does not arrive.
        """
        self._latency()
        delta = np.asarray(delta, dtype=float)
        executed = self.reality.base_motion(delta, self._motion_rng)
        executed = self.faults.on_base_motion(self, executed)
        goal = compose_planar(self.robot.base_pose(), executed)
        current_yaw = self.robot.position("base_yaw")
        goal[2] = current_yaw + (goal[2] - current_yaw + np.pi) % (2 * np.pi) - np.pi
        targets = dict(zip(BASE_JOINTS, goal, strict=True))
        self.tracker.predict(delta)
        self._follow(targets, timeout_s, 1e-4)

    def _follow(self, targets: Mapping[str, float], timeout_s: float, tolerance: float,
                stop: Callable[[], bool] | None = None) -> bool:
        """Drive joints along a minimum-jerk trajectory to ``targets``, then wait until they
        are within ``tolerance``. With ``stop``, halt where they are once it returns True.
        Returns True when ``stop`` halted them. Raises MotionTimeout after ``timeout_s``."""
        names = [n for n in targets if n not in FINGER_JOINTS]
        start = self.robot.positions(names)
        q0 = np.array([start[n] for n in names])
        goal = np.array([targets[n] for n in names])
        limits = [(MAX_VELOCITY[n], MAX_ACCELERATION.get(n, 2.0)) for n in names]
        duration = trajectory_duration(goal - q0, *np.array(limits).T)
        steps = round(duration / TIME_STEP_S)
        if steps * TIME_STEP_S > timeout_s:
            raise MotionTimeout(f"joints {names} need {duration:.1f} s, more than "
                                f"{timeout_s:.0f} s allowed")
        for k in range(1, steps + 1, 2):
            via = q0 + (goal - q0) * minimum_jerk(k / steps)
            self.robot.track(dict(zip(names, via, strict=True)))
            self.step(2)
            if stop is not None and stop():
                self.robot.hold(self.robot.positions(names))
                return True
        self.robot.hold(dict(zip(names, goal, strict=True)))
        return self._wait_for(names, goal, timeout_s - steps * TIME_STEP_S, tolerance, stop)

    def _wait_for(self, names: list[str], goal: np.ndarray, timeout_s: float,
                  tolerance: float, stop: Callable[[], bool] | None = None) -> bool:
        """Step until the joints ``names`` are within ``tolerance`` of ``goal``; return True
        when ``stop`` halted them first. Raises MotionTimeout after ``timeout_s``."""
        for _ in range(max(1, round(timeout_s / TIME_STEP_S))):
            self.step()
            if stop is not None and stop():
                self.robot.hold(self.robot.positions(names))
                return True
            q = self.robot.positions(names)
            if np.max(np.abs(np.array([q[n] for n in names]) - goal)) < tolerance:
                return False
        raise MotionTimeout(f"joints {names} did not reach their targets in {timeout_s:.0f} s")

    def _latency(self) -> None:
        """Hold a command up for the reality's latency before it acts."""
        delay = self.faults.on_latency(self, self.reality.latency_s(self._motion_rng))
        if delay > 0:
            self.wait(delay)
