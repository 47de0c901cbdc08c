"""Bad command-line flags for every command, shared by the property tests and ``make fuzz``.

``flags()`` lists every flag of every command (walking ``build_parser``) with its kind: a count,
a seed, a float, a choice, an input file or folder, an output file or folder, a list of names.
``bad_values(kind, place)`` draws values that are wrong for that kind (negative, zero, NaN, text,
huge, a missing file, a folder instead of a file...). ``run_cli`` runs the command line in this
process under ``nothing_starts``, which turns any attempt to build a world, start a process pool,
reach a Ray cluster or serve the labelling page into ``Started``: a bad flag must be refused
before any of that.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import io
import json
import pkgutil
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from unittest import mock

import cv2
import numpy as np
from hypothesis import strategies as st

from executive.cli import build_parser, main
from executive.record.trial_log import SCHEMA

ROOT = Path(__file__).resolve().parent.parent
MISSION = str(ROOT / "guard" / "missions" / "two_objects.yaml")
"""A valid mission: the smallest packaged one."""
INTRINSICS = "537.49,536.6,319.97,244.55"


class Started(Exception):
    """A command started work (a world, a pool, a cluster, a server) it was never to start."""


@contextlib.contextmanager
def nothing_starts() -> Iterator[None]:
    """Within the block, building a World, mapping tasks (every heavy loop of the project is a
    ``map_tasks``, in whichever module imported it), starting a process pool, reaching Ray or
    serving the labelling page raises Started instead."""
    import executive.labelling
    import executive.pool
    from executive.world.world import World

    mappers = [module for name, module in list(sys.modules.items())
               if name.startswith("executive.") and module is not None
               and getattr(module, "map_tasks", None) is executive.pool.map_tasks]

    def refuse(what: str):
        def started(*args: object, **kwargs: object) -> None:
            raise Started(what)
        return started

    with mock.patch.object(World, "__init__", refuse("a World")), \
            mock.patch.object(executive.pool, "ProcessPoolExecutor", refuse("a process pool")), \
            mock.patch.object(executive.pool, "_map_on_ray", refuse("a Ray cluster")), \
            mock.patch.object(executive.labelling, "LabellingServer", refuse("a server")), \
            mock.patch("webbrowser.open", refuse("a browser")), contextlib.ExitStack() as stack:
        for module in mappers:
            stack.enter_context(mock.patch.object(module, "map_tasks", refuse("map_tasks")))
        yield


@dataclass
class Outcome:
    """What one command line did: its exit status, what it printed, how long it took, and the
    exception that escaped ``main`` (a traceback), if any."""

    argv: list[str]
    status: int | None
    out: str
    err: str
    seconds: float
    escaped: BaseException | None = None

    @property
    def traceback(self) -> bool:
        """Whether the user would have seen a traceback."""
        return (self.escaped is not None and not isinstance(self.escaped, Started)) \
            or "Traceback" in self.err


def warm_up() -> None:
    """Import every module of the package once, so that no command's first run pays for the
    imports it makes lazily (torch among them): a refusal is then timed alone."""
    import executive

    for module in pkgutil.walk_packages(executive.__path__, "executive."):
        importlib.import_module(module.name)


def run_cli(argv: list[str]) -> Outcome:
    """Run ``executive ARGV`` in this process, nothing allowed to start; return the outcome."""
    out, err = io.StringIO(), io.StringIO()
    started = time.perf_counter()
    status, escaped = None, None
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), nothing_starts():
        try:
            status = main(argv)
        except SystemExit as done:  # main should return, but an exit is no traceback
            status = done.code if isinstance(done.code, int) else 1
        except BaseException as exc:  # noqa: BLE001 - every escape is what is counted
            escaped = exc
    return Outcome(argv, status, out.getvalue(), err.getvalue(), time.perf_counter() - started,
                   escaped)


# -- the places bad paths point at --------------------------------------------------------------


@dataclass
class Place:
    """A folder of files for command lines: valid inputs (a depth frame, its colour image, a
    folder of one trial log) and bad ones (a missing path, a folder, junk, a path under a
    regular file)."""

    root: Path
    depth: str = field(init=False)
    rgb: str = field(init=False)
    missing: str = field(init=False)
    folder: str = field(init=False)
    junk: str = field(init=False)
    under_file: str = field(init=False)
    logs: str = field(init=False)

    def __post_init__(self) -> None:
        self.root.mkdir(parents=True, exist_ok=True)
        depth = np.full((480, 640), 0.9)
        depth[200:260, 300:360] = 0.85
        self.depth = str(self.root / "depth.npy")
        np.save(self.depth, depth)
        self.rgb = str(self.root / "rgb.png")
        cv2.imwrite(self.rgb, np.full((480, 640, 3), 128, np.uint8))
        self.missing = str(self.root / "no_such_file.yaml")
        self.folder = str(self.root / "a_folder")
        Path(self.folder).mkdir(exist_ok=True)
        self.junk = str(self.root / "junk.bin")
        Path(self.junk).write_bytes(b"\x89PNG not really {[: \x00\xff")
        self.under_file = str(Path(self.junk) / "inside.json")
        self.logs = str(self.root / "logs")
        Path(self.logs).mkdir(exist_ok=True)
        header = {"schema": SCHEMA, "type": "header", "mission": "guard_two_objects",
                  "objects": 2, "stages": ["perceive", "grasp"]}
        records = [{"type": "stage", "stage": stage, "attempt": 1, "outcome": "success",
                    "sim_s": 1.0, "signals": {}} for stage in header["stages"]]
        Path(self.logs, "trial_0001.jsonl").write_text(
            "\n".join(json.dumps(r) for r in [header, *records]) + "\n")

    def out(self, name: str) -> str:
        """Return a fresh, writable output path ``name`` in the folder."""
        return str(self.root / "outputs" / name)


# -- flags and their kinds ---------------------------------------------------------------------

TYPE_KINDS = {"positive_int": "count", "non_negative_int": "index", "seed": "seed",
              "seed_list": "seeds", "index_list": "indices", "_port": "port", "int": "int",
              "float": "float", "positive_float": "float", "non_negative_float": "float"}
"""The kind of a flag, from its argparse ``type=``."""

PATH_KINDS = {
    ("run", "mission"): "mission", ("validate", "files"): "mission",
    ("tree", "mission"): "mission", ("recovery", "mission"): "mission",
    ("bench", "declutter", "mission"): "mission", ("collect", "mission"): "mission",
    ("diagnose", "--mission"): "mission",
    ("run", "--report"): "out_file", ("run", "--log"): "out_file",
    ("run", "--rerun"): "out_file", ("tree", "--out"): "out_file",
    ("world", "snapshot", "--out"): "out_file", ("world", "meshes", "--out"): "out_folder",
    ("train", "classifier", "--out"): "out_file",
    ("train", "tool-kinds", "--out"): "out_file", ("train", "vae", "--out"): "out_file",
    ("train", "vae", "--crops"): "crops", ("train", "preference", "--out"): "out_file",
    ("train", "preference", "--labels"): "in_file", ("train", "preference", "--vae"): "in_file",
    ("grasp", "dataset", "--out"): "out_folder", ("grasp", "train", "--data"): "in_folder",
    ("grasp", "train", "--out"): "out_file",
    ("grasp", "plan", "--depth"): "in_file", ("grasp", "plan", "--rgb"): "in_file",
    ("grasp", "plan", "--mask"): "in_file", ("grasp", "plan", "--camera-pose"): "in_file",
    ("grasp", "plan", "--model"): "in_file", ("grasp", "plan", "--out"): "out_image",
    ("grasp", "plan", "--intrinsics"): "intrinsics",
    ("perceive", "--depth"): "in_file", ("perceive", "--rgb"): "in_file",
    ("perceive", "--camera-pose"): "in_file", ("perceive", "--model"): "in_file",
    ("perceive", "--out"): "out_image", ("perceive", "--intrinsics"): "intrinsics",
    ("bench", "declutter", "--plot"): "out_image", ("bench", "grasp", "--picture"): "out_image",
    ("bench", "recognition", "--model"): "in_file", ("bench", "preference", "--vae"): "in_file",
    ("bench", "preference", "--cache"): "out_folder", ("bench", "preference", "--sizes"): "sizes",
    ("diagnose", "--real"): "in_folder", ("diagnose", "--sim"): "in_folder",
    ("diagnose", "--out"): "out_folder", ("collect", "--out"): "out_folder",
    ("diagnose-check", "--out"): "out_file",
    ("label", "scene"): "scene", ("label", "--labels"): "out_file",
    ("label", "--intrinsics"): "intrinsics", ("label", "--rgb"): "in_file",
    ("label", "--camera-pose"): "in_file",
}
"""The kind of each flag that names a file, a folder or a frame's intrinsics."""

