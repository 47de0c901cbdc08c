"""Faults injected into the world on purpose, to test that failures are detected and recovered.

Each fault, once armed, acts the next time the world does the thing it spoils, then disarms:

- ``empty_view``: the next frame is rendered with every object out of sight;
- ``depth_hole``: the next frame loses its depth over the central half of the image;
- ``miss``: the next closing of the jaws happens 6 cm above where the hand was sent;
- ``slip``: the next lift of a held object makes it slippery, and it slides out;
- ``drop``: the next base motion with an object held makes it slippery on the way;
- ``base_error``: the next base motion lands 8 cm to the side of where odometry says;
- ``stall``: the next motion command is held up for ``STALL_S`` seconds.
"""

from __future__ import annotations

from dataclasses import dataclass, field

WORLD_FAULTS = ("empty_view", "depth_hole", "miss", "slip", "drop", "base_error", "stall")
STALL_S = 600.0
SLIPPERY_FRICTION = 0.02
MISS_RAISE_M = 0.06
BASE_ERROR_M = 0.08


@dataclass
class WorldFaults:
    """The faults armed in one world; the world consumes each when it acts."""

    armed: set[str] = field(default_factory=set)
    fired: list[str] = field(default_factory=list)

    def arm(self, fault: str) -> None:
        """Arm ``fault`` (one of WORLD_FAULTS). Raises ValueError for an unknown fault."""
        if fault not in WORLD_FAULTS:
            raise ValueError(f"unknown world fault '{fault}'; expected one of {WORLD_FAULTS}")
        self.armed.add(fault)

    def take(self, fault: str) -> bool:
        """Return True (and disarm it) when ``fault`` is armed."""
        if fault in self.armed:
            self.armed.discard(fault)
            self.fired.append(fault)
            return True
        return False

    def clear(self) -> None:
        """Disarm everything."""
        self.armed.clear()
