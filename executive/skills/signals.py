"""Signals: the numbers a stage observed on its way, by name, for the trial log.

A stage hands its skill a ``Signals``; the skill notes what the robot observed as it worked
(a floor fit's residual, the height at which the wrist sensor stopped a descent, the jaw width
at close), and the stage writes them to the record's ``signals``, on success and on failure
alike: a failed attempt's signals are often the ones that tell sim from real. Every name and
unit is documented in docs/trial_log.md.
"""

from __future__ import annotations

import numpy as np


class Signals:
    """Named observations of one stage attempt; ``values`` holds them as plain numbers and
    lists, rounded to what the sensors resolve."""

    def __init__(self) -> None:
        self.values: dict[str, object] = {}

    def note(self, name: str, value: object, digits: int = 4) -> None:
        """Record ``value`` (a number, or an array or list of them) under ``name``."""
        self.values[name] = _rounded(value, digits)


class DiscardedSignals(Signals):
    """Signals nobody records: what a skill notes when it is called outside a stage."""

    def note(self, name: str, value: object, digits: int = 4) -> None:
        """Do nothing."""


DISCARD = DiscardedSignals()


def _rounded(value: object, digits: int) -> object:
    if isinstance(value, np.ndarray | list | tuple):
        return [_rounded(v, digits) for v in value]
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    return round(float(value), digits)