OTHER_KINDS = {"--reality": "reality", "--sim-reality": "reality", "--inject": "inject",
               "--policies": "names", "--conditions": "names", "--candidates": "effects"}
"""The kind of a flag by its name alone, in every command that has it."""

UNCHECKED = {("grasp", "dataset", "--ray"): "an address is known bad only once Ray is reached",
             ("label", "--operator"): "any name is an operator's name"}
"""Flags no value of which is bad before work starts, and why."""

BASES: dict[tuple[str, ...], list[str]] = {
    ("run",): [MISSION], ("validate",): [MISSION], ("tree",): [MISSION],
    ("recovery",): [MISSION], ("bench", "declutter"): [MISSION],
    ("world", "snapshot"): ["--out", "{out}/snapshot.png"], ("collect",): [
        MISSION, "--trials", "1", "--out", "{out}/collect"],
    ("train", "preference"): ["--labels", "{missing}"],
    ("grasp", "dataset"): ["--out", "{out}/dataset"], ("grasp", "train"): ["--data", "{folder}"],
    ("grasp", "plan"): ["--depth", "{depth}", "--intrinsics", INTRINSICS],
    ("perceive",): ["--rgb", "{rgb}", "--depth", "{depth}", "--intrinsics", INTRINSICS],
    ("diagnose",): ["--real", "{logs}"],
    ("diagnose", "--sim-reality"): ["--real", "{logs}", "--mission", MISSION],
    ("label",): ["{depth}", "--intrinsics", INTRINSICS, "--no-browser"],
}
"""The valid rest of each command line a bad flag is put into ({...}: a path of the Place),
by command, or by command and flag where that flag needs another rest."""


