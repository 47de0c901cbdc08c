"""A reality: an ordered set of effects, loaded from a reality file, applied by the world.

A reality file lists effects by built-in name or by ``module:Class``::

    effects:
      - type: depth_noise
        params: {sigma_center_mm: 2.0, sigma_corner_mm: 10.0}
      - type: mypackage.effects:Glare
        params: {gain: 1.3}

A ``module:Class`` effect imports its module, which runs its code: a reality file from
elsewhere is code from elsewhere. ``EXECUTIVE_NO_PLUGINS=1`` (or ``executive --no-plugins``,
which sets it for the command and the processes it starts) refuses them, each a located
problem, before anything is imported; ``plugin_modules`` lists what a file would import.
"""

from __future__ import annotations

import importlib
import math
import numbers
import os
import zlib
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..configfile import (
    ConfigError,
    Node,
    Problem,
    describe,
    expect_mapping,
    expect_number,
    is_file,
    load,
    shown,
    suggest,
)
from ..configfile import unknown_keys as _unknown_keys
from ..robot.camera import Intrinsics
from .effects import BUILTIN, Effect, ObjectPhysics
from .effects.base import BaseStep, GripperCommand, HeadState, JointCommand

STREAMS = ("reset", "depth", "rgb", "base", "joints", "latency", "gripper", "object")
"""Each effect's random streams, one per kind of hook."""
EFFECT_STREAMS_KEY = 1
"""Spawn key of the effects' streams under the world's seed (the world's own are under 0)."""


def effect_streams(seed: int, key: str, rank: int) -> dict[str, np.random.Generator]:
    """Return the random streams (one per STREAMS) of the effect called ``key``, the ``rank``-th
    of that name, in a world of ``seed``: the same for the same three, whatever else acts."""
    name_key = zlib.crc32(key.encode())
    return {purpose: np.random.default_rng(np.random.SeedSequence(
                seed, spawn_key=(EFFECT_STREAMS_KEY, name_key, rank, i)))
            for i, purpose in enumerate(STREAMS)}


class Reality:
    """Effects applied in order; an empty Reality is the nominal simulation.

    ``reset(seed)`` starts an episode: it gives every effect its own random streams and lets it
    draw its per-episode values; the hooks below then draw from those streams alone.
    """

    def __init__(self, effects: Sequence[Effect] = ()) -> None:
        self.effects = tuple(effects)
        self.reset(0)

    def __repr__(self) -> str:
        return f"Reality({', '.join(map(repr, self.effects))})"

    @property
    def names(self) -> tuple[str, ...]:
        """Return the effects' names, in order."""
        return tuple(e.name or type(e).__name__ for e in self.effects)

    def reset(self, seed: int) -> None:
        """Start an episode of world ``seed``: derive every effect's streams from the seed and
        the effect's name and rank among effects of that name, then reset it."""
        ranks: dict[str, int] = {}
        self._streams = []
        for key in self.names:
            rank = ranks[key] = ranks.get(key, -1) + 1
            self._streams.append(effect_streams(int(seed), key, rank))
        for effect, streams in zip(self.effects, self._streams, strict=True):
            effect.reset(streams["reset"])

    def _each(self, purpose: str):
        return ((e, s[purpose]) for e, s in zip(self.effects, self._streams, strict=True))

    def depth(self, depth_m: np.ndarray, k: Intrinsics) -> np.ndarray:
        for e, rng in self._each("depth"):
            depth_m = e.on_depth(depth_m, k, rng)
        return depth_m

    def rgb(self, rgb: np.ndarray) -> np.ndarray:
        for e, rng in self._each("rgb"):
            rgb = e.on_rgb(rgb, rng)
        return rgb

    def light_direction(self, direction: np.ndarray) -> np.ndarray:
        for e in self.effects:
            direction = e.light_direction(direction)
        return direction

    def camera_pose(self, T_world_camera: np.ndarray, head: HeadState) -> np.ndarray:
        for e in self.effects:
            T_world_camera = e.on_camera(T_world_camera, head)
        return T_world_camera

    def base_motion(self, delta: np.ndarray) -> np.ndarray:
        for e, rng in self._each("base"):
            delta = e.on_base_motion(delta, rng)
        return delta

    @property
    def acts_along_path(self) -> bool:
        """Return whether any effect acts on the base's path step by step (``on_base_step``)."""
        return any(type(e).on_base_step is not Effect.on_base_step for e in self.effects)

    def base_step(self, step: BaseStep) -> np.ndarray:
        increment = step.increment
        for e, rng in self._each("base"):
            increment = np.asarray(e.on_base_step(replace(step, increment=increment), rng),
                                   dtype=float)
        return increment

    def joint_command(self, command: JointCommand) -> dict[str, float]:
        for e, rng in self._each("joints"):
            command = replace(command, settle=e.on_joint_command(command, rng))
        return dict(command.settle)

    def gripper(self, command: GripperCommand) -> GripperCommand:
        for e, rng in self._each("gripper"):
            command = e.on_gripper(command, rng)
        return command

    def jaw_arc_radius_m(self) -> float | None:
        radii = [r for e in self.effects if (r := e.jaw_arc_radius_m()) is not None]
        return radii[-1] if radii else None

    def jaw_arc_neutral_m(self) -> float:
        for e in reversed(self.effects):
            if e.jaw_arc_radius_m() is not None and "neutral_width_mm" in e.params:
                return 0.5e-3 * e.params["neutral_width_mm"]
        return 0.035

    def object_physics(self, physics: ObjectPhysics) -> ObjectPhysics:
        for e, rng in self._each("object"):
            physics = e.on_object(physics, rng)
        return physics

    def latency_s(self, command: str) -> float:
        """Return the seconds before a ``command`` (one of ``effects.COMMANDS``) acts."""
        return sum(e.command_latency_s(command, rng) for e, rng in self._each("latency"))


