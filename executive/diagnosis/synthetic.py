"""A synthetic robot for testing the diagnosis's statistics in seconds: ``SyntheticSimulator``
writes trial records of a four-stage mission (perceive, grasp, verify, transport) from a few
lines of arithmetic, no physics.

It is a fake on purpose. It stands in for the simulator only where what is tested is the
statistics (the quick check suite, the unit tests), never where a figure about the robot is
reported. Its effects are ``Effect`` subclasses with priors, like any plugin, acting through a
hook of the synthetic robot's own (``on_stage``); the diagnosis sees them as ``module:Class``
candidates and knows nothing else of them.

Every stage attempt draws from a stream of its own (seed, object, attempt, stage), and every
effect from streams of its own, so two runs on one seed share all the noise the effects do not
change.
"""

from __future__ import annotations

import zlib
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..record.log_reader import TrialRecord
from ..world.effects import Effect
from ..world.reality import resolve_effect
from .bank import Run
from .sim_logs import SIM_SEED_BASE

STAGES = ["perceive", "grasp", "verify", "transport"]
OBJECTS = 3
MAX_ATTEMPTS = 3
MODULE = __name__


class SyntheticEffect(Effect):
    """An effect of the synthetic robot: ``on_stage`` changes a stage attempt's ``values``
    (its signals, ``p_success`` and ``sim_s``)."""

    def on_stage(self, stage: str, values: dict, rng: np.random.Generator) -> dict:
        return values


class SyntheticTilt(SyntheticEffect):
    name = "synthetic_tilt"
    prior = {"bias_deg": (0.0, 2.0)}

    def on_stage(self, stage, values, rng):
        if stage == "perceive":
            values["floor_tilt_deg"] += self.params["bias_deg"]
        return values


class SyntheticDepthNoise(SyntheticEffect):
    name = "synthetic_depth_noise"
    prior = {"sigma_mm": (0.0, 6.0)}

    def on_stage(self, stage, values, rng):
        if stage == "perceive":
            values["floor_residual_mm"] += 0.6 * self.params["sigma_mm"] * (1 + 0.1 * rng.random())
        return values


class SyntheticLighting(SyntheticEffect):
    name = "synthetic_lighting"
    prior = {"gain": (0.5, 1.5)}
    defaults = {"gain": 1.0}

    def on_stage(self, stage, values, rng):
        if stage == "perceive":
            values["floor_rgb_mean"] = [v * self.params["gain"] for v in values["floor_rgb_mean"]]
        return values


class SyntheticArmBias(SyntheticEffect):
    """A lift height offset drawn once per trial with a random sign: it widens the spread of
    the touch-down height across trials, not its mean."""

    name = "synthetic_arm_bias"
    prior = {"bias_mm": (0.0, 10.0)}

    def reset(self, rng):
        self._sign = float(rng.choice((-1.0, 1.0)))

    def on_stage(self, stage, values, rng):
        if stage == "grasp":
            values["touch_height_mm"] += self._sign * self.params["bias_mm"]
        return values


class SyntheticPadWear(SyntheticEffect):
    name = "synthetic_pad_wear"
    prior = {"scale": (0.2, 1.0)}
    defaults = {"scale": 1.0}

    def on_stage(self, stage, values, rng):
        if stage == "transport":
            loss = 1.0 - self.params["scale"]
            values["p_success"] *= 1.0 - 0.9 * loss
            values["leg_widths_mm"][1] -= 4.0 * loss
        return values


class SyntheticJawDelay(SyntheticEffect):
    name = "synthetic_jaw_delay"
    prior = {"delay_s": (0.0, 1.0)}

    def on_stage(self, stage, values, rng):
        if stage == "grasp":
            values["sim_s"] += self.params["delay_s"]
        return values


class SyntheticDrift(SyntheticEffect):
    name = "synthetic_drift"
    prior = {"mm_per_leg": (0.0, 20.0)}

    def on_stage(self, stage, values, rng):
        if stage == "transport":
            values["lane_fix_residual_mm"][0] += self.params["mm_per_leg"]
        return values


class SyntheticHeavyObjects(SyntheticEffect):
    name = "synthetic_heavy_objects"
    prior = {"extra_kg": (0.0, 0.5)}

    def on_stage(self, stage, values, rng):
        if stage == "verify":
            values["p_success"] *= 1.0 - self.params["extra_kg"]
            values["hold_width_mm"] -= 3.0 * self.params["extra_kg"]
        return values


class SyntheticGlare(SyntheticEffect):
    """Outside the synthetic library: glare that hides depth in the middle of the image and
    makes the seen width wider."""

    name = "synthetic_glare"
    prior = {"strength": (0.0, 1.0)}

    def on_stage(self, stage, values, rng):
        if stage == "perceive":
            values["central_hole_fraction"] += 0.2 * self.params["strength"]
        if stage == "grasp":
            values["seen_width_mm"] += 6.0 * self.params["strength"]
        return values


