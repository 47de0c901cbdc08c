"""Effects on contact: the jaws' arc, friction, object mass and centre of mass."""

from __future__ import annotations

import numpy as np

from .base import Effect, ObjectPhysics


class JawArc(Effect):
    """The HSR's fingers pivot, so their tips follow an arc as the jaws close.

    The tips are lowest at ``neutral_width_mm`` and rise by r - sqrt(r^2 - d^2) for a finger
    ``d`` away from its neutral position. Source: the HSR's hand (Dex-Net MM Sect. III: "an
    angular jaw gripper - meaning the jaws close along an arc").
    """

    name = "jaw_arc"
    prior = {"radius_mm": (60.0, 200.0), "neutral_width_mm": (0.0, 135.0)}
    defaults = {"radius_mm": 100.0, "neutral_width_mm": 70.0}
    source = __doc__

    def jaw_arc_radius_m(self) -> float | None:
        return 1e-3 * self.params["radius_mm"]


class FrictionScale(Effect):
    """Real surfaces grip differently from the modelled coefficients: one scale for all objects.

    Source: dusty workshop floors and oily parts; measured coefficients vary by +/-40 %.
    """

    name = "friction_scale"
    prior = {"scale": (0.4, 1.5)}
    defaults = {"scale": 0.7}
    source = __doc__

    def on_object(self, physics: ObjectPhysics, rng: np.random.Generator) -> ObjectPhysics:
        return physics.with_(friction=physics.friction * self.params["scale"])


class ObjectMass(Effect):
    """Objects are heavier or lighter than modelled, with their centre of mass moved.

    Source: catalogue masses are nominal; hollow or filled parts differ by tens of percent,
    and a screwdriver's mass sits in its handle (Dex-Net MM Fig. 8).
    """

    name = "object_mass"
    prior = {"scale_sigma": (0.0, 0.5), "com_offset_mm": (0.0, 30.0)}
    defaults = {"scale_sigma": 0.2, "com_offset_mm": 10.0}
    source = __doc__

    def on_object(self, physics: ObjectPhysics, rng: np.random.Generator) -> ObjectPhysics:
        scale = float(np.clip(1.0 + self.params["scale_sigma"] * rng.standard_normal(), 0.3, 3.0))
        offset = 1e-3 * self.params["com_offset_mm"] * rng.uniform(-1, 1, size=3) * (1, 1, 0.3)
        return physics.with_(mass_kg=physics.mass_kg * scale, com_offset_m=tuple(offset))