NOMINAL = Reality()


NO_PLUGINS_ENV = "EXECUTIVE_NO_PLUGINS"
"""The environment variable that refuses plugin effects: set to 1 (anything but empty, 0, false,
no or off)."""
_ALLOWING = ("", "0", "false", "no", "off")


def plugins_refused() -> bool:
    """Return whether plugin (``module:Class``) effects are refused now: whether
    NO_PLUGINS_ENV is set to anything but empty, 0, false, no or off. Never fails."""
    return os.environ.get(NO_PLUGINS_ENV, "").strip().lower() not in _ALLOWING


@contextmanager
def refusing_plugins(refuse: bool = True) -> Iterator[None]:
    """Refuse plugin effects inside the ``with`` block, in this process and in every process
    started from it (NO_PLUGINS_ENV is set to 1, then put back as it was); with ``refuse``
    False, change nothing."""
    if not refuse:
        yield
        return
    before = os.environ.get(NO_PLUGINS_ENV)
    os.environ[NO_PLUGINS_ENV] = "1"
    try:
        yield
    finally:
        if before is None:
            os.environ.pop(NO_PLUGINS_ENV, None)
        else:
            os.environ[NO_PLUGINS_ENV] = before


def plugin_module(type_name: str) -> str | None:
    """Return the module an effect ``type`` would import: the ``module`` of a well-formed
    ``module:Class``, or None for a built-in name or a malformed one (which imports nothing).
    Never fails, never imports."""
    module_name, colon, class_name = type_name.partition(":")
    if not colon or not class_name.isidentifier() \
            or not all(part.isidentifier() for part in module_name.split(".")):
        return None
    return module_name


