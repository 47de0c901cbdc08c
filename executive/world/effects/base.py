"""The reality-effect interface.

An effect is a small class whose hooks the world calls at fixed points: when it renders a frame,
executes a commanded motion, closes the gripper, spawns an object or times a command. Every hook
defaults to "no change", so an effect overrides only the hooks it acts through. Effects compose:
the world passes each hook's output to the next effect in the reality file's order.

Writing one outside the package::

    class Glare(Effect):
        name = "glare"
        prior = {"gain": (1.0, 2.0)}
        source = "what it models and where its prior range comes from"

        def on_rgb(self, rgb, rng):
            return np.clip(rgb * self.params["gain"], 0, 255).astype(np.uint8)

and name it in a reality file as ``type: mypackage.effects:Glare``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import ClassVar

import numpy as np

from ...robot.camera import Intrinsics


@dataclass(frozen=True)
class ObjectPhysics:
    """The physical properties the world gives a spawned object."""

    mass_kg: float
    friction: float
    com_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def with_(self, **changes: object) -> ObjectPhysics:
        """Return a copy with ``changes`` applied."""
        return replace(self, **changes)


class Effect:
    """Base class of reality effects.

    Subclasses set ``name`` (how reality files refer to it), ``prior`` (each parameter's
    plausible range; the parameter's default is the first number unless ``defaults`` says
    otherwise) and ``source`` (what the effect models and where the range comes from).
    """

    name: ClassVar[str] = ""
    prior: ClassVar[dict[str, tuple[float, float]]] = {}
    defaults: ClassVar[dict[str, float]] = {}
    source: ClassVar[str] = ""

    def __init__(self, **params: float) -> None:
        unknown = set(params) - set(self.prior)
        if unknown:
            raise ValueError(f"unknown parameters {sorted(unknown)}; expected {sorted(self.prior)}")
        self.params = {k: float(self.defaults.get(k, lo)) for k, (lo, _) in self.prior.items()}
        self.params.update({k: float(v) for k, v in params.items()})

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v:g}" for k, v in self.params.items())
        return f"{type(self).__name__}({args})"

    def reset(self, rng: np.random.Generator) -> None:
        """Draw whatever stays fixed for one episode (a calibration offset, say)."""

    def on_depth(self, depth_m: np.ndarray, k: Intrinsics, rng: np.random.Generator) -> np.ndarray:
        """Return the depth image the sensor reports for the rendered ``depth_m``."""
        return depth_m

    def on_rgb(self, rgb: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Return the colour image the sensor reports for the rendered ``rgb``."""
        return rgb

    def light_direction(self, direction: np.ndarray) -> np.ndarray:
        """Return the direction of the scene's light."""
        return direction

    def on_camera_pose(self, T_world_camera: np.ndarray) -> np.ndarray:
        """Return where the camera really is, given where the robot's kinematics put it."""
        return T_world_camera

    def on_base_motion(self, delta: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Return the base displacement (dx, dy, dyaw, base frame) executed for ``delta``."""
        return delta

    def on_joint_targets(self, targets: dict[str, float],
                         rng: np.random.Generator) -> dict[str, float]:
        """Return the joint positions reached when ``targets`` are commanded."""
        return targets

    def jaw_arc_radius_m(self) -> float | None:
        """Return the radius of the arc the finger tips follow, or None for straight jaws."""
        return None

    def on_object(self, physics: ObjectPhysics, rng: np.random.Generator) -> ObjectPhysics:
        """Return the physical properties a spawned object really has."""
        return physics

    def latency_s(self, rng: np.random.Generator) -> float:
        """Return the extra seconds before a command starts to act."""
        return 0.0
