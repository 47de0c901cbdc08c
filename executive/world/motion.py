"""Motion: joints and base driven along minimum-jerk trajectories, through the reality in force,
after the command latency."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np

from ..geometry import compose_planar
from ..robot.errors import HoldLost, MotionTimeout
from ..robot.hsr import ARM_JOINTS, BASE_JOINTS, FINGER_JOINTS, HEAD_JOINTS, JOINT_LIMITS
from ..robot.tracker import BaseTracker
from .effects import BaseStep, JointCommand
from .faults import WorldFaults
from .hsr_model import hard_limits
from .physics import TIME_STEP_S
from .reality import Reality
from .robot import MAX_ACCELERATION, MAX_VELOCITY, Robot
from .truth import Truth

ARM_HEAD_TORSO = (*ARM_JOINTS, *HEAD_JOINTS, "torso_lift")
"""The joints ``move_joints`` drives."""


def minimum_jerk(tau: np.ndarray | float) -> np.ndarray | float:
    """Return the minimum-jerk progress s(tau) in [0, 1] for tau in [0, 1]."""
    tau = np.clip(tau, 0.0, 1.0)
    return tau**3 * (10 - 15 * tau + 6 * tau**2)


def trajectory_duration(delta: np.ndarray, v_max: np.ndarray, a_max: np.ndarray) -> float:
    """Return how long a minimum-jerk move of ``delta`` takes within the limits (peak speed
    1.875 delta / T, peak acceleration 5.77 delta / T^2)."""
    d = np.abs(delta)
    return float(max(0.05, np.max(1.875 * d / v_max), np.max(np.sqrt(5.774 * d / a_max))))


def _fraction_driven(start: np.ndarray, goal: np.ndarray, now: np.ndarray) -> float:
    """Return how much of the base move from ``start`` to ``goal`` (x, y, yaw) lies behind
    ``now``, in [0, 1]: the move's projection (a move turns or translates, so its units do not
    mix)."""
    travel = goal - start
    length2 = float(travel @ travel)
    if length2 <= 0.0:
        return 1.0
    return float(np.clip((now - start) @ travel / length2, 0.0, 1.0))


class BaseDrift:
    """How far the base's real path has drifted from the commanded one, as the reality's
    ``on_base_step`` effects displace it, control period by control period."""

    def __init__(self, reality: Reality, move: np.ndarray) -> None:
        self.reality = reality
        self.move = move
        self.offset = np.zeros(3)
        self.travelled_m = 0.0

    def advance(self, previous: np.ndarray, via: np.ndarray, dt_s: float) -> None:
        """Take the commanded step from ``previous`` to ``via`` (world x, y, yaw), and add
        what the reality makes of it to ``offset``."""
        yaw = previous[2]
        c, s = np.cos(yaw), np.sin(yaw)
        d = via - previous
        commanded = np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2]])
        step = BaseStep(commanded, commanded / dt_s, self.travelled_m, self.move, dt_s)
        executed = self.reality.base_step(step)
        real_yaw = yaw + self.offset[2]
        cr, sr = np.cos(real_yaw), np.sin(real_yaw)
        world = np.array([cr * executed[0] - sr * executed[1],
                          sr * executed[0] + cr * executed[1], executed[2]])
        self.offset = self.offset + world - d
        self.travelled_m += float(np.hypot(commanded[0], commanded[1]))


class Motion:
    """Arm, head, torso and base motion. Mixed into World, which sets the attributes below and
    supplies ``step``, ``wait``, ``measured_joints`` and ``contact_force``."""

    robot: Robot
    reality: Reality
    tracker: BaseTracker
    faults: WorldFaults
    truth: Truth
    _commanded: dict[str, float]
    _settled: dict[str, float]
    _joint_offsets: dict[str, float]
    _wrist_tare: float

    def teleport_base(self, pose: Sequence[float]) -> None:
        """Put the base at ``pose`` (x, y, yaw) at once, and tell the tracker (set-up only)."""
        self.robot.reset(dict(zip(BASE_JOINTS, pose, strict=True)))
        self.tracker.reset(pose)

    def move_joints(self, targets: Mapping[str, float], timeout_s: float = 20.0,
                    tolerance: float = 2e-3, stop_force_n: float | None = None) -> bool:
        """Drive arm, head and torso joints to commanded ``targets`` and wait until they arrive.

        Commands are clipped to the joints' software limits. The reality decides where the
        joints really settle, the commanded ones and any other it moves; the encoders report
        the command. With ``stop_force_n`` the motion is guarded: it stops where it is as soon
        as the wrist sensor feels a push on the hand of more than that many newtons (tared at
        the start). Returns True when a contact stopped the motion. Raises MotionTimeout when
        the joints have not arrived after ``timeout_s``.
        """
        self._latency("joints")
        commanded = self.faults.on_joint_command(self, dict(targets))
        if "arm_lift" in commanded:
            commanded.setdefault("torso_lift", commanded["arm_lift"] / 2)
        commanded = {j: float(np.clip(q, *JOINT_LIMITS[j])) for j, q in commanded.items()}
        self._commanded.update(commanded)
        command = JointCommand(
            settle={**self._settled, **commanded}, commanded=tuple(commanded),
            posture=dict(self._commanded), measured=self.robot.positions(ARM_HEAD_TORSO),
            payload_kg=self.truth.payload_kg(), time_s=self.time_s)
        settle = self.reality.joint_command(command)
        # The commanded joints first, in the command's order, as the trajectory drives them.
        changed = [j for j in settle if j not in commanded and settle[j] != self._settled[j]]
        moved = {j: float(np.clip(settle[j], *hard_limits(j))) for j in (*commanded, *changed)}
        self._settled.update(moved)
        for joint, q in moved.items():
            self._joint_offsets[joint] = q - self._commanded[joint]
        if stop_force_n is None:
            return self._follow(moved, timeout_s, tolerance)
        self._wrist_tare = self.robot.wrist_force()
        return self._follow(moved, timeout_s, tolerance,
                            lambda: self.contact_force() > stop_force_n)

    def raise_lift_unseen(self, rise_m: float) -> None:
        """Raise the arm lift by ``rise_m`` while its encoder keeps reading the old command
        (a fault). Raises MotionTimeout."""
        self.move_joints({"arm_lift": self.measured_joints()["arm_lift"] + rise_m})
        self._commanded["arm_lift"] -= rise_m
        self._joint_offsets["arm_lift"] += rise_m

    def move_base(self, delta: Sequence[float], timeout_s: float = 60.0,
                  hold_width_m: float | None = None) -> None:
        """Move the base by ``delta`` = (dx, dy, dyaw) in its own frame, as odometry measures it.

        The reality decides how far the base really goes, for the whole move and step by step
        along its path; odometry (and so the tracker) records the commanded motion. With
        ``hold_width_m`` the finger encoders are watched: the base halts as soon as they read
        the jaws closed under it, odometry records the part of the move driven, and HoldLost
        is raised. Raises MotionTimeout when the base does not arrive.
        """
        self._latency("base")
        delta = np.asarray(delta, dtype=float)
        executed = self.reality.base_motion(delta)
        executed = self.faults.on_base_motion(self, executed)
        start = np.array(self.robot.base_pose(), dtype=float)
        goal = compose_planar(start, executed)
        current_yaw = self.robot.position("base_yaw")
        goal[2] = current_yaw + (goal[2] - current_yaw + np.pi) % (2 * np.pi) - np.pi
        targets = dict(zip(BASE_JOINTS, goal, strict=True))
        self.tracker.predict(delta)
        drift = BaseDrift(self.reality, delta) if self.reality.acts_along_path else None
        stop = None if hold_width_m is None else \
            (lambda: self.measured_gripper_width() < hold_width_m)
        if not self._follow(targets, timeout_s, 1e-4, stop=stop, drift=drift):
            return
        driven = _fraction_driven(start, goal, np.array(self.robot.base_pose(), dtype=float))
        self.tracker.predict(-(1.0 - driven) * delta)
        raise HoldLost(f"the jaws closed under {hold_width_m * 1e3:.0f} mm {driven:.0%} of the "
                       "way through a base move")

    def _follow(self, targets: Mapping[str, float], timeout_s: float, tolerance: float,
                stop: Callable[[], bool] | None = None, drift: BaseDrift | None = None) -> bool:
        """Drive joints along a minimum-jerk trajectory to ``targets``, then wait until they
        are within ``tolerance``. With ``stop``, halt where they are once it returns True; with
        ``drift`` (the base joints only), the path is displaced as the reality's step effects
        say. Returns True when ``stop`` halted them. Raises MotionTimeout after ``timeout_s``."""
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
        previous = q0
        for k in range(1, steps + 1, 2):
            via = q0 + (goal - q0) * minimum_jerk(k / steps)
            if drift is not None:
                drift.advance(previous, via, 2 * TIME_STEP_S)
                previous, via = via, via + drift.offset
            self.robot.track(dict(zip(names, via, strict=True)))
            self.step(2)
            if stop is not None and stop():
                self.robot.hold(self.robot.positions(names))
                return True
        if drift is not None:
            goal = goal + drift.offset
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

    def _latency(self, command: str) -> None:
        """Hold a ``command`` (one of ``effects.COMMANDS``) up for the reality's latency."""
        delay = self.faults.on_latency(self, self.reality.latency_s(command))
        if delay > 0:
            self.wait(delay)