def resolve_effect(type_name: str) -> type[Effect]:
    """Return the effect class named by a built-in name or ``module:Class``.

    Raises LookupError saying what was not found or what is wrong: a name that is no module
    path, a plugin while plugins are refused (``plugins_refused``; nothing is imported), a
    module whose import fails (any exception, a SyntaxError, even ``sys.exit``; only
    KeyboardInterrupt goes through), a class that is no Effect subclass (or is Effect itself)
    or whose ``name``, ``prior`` or ``defaults`` are malformed.
    """
    if ":" not in type_name:
        if type_name not in BUILTIN:
            close = suggest(type_name, BUILTIN)
            hint = f"did you mean '{close}'? " if close else ""
            raise LookupError(f"unknown effect {shown(type_name)}; {hint}built-in effects are "
                              f"{sorted(BUILTIN)}, or give 'module:Class'")
        return BUILTIN[type_name]
    module_name = plugin_module(type_name)
    if module_name is None:
        raise LookupError(f"{shown(type_name)} is not a 'module:Class' name: give an absolute "
                          "module path and a class name, as in 'mypackage.effects:Glare'")
    if plugins_refused():
        raise LookupError(f"plugin effects are refused ({NO_PLUGINS_ENV} / --no-plugins): "
                          f"would import module {module_name}")
    class_name = type_name.partition(":")[2]
    module = _import(module_name)
    try:
        cls = getattr(module, class_name, None)
    except Exception as err:  # a module-level __getattr__ that fails
        raise LookupError(f"cannot read '{class_name}' in module '{module_name}': "
                          f"{type(err).__name__}: {err}") from None
    if not (isinstance(cls, type) and issubclass(cls, Effect)) or cls is Effect:
        raise LookupError(f"'{class_name}' in module '{module_name}' is not an Effect subclass")
    wrong = effect_class_problem(cls)
    if wrong:
        raise LookupError(f"effect class '{type_name}' {wrong}")
    return cls


def _import(module_name: str) -> object:
    """Return the module ``module_name``, imported.

    Raises LookupError for any failure of the import, the module's own code included.
    """
    try:
        return importlib.import_module(module_name)
    except ImportError as err:
        raise LookupError(f"cannot import module '{module_name}': {err}") from None
    except KeyboardInterrupt:
        raise
    except SystemExit as err:
        raise LookupError(f"module '{module_name}' called sys.exit({err.code!r}) as it was "
                          "imported") from None
    except BaseException as err:  # the module's own code failed: report it, do not crash
        raise LookupError(f"importing module '{module_name}' failed: "
                          f"{type(err).__name__}: {err}") from None


def effect_class_problem(cls: type[Effect]) -> str | None:
    """Return what is wrong with an effect class's declarations, or None: ``name`` must be
    text, ``prior`` a mapping of parameter names to (lo, hi) pairs of finite numbers with
    lo <= hi, and ``defaults`` a mapping of some of those names to numbers."""
    if not isinstance(cls.name, str):
        return f"has a name that is not text: {describe(cls.name)}"
    prior, defaults = cls.prior, cls.defaults
    if not isinstance(prior, dict):
        return f"has a prior that is not a mapping of parameter ranges: {describe(prior)}"
    for key, bounds in prior.items():
        if not isinstance(key, str):
            return f"has a prior parameter name that is not text: {describe(key)}"
        if not (isinstance(bounds, tuple | list) and len(bounds) == 2
                and all(_finite(b) for b in bounds) and bounds[0] <= bounds[1]):
            return (f"has a malformed prior for '{key}': {describe(bounds)}; expected "
                    "(lo, hi), two numbers with lo <= hi")
    if not isinstance(defaults, dict):
        return f"has defaults that are not a mapping: {describe(defaults)}"
    for key, value in defaults.items():
        if key not in prior or not _finite(value):
            return (f"has a malformed default {describe(key)}: {describe(value)}; expected a "
                    "number for a parameter of the prior")
    return None


