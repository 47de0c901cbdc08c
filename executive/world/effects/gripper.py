"""Effects on the hand: jaws that close late or slowly, a weaker grip, worn finger pads."""

from __future__ import annotations

import numpy as np

from .base import Effect, GripperCommand


class JawDelay(Effect):
    """The jaws start to move late and move slowly: the hand's driver queues commands behind
    the arm's, and a tired motor runs below its rated speed.

    Every jaw command waits ``delay_s`` (+/- ``jitter_s``) before the jaws move, at
    ``speed_scale`` of their speed. Source: gripper drivers on ROS mobile manipulators show
    0.1-0.5 s from command to motion.
    """

    name = "jaw_delay"
    prior = {"delay_s": (0.0, 1.0), "jitter_s": (0.0, 0.2), "speed_scale": (0.2, 1.0)}
    defaults = {"delay_s": 0.3, "jitter_s": 0.05, "speed_scale": 0.6}
    source = __doc__

    def on_gripper(self, command: GripperCommand, rng: np.random.Generator) -> GripperCommand:
        p = self.params
        delay = max(0.0, p["delay_s"] + p["jitter_s"] * rng.standard_normal())
        return command.with_(delay_s=command.delay_s + delay,
                             speed_scale=command.speed_scale * p["speed_scale"])


class GripForce(Effect):
    """The fingers squeeze with less force than rated: a current limit set low, or a worn
    gearbox.

    Scales the jaws' force on every command by ``scale``. Source: the HSR's hand is rated
    for ~30 N of grip; a current limit at half that is a common safety setting.
    """

    name = "grip_force"
    prior = {"scale": (0.2, 1.0)}
    defaults = {"scale": 0.5}
    source = __doc__

    def on_gripper(self, command: GripperCommand, rng: np.random.Generator) -> GripperCommand:
        return command.with_(force_scale=command.force_scale * self.params["scale"])


class PadWear(Effect):
    """Worn or dusty finger pads: the pads' friction is a fraction of new rubber's, so a held
    object slips in the jaws as it is lifted and carried.

    Scales the pads' friction coefficient while they grip by ``scale``. Source: silicone and
    rubber pads lose a third to a half of their friction with dust and wear.
    """

    name = "pad_wear"
    prior = {"scale": (0.2, 1.0)}
    defaults = {"scale": 0.5}
    source = __doc__

    def on_gripper(self, command: GripperCommand, rng: np.random.Generator) -> GripperCommand:
        return command.with_(pad_friction=command.pad_friction * self.params["scale"])
