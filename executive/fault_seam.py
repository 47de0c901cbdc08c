"""The one seam where injected faults are armed, stage attempt by stage attempt.

``FaultSeam.arm(stage, object_index)`` counts the stage's runs on the object, asks the
``FaultInjector`` which faults fire on this run, and arms each where it acts:

- world faults (``perceive.empty``, ``grasp.miss``, ``STAGE.timeout``, ...) in the world, through
  its ``FaultSwitch``, so that the skill meets the fault and its detection is tested too;
- skill faults, which spoil a result no world holds (a classifier's labels, an IK solver's
  answer), here, as hooks the stage meets at a named point: ``start`` before its skill runs,
  ``result`` on the skill's result.

``disarm()`` ends the attempt for the world: world faults that did not act are dropped. A skill
fault waits for its stage to reach its point, on a later attempt if this one failed before.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NoReturn, Protocol

from .faults import WORLD_FAULT_OF, FaultInjector
from .robot.site import CLASSES
from .skills.failures import SkillFailure
from .skills.stages.perceive import Scene


class FaultSwitch(Protocol):
    """Where world faults are armed: the simulated world's ``faults``."""

    def arm(self, fault: str) -> None:
        """Arm a world fault; it acts the next time the world does what it spoils."""
        ...

    def clear(self) -> None:
        """Disarm every world fault."""
        ...


def _misclassify(scene: Scene) -> Scene:
    """Shift every label of a survey, and its class probabilities, to the next class: the
    view is as sure of the wrong class as it was of its own."""
    wrong = tuple(d.with_label(CLASSES[(CLASSES.index(d.label) + 1) % len(CLASSES)],
                               d.confidence, _shifted(d.posterior)) for d in scene.detections)
    return Scene(wrong, scene.observation)


def _shifted(posterior: tuple[float, ...] | None) -> tuple[float, ...] | None:
    """Return the class probabilities moved one class on (the classifier's order is CLASSES')."""
    return None if posterior is None else (posterior[-1], *posterior[:-1])


def _no_ik_solution(_: object) -> NoReturn:
    raise SkillFailure("control.ik_fail", "no joint solution reaches the grasp (injected fault)")


def _no_grasp(_: object) -> NoReturn:
    raise SkillFailure("plan.no_grasp", "the planner found no grasp on the object "
                                        "(injected fault)")


SKILL_FAULTS: dict[str, tuple[str, Callable[[Any], Any]]] = {
    "perceive.misclassify": ("result", _misclassify),
    "control.ik_fail": ("start", _no_ik_solution),
    "plan.no_grasp": ("start", _no_grasp),
}
"""Skill fault -> the point of its stage where it acts, and what it does there."""


class FaultSeam:
    """Arms the faults of a mission: world faults in the world, skill faults as hooks."""

    def __init__(self, injector: FaultInjector, world: FaultSwitch) -> None:
        self.injector = injector
        self.world = world
        self.stage_runs: dict[tuple[int, str], int] = {}
        """How many times each stage has run on each object (by object index)."""
        self._armed: dict[str, tuple[str, Callable[[Any], Any]]] = {}
        """Stage -> the point where its armed skill fault acts, and the fault's hook."""

    def arm(self, stage: str, object_index: int) -> list[str]:
        """Arm the faults that fire on this run of ``stage`` on the object; return their names.

        Faults count a stage's runs on the current object: ``grasp.miss@1`` spoils the first
        grasp of every object, ``perceive.empty@1`` its first look.
        """
        runs = (object_index, stage)
        self.stage_runs[runs] = self.stage_runs.get(runs, 0) + 1
        fired = self.injector.firing(stage, self.stage_runs[runs])
        for name in fired:
            if name in WORLD_FAULT_OF:
                self.world.arm(WORLD_FAULT_OF[name][1])
            elif name.endswith(".timeout"):
                self.world.arm("stall")
            else:
                self._armed[stage] = SKILL_FAULTS[name]
        return fired

    def at(self, stage: str, point: str, value: Any = None) -> Any:
        """Return ``value`` as the skill fault armed for ``stage`` at ``point`` leaves it
        (once), or as it is. Raises the SkillFailure a fault stands for."""
        armed = self._armed.get(stage)
        if armed is None or armed[0] != point:
            return value
        del self._armed[stage]
        return armed[1](value)

    def disarm(self) -> None:
        """Drop the world faults that did not act in the attempt."""
        self.world.clear()