@dataclass(frozen=True)
class Flag:
    """One flag (or positional argument) of one command, with the kind of value it takes."""

    command: tuple[str, ...]
    name: str
    kind: str
    positional: bool = False

    def __str__(self) -> str:
        return f"{' '.join(self.command)} {self.name}"


def leaf_parsers() -> dict[tuple[str, ...], argparse.ArgumentParser]:
    """Return every runnable command's parser, keyed by its words (``("bench", "grasp")``)."""
    found: dict[tuple[str, ...], argparse.ArgumentParser] = {}

    def walk(parser: argparse.ArgumentParser, words: tuple[str, ...]) -> None:
        subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        if not subs:
            found[words] = parser
            return
        for name, sub in subs[0].choices.items():
            walk(sub, (*words, name))

    walk(build_parser(), ())
    return found


def _kind(command: tuple[str, ...], action: argparse.Action) -> str | None:
    name = action.option_strings[0] if action.option_strings else action.dest
    if (*command, name) in PATH_KINDS:
        return PATH_KINDS[(*command, name)]
    if name in OTHER_KINDS:
        return OTHER_KINDS[name]
    if action.choices is not None:
        return "choice"
    type_name = getattr(action.type, "__name__", None)
    return TYPE_KINDS.get(type_name) if type_name else None


def flags() -> list[Flag]:
    """Return every flag of every command that takes a value, with its kind.

    Raises AssertionError naming a flag whose kind is unknown: a new flag must be given one
    here (or a reason in UNCHECKED), so that none goes untested.
    """
    found, unknown = [], []
    for command, parser in leaf_parsers().items():
        for action in parser._actions:
            if action.nargs == 0 or isinstance(action, argparse._HelpAction):
                continue  # --help and on/off switches take no value
            name = action.option_strings[0] if action.option_strings else action.dest
            if (*command, name) in UNCHECKED:
                continue
            kind = _kind(command, action)
            if kind is None:
                unknown.append(f"{' '.join(command)} {name}")
                continue
            found.append(Flag(command, name, kind, not action.option_strings))
    assert not unknown, f"flags of no known kind (give them one in bad_flags.py): {unknown}"
    return found


# -- bad values --------------------------------------------------------------------------------

NOT_NUMBERS = ["", " ", "abc", "nan", "NaN", "inf", "-inf", "1.5", "1e3", "0x10", "1,2", "---",
               "\x00", "\x1b[2J", "\u202e1", "½", "one", "None", "[]"]
"""Text that is no whole number. (Not ``--`` alone: argparse drops it from ``--flag=--``, as
the end of the options, and the flag keeps its default.)"""
HUGE = ["9" * 30, "9" * 5000, str(2**64), "1" + "0" * 7]
"""Whole numbers too large for any count or seed (ten million and up)."""


def _whole_numbers(lo: int, hi: int) -> st.SearchStrategy[str]:
    return st.integers(lo, hi).map(str)


