"""Effects on motion: base odometry error and wheel slip, arm height error and sag, joint error,
command latency.

These are where the HSR's end-effector imprecision (Dex-Net MM Table I) comes from: a base that
slips more the further and the more it turns, and arm joints that settle a little off target
while their encoders report the target.
"""

from __future__ import annotations

import numpy as np

from ...robot.hsr import JOINT_LIMITS
from .base import BaseStep, Effect, JointCommand

ARM_REVOLUTE = ("arm_flex", "arm_roll", "wrist_flex", "wrist_roll")


class BaseMotionError(Effect):
    """Odometry error of the omnidirectional base that grows with the commanded motion.

    Executed (dx, dy, dyaw) = commanded + Gaussian noise with
    sigma_xy = floor + per_metre * |d|, sigma_yaw = floor + per_rad * |dyaw| + per_metre_yaw * |d|.
    Source: wheel slip on omni wheels; the defaults reproduce Dex-Net MM Table I (whole-body IK
    10.5 mm, IK with base motion penalised 7.3 mm) through the controllers' different base
    motion, not by noise on the final pose.
    """

    name = "base_motion_error"
    prior = {
        "per_metre": (0.0, 0.05),
        "per_rad": (0.0, 0.1),
        "per_metre_yaw_rad": (0.0, 0.05),
        "floor_mm": (0.0, 5.0),
        "floor_deg": (0.0, 0.5),
    }
    defaults = {"per_metre": 0.015, "per_rad": 0.005, "per_metre_yaw_rad": 0.002,
                "floor_mm": 0.5, "floor_deg": 0.05}
    source = __doc__

    def on_base_motion(self, delta: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        p = self.params
        dist, turn = float(np.hypot(delta[0], delta[1])), abs(float(delta[2]))
        if dist < 1e-6 and turn < 1e-6:
            return delta
        sigma_xy = 1e-3 * p["floor_mm"] + p["per_metre"] * dist
        sigma_yaw = np.deg2rad(p["floor_deg"]) + p["per_rad"] * turn + p["per_metre_yaw_rad"] * dist
        noise = rng.standard_normal(3) * (sigma_xy, sigma_xy, sigma_yaw)
        return np.asarray(delta, dtype=float) + noise


class ArmHeightError(Effect):
    """The arm lift settles off its target: a bias per episode plus noise per command.

    At either end of its travel the lift stands on its stop (it is homed against it), so the
    error does not take it past its limits; a sag under load can (``ArmSag``). Source: Dex-Net
    MM Sect. V-B names height (z) error the main failure mode (7 of 15 failed grasps); a few
    millimetres of lift error is what that takes.
    """

    name = "arm_height_error"
    prior = {"bias_mm": (0.0, 10.0), "sigma_mm": (0.0, 10.0)}
    defaults = {"bias_mm": 3.0, "sigma_mm": 2.0}
    source = __doc__

    def reset(self, rng: np.random.Generator) -> None:
        self._bias_m = 1e-3 * self.params["bias_mm"] * rng.choice((-1.0, 1.0))

    def on_joint_targets(self, targets: dict[str, float],
                         rng: np.random.Generator) -> dict[str, float]:
        if "arm_lift" not in targets:
            return targets
        out = dict(targets)
        error = self._bias_m + 1e-3 * self.params["sigma_mm"] * rng.standard_normal()
        # The lift is homed against its stops: at either end it stands on the stop, error-free.
        out["arm_lift"] = float(np.clip(out["arm_lift"] + error, *JOINT_LIMITS["arm_lift"]))
        return out


class JointError(Effect):
    """Arm and wrist joints settle a little off target (gear backlash, encoder resolution); a
    joint driven against its stop rests on it.

    Source: harmonic-drive arms of this class repeat to ~0.1-0.3 deg.
    """

    name = "joint_error"
    prior = {"sigma_deg": (0.0, 1.0)}
    defaults = {"sigma_deg": 0.15}
    source = __doc__

    def on_joint_targets(self, targets: dict[str, float],
                         rng: np.random.Generator) -> dict[str, float]:
        sigma = np.deg2rad(self.params["sigma_deg"])
        # A joint driven against its stop rests there: settling error cannot take it past.
        return {j: float(np.clip(q + sigma * rng.standard_normal(), *JOINT_LIMITS[j]))
                if j in ARM_REVOLUTE else q for j, q in targets.items()}


class Latency(Effect):
    """Commands start to act after a delay: the controller, the network and the drivers.

    Source: ROS-based mobile manipulators show ~50-300 ms from command to motion.
    """

    name = "latency"
    prior = {"mean_s": (0.0, 0.5), "jitter_s": (0.0, 0.2)}
    defaults = {"mean_s": 0.15, "jitter_s": 0.05}
    source = __doc__

    def latency_s(self, rng: np.random.Generator) -> float:
        return max(0.0, self.params["mean_s"] + self.params["jitter_s"] * rng.standard_normal())


class ArmSag(Effect):
    """The arm sags under a held load: the lift settles lower the heavier the payload and the
    further the arm reaches out, while its encoder reports the command.

    sag = per_kg_mm x payload x |sin(arm_flex)|, arm_flex the commanded flex angle (zero with
    the arm upright). It acts on every joint command given with a load in the jaws, the lift
    commanded or not, and may take the lift below its software limit. Source: the HSR's
    belt-driven lift and 1.2 kg payload rating; compliant light arms of this class give a few
    millimetres per kilogram at full reach.
    """

    name = "arm_sag"
    prior = {"per_kg_mm": (0.0, 30.0)}
    defaults = {"per_kg_mm": 8.0}
    source = __doc__

    def reset(self, rng: np.random.Generator) -> None:
        self._applied_m = 0.0

    def on_joint_command(self, command: JointCommand,
                         rng: np.random.Generator) -> dict[str, float]:
        reach = abs(np.sin(command.posture["arm_flex"]))
        sag_m = 1e-3 * self.params["per_kg_mm"] * command.payload_kg * reach
        if "arm_lift" in command.commanded:
            before = 0.0  # a fresh command: nothing of an earlier sag is left in it
        elif sag_m == self._applied_m:
            return dict(command.settle)
        else:
            before = self._applied_m
        self._applied_m = sag_m
        return {**command.settle, "arm_lift": command.settle["arm_lift"] + before - sag_m}


class WheelSlip(Effect):
    """The omni wheels slip more the faster the base drives, and the base creeps in yaw as it
    goes: both along the path, period by period, so a long fast move loses more than a slow
    one of the same length.

    Per control period: (dx, dy) x (1 - loss_per_mps x |v|), and dyaw + drift x distance, the
    drift's sign fixed per episode. Source: omni-wheel rollers on smooth concrete lose a few
    percent at 0.3 m/s; a worn roller turns the base by a degree or two a metre.
    """

    name = "wheel_slip"
    prior = {"loss_per_mps": (0.0, 0.5), "yaw_deg_per_m": (0.0, 5.0)}
    defaults = {"loss_per_mps": 0.1, "yaw_deg_per_m": 1.0}
    source = __doc__

    def reset(self, rng: np.random.Generator) -> None:
        self._sign = float(rng.choice((-1.0, 1.0)))

    def on_base_step(self, step: BaseStep, rng: np.random.Generator) -> np.ndarray:
        speed = float(np.hypot(step.velocity[0], step.velocity[1]))
        keep = max(0.0, 1.0 - self.params["loss_per_mps"] * speed)
        distance = float(np.hypot(step.increment[0], step.increment[1]))
        creep = self._sign * np.deg2rad(self.params["yaw_deg_per_m"]) * distance
        return np.array([step.increment[0] * keep, step.increment[1] * keep,
                         step.increment[2] + creep])