LIBRARY = [SyntheticTilt, SyntheticDepthNoise, SyntheticLighting, SyntheticArmBias,
           SyntheticPadWear, SyntheticJawDelay, SyntheticDrift, SyntheticHeavyObjects]
"""The synthetic candidates (``SyntheticGlare`` stays outside, for out-of-library cases)."""
STAGE_OF = {"synthetic_tilt": "perceive", "synthetic_depth_noise": "perceive",
            "synthetic_lighting": "perceive", "synthetic_arm_bias": "grasp",
            "synthetic_pad_wear": "transport", "synthetic_jaw_delay": "grasp",
            "synthetic_drift": "transport", "synthetic_heavy_objects": "verify",
            "synthetic_glare": "perceive"}


def type_name(cls: type[Effect]) -> str:
    """Return the ``module:Class`` name of a synthetic effect."""
    return f"{MODULE}:{cls.__name__}"


class SyntheticSimulator:
    """Trials of the synthetic robot; ``sim_effects`` (type, params) are the sim's own
    effects, which a run's extras replace (same type) or join."""

    def __init__(self, sim_effects: Sequence[tuple[str, dict]] = ()) -> None:
        self.sim_effects = [(t, dict(p)) for t, p in sim_effects]

    def plain(self, trials: int) -> tuple[list[TrialRecord], list[int]]:
        """Return the plain sim's trials on seeds from SIM_SEED_BASE, and the seeds."""
        seeds = [SIM_SEED_BASE + i for i in range(trials)]
        return self.simulate([((), s) for s in seeds]), seeds

    def simulate(self, runs: Sequence[Run], label: str = "") -> list[TrialRecord]:
        """Return one trial per run."""
        return [self.trial(extras, seed, index) for index, (extras, seed) in enumerate(runs)]

    def trial(self, extras, seed: int, index: int = 0) -> TrialRecord:
        """Return the trial of one run: the sim's effects with ``extras``, on ``seed``."""
        effects = dict(self.sim_effects)
        for name, params in extras:
            effects[name] = dict(params)
        made = []
        for name, params in effects.items():
            effect = resolve_effect(name)(**params)
            key = zlib.crc32(name.encode())
            effect.reset(_stream(seed, 1, key, 0))
            made.append((effect, _stream(seed, 1, key, 1)))
        scene = _stream(seed, 0)
        trial_tilt = 0.05 * scene.standard_normal()
        widths = scene.uniform(20, 60, OBJECTS)
        records = []
        for obj in range(OBJECTS):
            for attempt in range(MAX_ATTEMPTS):
                chain_ok = True
                for k, stage in enumerate(STAGES):
                    rng = _stream(seed, 2, obj, attempt, k)
                    values = _nominal(stage, rng, trial_tilt, widths[obj])
                    for effect, stream in made:
                        values = effect.on_stage(stage, values, stream)
                    ok = bool(rng.random() < values.pop("p_success"))
                    sim_s = values.pop("sim_s")
                    records.append({"type": "stage", "stage": stage, "object": obj + 1,
                                    "attempt": attempt + 1,
                                    "outcome": "success" if ok else "failure",
                                    "sim_s": sim_s, "signals": values})
                    if not ok:
                        chain_ok = False
                        break
                if chain_ok:
                    break
        header = {"schema": "executive.trial_log/2", "mission": "synthetic",
                  "objects": OBJECTS, "stages": STAGES}
        return TrialRecord(Path(f"synthetic_{index:04d}.jsonl"), header, list(STAGES), records)


def _stream(seed: int, *key: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=key))


def _nominal(stage: str, rng: np.random.Generator, trial_tilt: float, width: float) -> dict:
    n = rng.standard_normal
    if stage == "perceive":
        return {"p_success": 0.98, "sim_s": 2.0 + 0.1 * n(),
                "floor_tilt_deg": 0.3 + trial_tilt + 0.02 * n(),
                "floor_residual_mm": 1.0 + 0.1 * n(), "central_hole_fraction": 0.02 + 0.005 * n(),
                "floor_rgb_mean": [180 + 2 * n(), 176 + 2 * n(), 170 + 2 * n()]}
    if stage == "grasp":
        return {"p_success": 0.9, "sim_s": 6.5 + 0.3 * n(), "seen_width_mm": width + n(),
                "touch_height_mm": 1.0 * n(), "close_width_mm": width - 2 + n()}
    if stage == "verify":
        return {"p_success": 0.97, "sim_s": 8.8 + 0.05 * n(), "hold_width_mm": width - 2 + n()}
    return {"p_success": 0.97, "sim_s": 16 + n(),
            "leg_widths_mm": [width - 2 + n(), width - 2 + n()],
            "lane_fix_residual_mm": [3 * n(), 3 * n()]}
