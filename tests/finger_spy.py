"""A spy on the finger motors, shared by the tests of the grip force."""

from __future__ import annotations


def finger_force_scales(world) -> list[float]:
    """Return a list that fills, from now on, with the force scale of every command the
    world's robot gives its fingers (the real command still goes through)."""
    scales: list[float] = []
    hold = world.robot.hold

    def spying_hold(targets, force_scale=1.0, velocity_scale=1.0):
        if "finger_l" in targets:
            scales.append(force_scale)
        hold(targets, force_scale, velocity_scale)

    world.robot.hold = spying_hold
    return scales