def bad_values(kind: str, place: Place) -> st.SearchStrategy[str]:
    """Return a strategy of values that are wrong for a flag of ``kind``."""
    words = st.sampled_from(NOT_NUMBERS)
    lists = st.sampled_from([w for w in NOT_NUMBERS if w != "1,2"])  # a valid list of indices
    huge = st.sampled_from(HUGE)
    negative = _whole_numbers(-10**12, -1)
    missing, folder, junk, under = (st.just(p) for p in (
        place.missing, place.folder, place.junk, place.under_file))
    strategies = {
        "count": st.one_of(words, huge, negative, st.just("0")),
        "index": st.one_of(words, negative),
        "int": st.one_of(words, huge, negative, st.just("0")),
        "seed": st.one_of(words, negative, st.sampled_from(HUGE[:3]),
                          _whole_numbers(2**32, 2**70)),
        "seeds": st.one_of(words, negative, st.sampled_from(
            ["5-1", "1-2-3", "1,,2", "-", "1-", "-5", "0-99999", "1,abc", "1-nan"])),
        "indices": st.one_of(lists, negative, st.sampled_from(["1,,2", "1,-1", ",", "999"])),
        "sizes": st.one_of(lists, negative, st.sampled_from(["0", "1", "1,10", "0,20", ","])),
        "port": st.one_of(words, negative, _whole_numbers(65536, 10**9)),
        "float": st.one_of(st.sampled_from(["nan", "inf", "-inf", "abc", "", "-1", "-1e9",
                                            "1e999", "0x1p3"]),
                           st.floats(max_value=-1e-3).map(str)),
        "choice": st.text(min_size=0, max_size=12).filter(lambda t: not t.startswith("-")),
        "mission": st.one_of(missing, folder, junk, under),
        "reality": st.one_of(missing, folder, junk, st.sampled_from(["no_such_reality", "",
                                                                     "HSR "])),
        "in_file": st.one_of(missing, folder, junk, under),
        "in_folder": st.one_of(missing, junk, folder),
        "out_file": st.one_of(folder, under),
        "out_image": st.one_of(folder, under, st.just(str(Path(place.folder) / "x.txt"))),
        "out_folder": st.one_of(junk, under),
        "crops": st.one_of(folder, junk),
        "intrinsics": st.one_of(words, st.sampled_from(
            ["1,2,3", "nan,1,1,1", "-1,1,1,1", "1,1,1,1,1", "0,0,0,0", "1,1,9999,1"]), missing),
        "scene": st.one_of(missing, folder, junk, st.sampled_from(
            ["seed:", "seed:abc", "seed:-1", "seed:1.5", f"seed:{2**40}"])),
        "inject": st.sampled_from(["", "x", "grasp.mis@1", "grasp.miss@0", "grasp.miss@-1",
                                   "grasp.miss:2", "grasp.miss:nan", "grasp.miss@abc", "@1",
                                   ":0.5"]),
        "names": st.sampled_from([",", "nope", "dexnet_mm,nope", " , ", "PCA!"]),
        "effects": st.sampled_from([",", " , ", "nope", "head_tilt", "all,nope", ":X",
                                    "no_such_module_here:Glare", "executive:Effect"]),
    }
    return strategies[kind]


@dataclass(frozen=True)
class BadLine:
    """A command line with one bad flag: ``flag`` set to ``value`` in an otherwise valid line."""

    flag: Flag
    value: str
    argv: tuple[str, ...]


def command_line(flag: Flag, value: str, place: Place) -> list[str]:
    """Return the command line of ``flag``'s command with ``flag`` given ``value`` and the rest
    valid (BASES)."""
    fill = {"out": str(place.root / "outputs"), "missing": place.missing,
            "folder": place.folder, "depth": place.depth, "rgb": place.rgb,
            "logs": place.logs}
    base = [a.format(**fill) for a in BASES.get((*flag.command, flag.name),
                                                 BASES.get(flag.command, []))]
    if flag.positional:
        positionals = {MISSION, place.depth}
        rest = [a for a in base if a not in positionals]
        return [*flag.command, value, *rest]
    if flag.name in base:  # a required flag of the base: replace its value
        at = base.index(flag.name)
        base = base[:at] + base[at + 2:]
    return [*flag.command, *base, f"{flag.name}={value}" if value.startswith("-") else flag.name,
            *([] if value.startswith("-") else [value])]


@st.composite
def bad_lines(draw, place: Place, every: list[Flag] | None = None) -> BadLine:
    """Draw a command line with one bad flag of any command."""
    flag = draw(st.sampled_from(every or flags()))
    value = draw(bad_values(flag.kind, place))
    return BadLine(flag, value, tuple(command_line(flag, value, place)))


def names_the_flag(line: BadLine, err: str) -> bool:
    """Return whether the error ``err`` names the bad flag (or, for a positional argument or a
    path, the value given)."""
    flag = line.flag
    if flag.name in err or (flag.positional and flag.name.upper() in err):
        return True
    return bool(line.value.strip()) and flag.kind in {
        "mission", "reality", "in_file", "in_folder", "out_file", "out_image", "out_folder",
        "crops", "scene"} and line.value in err
