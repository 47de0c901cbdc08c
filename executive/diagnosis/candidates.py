"""Candidate effects: what "which" tries to explain a gap with.

A candidate is any effect class, built-in or ``module:Class``, with a prior over its parameters;
nothing here knows which effects exist beyond ``BUILTIN``, so an outside lab's effect library
works as candidates unchanged. A candidate's parameters are handled in unit coordinates: each
parameter's prior range mapped onto [0, 1].
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..configfile import ConfigError, Problem
from ..world.effects import BUILTIN, Effect
from ..world.reality import resolve_effect


@dataclass(frozen=True)
class Candidate:
    """One candidate effect: its type name (as a reality file writes it) and class."""

    type_name: str
    cls: type[Effect]

    @property
    def parameters(self) -> tuple[str, ...]:
        """Return the names of the effect's parameters, in the prior's order."""
        return tuple(self.cls.prior)

    @property
    def lows(self) -> np.ndarray:
        return np.array([lo for lo, _ in self.cls.prior.values()], dtype=float)

    @property
    def widths(self) -> np.ndarray:
        """Return each parameter's prior width (what magnitude errors are measured in)."""
        return np.array([hi - lo for lo, hi in self.cls.prior.values()], dtype=float)

    def params(self, unit: np.ndarray) -> dict[str, float]:
        """Return the parameters at unit coordinates ``unit`` (one per parameter, in [0, 1])."""
        values = self.lows + np.clip(np.asarray(unit, dtype=float), 0, 1) * self.widths
        return {name: round(float(v), 6) for name, v in zip(self.parameters, values, strict=True)}

    def unit(self, params: dict[str, float]) -> np.ndarray:
        """Return the unit coordinates of ``params`` (a parameter with no width maps to 0)."""
        values = np.array([params[name] for name in self.parameters], dtype=float)
        widths = np.where(self.widths > 0, self.widths, 1.0)
        return (values - self.lows) / widths


def type_name_of(effect: Effect) -> str:
    """Return how a reality file names ``effect``'s type: its built-in name, or
    ``module:Class``."""
    if BUILTIN.get(effect.name) is type(effect):
        return effect.name
    return f"{type(effect).__module__}:{type(effect).__qualname__}"


def resolve_candidates(spec: str | Sequence[str], where: str = "--candidates") -> list[Candidate]:
    """Return the candidates ``spec`` names: ``all`` (every built-in effect), or names and
    ``module:Class`` paths separated by commas (or given as a list).

    Raises ConfigError with every problem: an unknown name, a module that does not import, a
    class that is no effect or declares no prior.
    """
    names = spec.split(",") if isinstance(spec, str) else list(spec)
    names = [n.strip() for n in names if n.strip()]
    if names == ["all"]:
        names = sorted(BUILTIN)
    found, problems = [], []
    for name in dict.fromkeys(names):
        try:
            cls = resolve_effect(name)
        except LookupError as err:
            problems.append(Problem("<command line>", 0, 0, where, str(err)))
            continue
        if not cls.prior:
            problems.append(Problem("<command line>", 0, 0, where, f"effect '{name}' has no "
                                    "prior: a candidate needs the range of each parameter"))
            continue
        found.append(Candidate(name, cls))
    if not names:
        problems.append(Problem("<command line>", 0, 0, where, "no candidate named"))
    if problems:
        raise ConfigError(problems)
    return found
