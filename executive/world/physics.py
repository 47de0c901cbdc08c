"""Physics and time: the pybullet client's set-up, the fixed step, hooks after each step and
the deadline on the robot's clock."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import pybullet as p

from ..robot.errors import DeadlineExceeded

if TYPE_CHECKING:
    from .world import World

TIME_STEP_S = 1.0 / 240.0
SOLVER_ITERATIONS = 100
"""Fewer let a held object creep out of the jaws (30 cost 0.6 objects a trial over 5 seeds)."""
GRIP_SOLVER_ITERATIONS = 300
"""While the jaws close, and while they hold a light part (LIGHT_PART_KG): at 100, parts of
3-10 g pivoted between the pads as the base turned with them, and slipped in the lift (200 let
the 3 g clip fall 6 times in 24 runs, 300 only while the base moved let 5 parts fall). Only
then, since the solver's cost grows with its iterations; the iterative solver converges the
more slowly the lighter a body pressed between heavier ones."""
LIGHT_PART_KG = 0.05
ARC_UPDATE_STEPS = 4
"""The jaw arc's targets follow the fingers at 60 Hz."""


def connect(gui: bool = False) -> int:
    """Return a new pybullet client (a window with ``gui``) with gravity, the fixed step and
    the solver set, its broad phase deterministic."""
    client = p.connect(p.GUI if gui else p.DIRECT)
    p.setGravity(0, 0, -9.81, physicsClientId=client)
    p.setPhysicsEngineParameter(
        fixedTimeStep=TIME_STEP_S, numSolverIterations=SOLVER_ITERATIONS,
        deterministicOverlappingPairs=1, physicsClientId=client)
    return client


class Physics:
    """The world's clock: fixed physics steps, the hooks called after each, a deadline.

    Mixed into World, which sets the attributes below; the jaw arc is driven from
    ``Gripper._drive_jaw_arc``.
    """

    client: int
    time_s: float
    steps: int
    deadline_s: float | None
    _arc_radius: float | None
    _step_hooks: list[Callable[[World], None]]

    def step(self, n: int = 1) -> None:
        """Advance physics by ``n`` fixed steps.

        Raises DeadlineExceeded when the clock passes ``deadline_s`` (if set).
        """
        for _ in range(n):
            if self.deadline_s is not None and self.time_s > self.deadline_s:
                raise DeadlineExceeded(f"the robot's clock passed {self.deadline_s:.1f} s")
            if self._arc_radius is not None and self.steps % ARC_UPDATE_STEPS == 0:
                self._drive_jaw_arc()
            p.stepSimulation(physicsClientId=self.client)
            self.steps += 1
            self.time_s = self.steps * TIME_STEP_S
            for hook in self._step_hooks:
                hook(self)

    def set_solver_iterations(self, iterations: int) -> None:
        """Run the contact solver for ``iterations`` from the next step on."""
        p.setPhysicsEngineParameter(numSolverIterations=iterations, physicsClientId=self.client)

    def wait(self, seconds: float) -> None:
        """Advance physics by ``seconds`` of simulated time."""
        self.step(max(0, round(seconds / TIME_STEP_S)))

    def settle(self, seconds: float = 1.0) -> None:
        """Let dropped objects come to rest."""
        self.wait(seconds)

    def add_step_hook(self, hook: Callable[[World], None]) -> Callable[[], None]:
        """Call ``hook(world)`` after every physics step; return a function that removes it."""
        self._step_hooks.append(hook)
        return lambda: self._step_hooks.remove(hook)