def _finite(value: object) -> bool:
    """Return whether ``value`` is a finite real number (not a bool)."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool) \
        and math.isfinite(value)


def parse_effects(node: Node) -> tuple[list[Effect], list[Problem]]:
    """Return the effects listed under a sequence node, and every problem found in it."""
    if not isinstance(node.value, list):
        return [], [node.problem("expected a list of effects")]
    effects, problems = [], []
    for item in node.value:
        effect, found = _parse_effect(item)
        problems += found
        if effect is not None:
            effects.append(effect)
    return effects, problems


def _parse_effect(item: Node) -> tuple[Effect | None, list[Problem]]:
    problems = expect_mapping(item)
    if problems:
        return None, problems
    fields: dict[str, Node] = item.value  # type: ignore[assignment]
    problems += _unknown_keys(item, ("type", "params"))
    if "type" not in fields:
        return None, problems + [item.problem("missing required key 'type'")]
    type_node = fields["type"]
    if not isinstance(type_node.value, str):
        return None, problems + [type_node.problem(
            f"expected an effect name or 'module:Class', got {describe(type_node.value)}")]
    try:
        cls = resolve_effect(type_node.value)
    except LookupError as err:
        return None, problems + [type_node.problem(str(err))]
    params_node = fields.get("params")
    params: dict[str, float] = {}
    if params_node is not None:
        if not isinstance(params_node.value, dict):
            return None, problems + [params_node.problem("expected a mapping of parameters")]
        problems += _unknown_keys(params_node, cls.prior)
        for key, value in params_node.value.items():
            if key in cls.prior:
                lo, hi = cls.prior[key]
                found = expect_number(value, lo, hi, range_name="prior range")
                problems += found
                if not found:
                    params[key] = float(value.value)
    if problems:
        return None, problems
    return _make(cls, params, type_node)


def _make(cls: type[Effect], params: dict[str, float],
          type_node: Node) -> tuple[Effect | None, list[Problem]]:
    """Return the effect ``cls(**params)``, reset once to check it, or None and the problem
    (at ``type_node``) when its construction or reset raises."""
    try:
        effect = cls(**params)
        if cls not in BUILTIN.values():
            effect.reset(np.random.default_rng(0))
    except KeyboardInterrupt:
        raise
    except BaseException as err:  # an outside effect's own code failed: report it
        return None, [type_node.problem(f"effect '{type_node.value}' failed as it was made: "
                                        f"{type(err).__name__}: {err}")]
    return effect, []


def load_reality(paths: str | Path | Iterable[str | Path]) -> Reality:
    """Return the Reality described by one or more reality files, effects in file order.

    Raises ConfigError with every problem found in every file.
    """
    paths = [paths] if isinstance(paths, str | Path) else list(paths)
    effects: list[Effect] = []
    problems: list[Problem] = []
    for path in paths:
        try:
            root = load(path)
        except ConfigError as err:
            problems += err.problems
            continue
        found = expect_mapping(root)
        if not found:
            found = _unknown_keys(root, ("effects", "description"))
            if "effects" in root.value:  # type: ignore[operator]
                parsed, more = parse_effects(root.value["effects"])  # type: ignore[index]
                effects += parsed
                found += more
            else:
                found.append(root.problem("missing required key 'effects'"))
        problems += found
    if problems:
        raise ConfigError(problems)
    return Reality(effects)


@dataclass(frozen=True)
class PluginUse:
    """A ``module:Class`` effect in a reality file: the module it imports, and where."""

    module: str
    type_name: str
    file: str
    line: int
    column: int

    def __str__(self) -> str:
        return f"{self.file}:{self.line}"


def plugin_modules(paths: str | Path | Iterable[str | Path]) -> list[PluginUse]:
    """Return the plugin effects that the reality files ``paths`` name, in file order: each
    module that loading them would import (built-in effects import nothing), with where.

    Imports nothing and never fails: a file that cannot be read or is no valid YAML adds
    nothing, and an entry that is malformed is passed over (``load_reality`` reports both).
    """
    paths = [paths] if isinstance(paths, str | Path) else list(paths)
    uses = []
    for path in paths:
        try:
            root = load(path)
        except ConfigError:
            continue
        effects = root.value.get("effects") if isinstance(root.value, dict) else None
        if effects is None or not isinstance(effects.value, list):
            continue
        for item in effects.value:
            type_node = item.value.get("type") if isinstance(item.value, dict) else None
            if type_node is None or not isinstance(type_node.value, str):
                continue
            module = plugin_module(type_node.value)
            if module is not None:
                uses.append(PluginUse(module, type_node.value, type_node.file, type_node.line,
                                      type_node.column))
    return uses


REALITIES_DIR = Path(__file__).resolve().parent.parent / "realities"


def reality_path(name_or_path: str) -> Path:
    """Return the file of a packaged reality (``hsr``, ``workshop``) or the path given."""
    packaged = REALITIES_DIR / f"{name_or_path}.yaml"
    return packaged if is_file(packaged) else Path(name_or_path)


def packaged_realities() -> list[str]:
    """Return the names of the realities shipped with the package."""
    return sorted(f.stem for f in REALITIES_DIR.glob("*.yaml"))
