"""Fault injection for testing recovery: which fault, in which stage, on which attempt.

A fault is named ``stage.kind`` and fires either on a given attempt at every object
(``grasp.miss@1``: the first grasp of every object misses) or with a probability at every
attempt (``transport.drop:0.3``). Most act in the world (``world/faults.py``), so detection is
tested too; ``perceive.misclassify``, ``control.ik_fail`` and ``plan.no_grasp`` act on the
skill, since the world holds no classifier, solver or planner to spoil.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

STAGES = ("perceive", "choose", "plan", "align", "grasp", "verify", "transport", "drop",
          "return")
WORLD_FAULT_OF = {
    "perceive.empty": ("perceive", "empty_view"),
    "camera.depth_hole": ("perceive", "depth_hole"),
    "grasp.miss": ("grasp", "miss"),
    "grasp.slip": ("verify", "slip"),
    "transport.drop": ("transport", "drop"),
    "control.base_error": ("align", "base_error"),
}
SKILL_FAULT_OF = {
    "perceive.misclassify": "perceive",
    "control.ik_fail": "align",
    "plan.no_grasp": "plan",
}
FAULTS = tuple(WORLD_FAULT_OF) + tuple(SKILL_FAULT_OF) + tuple(f"{s}.timeout" for s in STAGES)

_SPEC = re.compile(r"^(?P<name>[a-z_]+\.[a-z_]+)(?:@(?P<attempt>\d+)|:(?P<p>[0-9.]+))$")


@dataclass(frozen=True)
class FaultSpec:
    """One fault to inject: on attempt ``attempt`` of every object, or with ``probability``."""

    name: str
    attempt: int | None = None
    probability: float | None = None

    @property
    def stage(self) -> str:
        """Return the stage whose attempt the fault spoils."""
        if self.name in WORLD_FAULT_OF:
            return WORLD_FAULT_OF[self.name][0]
        if self.name in SKILL_FAULT_OF:
            return SKILL_FAULT_OF[self.name]
        return self.name.split(".")[0]


def check_fault(name: str, attempt: int | None, probability: float | None) -> str | None:
    """Return what is wrong with a fault's fields, or None."""
    if name not in FAULTS:
        import difflib

        close = difflib.get_close_matches(name, FAULTS, n=1)
        hint = f"did you mean '{close[0]}'? " if close else ""
        return f"unknown fault '{name}'; {hint}known faults: {', '.join(FAULTS)}"
    if (attempt is None) == (probability is None):
        return "give exactly one of 'attempt' (an index from 1) or 'probability' (0 to 1)"
    if attempt is not None and attempt < 1:
        return f"attempt {attempt} must be 1 or more"
    if probability is not None and not 0.0 <= probability <= 1.0:
        return f"probability {probability} must lie in [0, 1]"
    return None


def parse_fault(text: str) -> FaultSpec:
    """Return the FaultSpec written as ``NAME@ATTEMPT`` or ``NAME:PROBABILITY``.

    Raises ValueError saying what is wrong.
    """
    match = _SPEC.match(text.strip())
    if not match:
        raise ValueError(f"cannot read fault '{text}': write NAME@ATTEMPT (grasp.miss@1) or "
                         "NAME:PROBABILITY (transport.drop:0.3)")
    attempt = int(match["attempt"]) if match["attempt"] else None
    probability = float(match["p"]) if match["p"] else None
    problem = check_fault(match["name"], attempt, probability)
    if problem:
        raise ValueError(problem)
    return FaultSpec(match["name"], attempt, probability)


class FaultInjector:
    """Decides, stage attempt by stage attempt, which faults fire; seeded, so repeatable."""

    def __init__(self, faults: tuple[FaultSpec, ...], seed: int) -> None:
        self.faults = faults
        self._rng = np.random.default_rng(seed)
        self.fired: list[tuple[str, int]] = []

    def firing(self, stage: str, attempt: int) -> list[str]:
        """Return the names of the faults that fire on this stage's ``attempt`` (from 1)."""
        names = []
        for fault in self.faults:
            if fault.stage != stage:
                continue
            hit = (fault.attempt == attempt if fault.attempt is not None
                   else self._rng.random() < fault.probability)
            if hit:
                names.append(fault.name)
                self.fired.append((fault.name, attempt))
        return names
