"""YAML files read with positions, and the problems found in them.

Every problem names the file, the line, the column and the field path, so a user can fix all of
them in one pass: ``FILE:LINE:COL: field.path: message``.

Reading is strict where plain YAML is lax: the file must be UTF-8 text; keys are plain text and
given once; values are plain (no tags beyond the core scalar ones, no merge keys); aliases may
not contain themselves, and may repeat no more than MAX_NODES values in all, nested no more
than MAX_DEPTH deep, so a small file cannot take the loader's time or memory. The values
written out are bounded apart, by MAX_VALUES, sized so that a file of MAX_BYTES listing
object ids (a mission's ``world.ids``, the densest content a real file holds) loads in full.
Messages never print a user's control characters raw (``escape``).

Files are parsed by libyaml where PyYAML was built with it (five times as fast as PyYAML's own
parser, which is used otherwise). Both give the same values and positions; problems differ only
in how the parser words its reason for invalid YAML ("mapping values are not allowed here" or
"... in this context").

The argparse ``type=`` functions at the end check command-line numbers (seeds, counts, lists)
as strictly, so a bad flag is refused before any work starts, naming the flag, with exit 2.
"""

from __future__ import annotations

import argparse
import codecs
import datetime
import difflib
import math
import unicodedata
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import yaml

MAX_NODES = 10_000
"""The most values (scalars, lists and mappings) aliases may repeat in a file, counted each time
they are repeated: an alias bomb is refused after this much work."""
MAX_VALUES = 150_000
"""The most values (keys, scalars, lists and mappings) a file may write out: more than a file of
MAX_BYTES holds unless it is junk (a mission listing ids at the shortest, ``[file_1, gear_1,
...]``, holds 125,000), and few enough to load in about a second and 150 MB."""
MAX_DEPTH = 64
"""The deepest a file's lists and mappings may nest."""
MAX_BYTES = 1_000_000
"""The largest file read: configuration files are small, and a device (``/dev/zero``) is not."""
MAX_SHOWN = 60
"""The most characters of a user's value a message repeats."""

_CORE = "tag:yaml.org,2002:"
_SCALAR_KINDS = {f"{_CORE}null": "null", f"{_CORE}bool": "true/false value",
                 f"{_CORE}int": "whole number", f"{_CORE}float": "number",
                 f"{_CORE}str": "text", f"{_CORE}timestamp": "date"}
"""The scalar tags a file may hold (each resolved implicitly, or written as ``!!int`` etc.),
with what a value of the tag is called."""
_STR = f"{_CORE}str"
_AS_TEXT = (f"{_CORE}merge", f"{_CORE}value")
"""Tags that plain ``<<`` and ``=`` resolve to; as values they are read as text."""
_ESCAPED_CATEGORIES = ("Cc", "Cf", "Cs", "Co", "Zl", "Zp")
"""Unicode categories a message never prints raw: control, format (bidi overrides), surrogate,
private-use characters and line or paragraph separators."""


def escape(text: str) -> str:
    """Return ``text`` with every control or invisible formatting character written as a
    Python escape (``\\x1b``, ``\\u202e``), so printing it cannot move the cursor, recolour
    the terminal or reorder the line. Never fails."""
    return "".join(c.encode("unicode_escape").decode("ascii")
                   if unicodedata.category(c) in _ESCAPED_CATEGORIES else c for c in text)


def shown(text: str) -> str:
    """Return ``text`` quoted for a message: escaped and cut to MAX_SHOWN characters."""
    cut = text if len(text) <= MAX_SHOWN else text[:MAX_SHOWN] + "..."
    return f"'{escape(cut)}'"


def describe(value: object) -> str:
    """Return how a message names a YAML value: ``a mapping``, ``a list``, quoted text, or the
    value itself (a number, ``None``, a date)."""
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, str):
        return shown(value)
    if isinstance(value, datetime.date):
        return f"the date {value.isoformat()}"
    text = repr(value)
    return escape(text if len(text) <= MAX_SHOWN else text[:MAX_SHOWN] + "...")


def suggest(word: str, choices: Iterable[str]) -> str | None:
    """Return the choice ``word`` most likely meant (the same but for case, or close in
    spelling), or None when none is close."""
    folded = {c.casefold(): c for c in choices}
    key = word.casefold()
    if key in folded:
        return folded[key]
    close = difflib.get_close_matches(key, list(folded), n=1)
    return folded[close[0]] if close else None


@dataclass(frozen=True)
class Problem:
    """One thing wrong in a configuration file."""

    file: str
    line: int
    column: int
    field: str
    message: str

    def __str__(self) -> str:
        return escape(f"{self.file}:{self.line}:{self.column}: {self.field or '<top>'}: "
                      f"{self.message}")


class ConfigError(Exception):
    """Raised with every problem found in one or more configuration files."""

    def __init__(self, problems: Iterable[Problem]):
        self.problems = tuple(sorted(problems, key=lambda p: (p.file, p.line, p.column)))
        super().__init__("\n".join(str(p) for p in self.problems))

    def __reduce__(self) -> tuple:
        """Pickle as the problems, so the error crosses from a worker process intact."""
        return type(self), (self.problems,)


@dataclass(frozen=True)
class Node:
    """A YAML value with where it stands: ``value`` holds plain Python for scalars, and
    dict[str, Node] or list[Node] for mappings and sequences."""

    value: object
    file: str
    line: int
    column: int
    path: str
    key_line: int = 0
    key_column: int = 0
    """Where this node's key stands in its parent mapping (0 when it has none)."""

    def problem(self, message: str) -> Problem:
        """Return a Problem located at this node."""
        return Problem(self.file, self.line, self.column, self.path, message)

    def plain(self) -> object:
        """Return the value with all positions stripped."""
        if isinstance(self.value, dict):
            return {k: v.plain() for k, v in self.value.items()}
        if isinstance(self.value, list):
            return [v.plain() for v in self.value]
        return self.value


def load(path: str | Path) -> Node:
    """Return the root Node of a YAML file.

    Raises ConfigError when the file is missing or unreadable, larger than MAX_BYTES, not
    UTF-8 text, or not valid YAML as this module reads it.
    """
    name = str(path)
    try:
        with Path(path).open("rb") as file:
            data = file.read(MAX_BYTES + 1)
    except OSError as err:
        raise ConfigError([Problem(name, 0, 0, "", f"cannot read file: "
                                   f"{err.strerror or err}")]) from None
    except ValueError as err:  # a NUL character in the name
        raise ConfigError([Problem(name, 0, 0, "", f"cannot read file: {err}")]) from None
    if len(data) > MAX_BYTES:
        raise ConfigError([Problem(name, 0, 0, "", f"the file is larger than {MAX_BYTES} bytes; "
                                   "is it the right file?")])
    return loads(decode(data, name), name)


def decode(data: bytes, name: str = "<bytes>") -> str:
    """Return the UTF-8 text of a file's bytes ``data``.

    Raises ConfigError, located at the first bad byte, when the bytes are UTF-16 or UTF-32
    text, hold a NUL byte (a binary file) or are not UTF-8.
    """
    for bom, encoding in ((codecs.BOM_UTF32_LE, "UTF-32"), (codecs.BOM_UTF32_BE, "UTF-32"),
                          (codecs.BOM_UTF16_LE, "UTF-16"), (codecs.BOM_UTF16_BE, "UTF-16")):
        if data.startswith(bom):
            raise ConfigError([Problem(name, 1, 1, "", f"the file is {encoding} text; save "
                                       "it as UTF-8")])
    try:
        text, bad = data.decode("utf-8"), -1
    except UnicodeDecodeError as err:
        text, bad = "", err.start
    nul = data.find(b"\x00")
    if nul >= 0 and (bad < 0 or nul < bad):
        line, col = _byte_position(data, nul)
        raise ConfigError([Problem(name, line, col, "", "the file holds a NUL byte: it is a "
                                   "binary file or UTF-16 text, not UTF-8 YAML")])
    if bad >= 0:
        line, col = _byte_position(data, bad)
        raise ConfigError([Problem(name, line, col, "", f"not UTF-8 text: byte "
                                   f"0x{data[bad]:02x} cannot be read; save the file as UTF-8")])
    return text


def _byte_position(data: bytes, offset: int) -> tuple[int, int]:
    """Return the line and column (from 1, in characters) of byte ``offset`` in ``data``."""
    start = data.rfind(b"\n", 0, offset) + 1
    return (data.count(b"\n", 0, offset) + 1,
            len(data[start:offset].decode("utf-8", "replace")) + 1)


class _TooMany(yaml.YAMLError):
    """The file writes out more than MAX_VALUES values: composing stops where it is."""

    def __init__(self, mark: yaml.Mark) -> None:
        super().__init__(f"the file holds more than {MAX_VALUES} values")
        self.problem_mark = mark


class _Composer(yaml.composer.Composer, yaml.resolver.Resolver):
    """PyYAML's composer and resolver, refusing to compose lists and mappings nested past
    MAX_DEPTH (which would otherwise exhaust Python's recursion) or more than MAX_VALUES
    values; a parser mixed in gives the events."""

    byte_offsets = False
    """Whether the parser reports a bad character's position in bytes (libyaml) rather than in
    characters."""

    def __init__(self) -> None:
        yaml.composer.Composer.__init__(self)
        yaml.resolver.Resolver.__init__(self)
        self.depth = 0
        self.composed = 0
        self.resolved: dict[tuple[object, object], str] = {}

    def resolve(self, kind: type, value: object, implicit: object) -> str:
        """Return the tag of a value, as PyYAML's resolver does; a scalar's text is resolved
        once per load, however often the file repeats it (a long list of ids)."""
        if kind is not yaml.ScalarNode or self.yaml_path_resolvers:
            return super().resolve(kind, value, implicit)
        key = (value, implicit)
        tag = self.resolved.get(key)
        if tag is None:
            tag = self.resolved[key] = super().resolve(kind, value, implicit)
        return tag

    def compose_node(self, parent: yaml.Node | None, index: object) -> yaml.Node:
        self.depth += 1
        self.composed += 1
        try:
            if self.composed > MAX_VALUES:
                raise _TooMany(self.peek_event().start_mark)
            if self.depth > MAX_DEPTH:
                raise yaml.composer.ComposerError(
                    None, None, f"lists and mappings are nested more than {MAX_DEPTH} deep",
                    self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self.depth -= 1


class _PyLoader(yaml.reader.Reader, yaml.scanner.Scanner, yaml.parser.Parser, _Composer):
    """Composition from PyYAML's own (pure Python) parser."""

    def __init__(self, stream: str) -> None:
        yaml.reader.Reader.__init__(self, stream)
        yaml.scanner.Scanner.__init__(self)
        yaml.parser.Parser.__init__(self)
        _Composer.__init__(self)


_Loader: type[_Composer] = _PyLoader
"""The loader ``loads`` uses: libyaml's parser where PyYAML has it, else PyYAML's own."""

if getattr(yaml, "__with_libyaml__", False):
    from yaml._yaml import CParser

    class _CLoader(_Composer, CParser):  # type: ignore[misc]
        """Composition from libyaml's parser (the same events, five times as fast); the
        composing, and so the depth check, stays in Python, where recursion is checked."""

        byte_offsets = True

        def __init__(self, stream: str) -> None:
            CParser.__init__(self, stream)
            _Composer.__init__(self)

    _Loader = _CLoader


def loads(text: str, name: str = "<string>") -> Node:
    """Return the root Node of YAML ``text``, reporting problems under the file ``name``.

    Raises ConfigError with every problem found: invalid YAML (one problem, where the parser
    stopped, or where it holds more than MAX_VALUES values), or each tag, duplicate key, key
    that is not text, self-containing alias, and the first excess over MAX_NODES (values
    repeated by aliases) or MAX_DEPTH.
    """
    loader = None
    try:
        loader = _Loader(text)
        root = loader.get_single_node()
    except yaml.reader.ReaderError as err:
        line, col = _byte_position(text.encode("utf-8", "surrogatepass"), err.position) \
            if _Loader.byte_offsets else _char_position(text, err.position)
        code = err.character if isinstance(err.character, int) else ord(err.character)
        raise ConfigError([Problem(name, line, col, "", f"invalid YAML: character "
                                   f"U+{code:04X} is not allowed in YAML text")]) from None
    except UnicodeEncodeError as err:  # a lone surrogate, which libyaml cannot be given
        line, col = _char_position(text, err.start)
        raise ConfigError([Problem(name, line, col, "", f"invalid YAML: character "
                                   f"U+{ord(text[err.start]):04X} is not allowed in YAML "
                                   "text")]) from None
    except _TooMany as err:
        mark = err.problem_mark
        raise ConfigError([Problem(name, mark.line + 1, mark.column + 1, "",
                                   f"{err}; is it the right file?")]) from None
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        line, col = (mark.line + 1, mark.column + 1) if mark else (0, 0)
        parts = [getattr(err, "context", None), getattr(err, "problem", None)]
        reason = ", ".join(p for p in parts if p) or str(err)
        raise ConfigError([Problem(name, line, col, "", f"invalid YAML: {reason}")]) from None
    except RecursionError:
        raise ConfigError([Problem(name, 0, 0, "", "invalid YAML: nested too deeply")]) from None
    finally:
        if loader is not None:
            loader.dispose()
    if root is None:
        return Node({}, name, 1, 1, "")
    converter = _Converter(name)
    try:
        node = converter.convert(root, "", 1)
    except _TooBig:  # recorded among the problems
        node = None
    if converter.problems or node is None:
        raise ConfigError(converter.problems)
    return node


def _char_position(text: str, index: int) -> tuple[int, int]:
    """Return the line and column (from 1) of character ``index`` in ``text``."""
    return text.count("\n", 0, index) + 1, index - (text.rfind("\n", 0, index) + 1) + 1


class _TooBig(Exception):
    """Aliases repeat more than MAX_NODES values, or nest past MAX_DEPTH: conversion stops."""


class _Converter:
    """Turns composed YAML nodes into Nodes, collecting the problems of their content."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.problems: list[Problem] = []
        self.repeated = 0
        """How many values aliases have repeated so far."""
        self.seen: set[int] = set()
        """The ids of the values converted once: meeting one again is an alias repeating it."""
        self.open: set[int] = set()
        """The ids of the lists and mappings being converted: an alias to one is a cycle."""
        self.constructor = yaml.SafeLoader("")

    def _problem(self, node: yaml.Node, path: str, message: str) -> None:
        self.problems.append(Problem(self.name, node.start_mark.line + 1,
                                     node.start_mark.column + 1, path, message))

    def convert(self, node: yaml.Node, path: str, depth: int,
                key: yaml.Node | None = None) -> Node:
        """Return the Node of ``node`` at ``path``, nested ``depth`` deep.

        Raises _TooBig (after recording the problem) once aliases have repeated more than
        MAX_NODES values, or past MAX_DEPTH.
        """
        if id(node) in self.seen:
            self.repeated += 1
        else:
            self.seen.add(id(node))
        if self.repeated > MAX_NODES or depth > MAX_DEPTH:
            self._problem(node, path, f"the file expands to more than {MAX_NODES} values "
                          "through its aliases" if self.repeated > MAX_NODES else
                          f"values are nested more than {MAX_DEPTH} deep once aliases are "
                          "expanded")
            raise _TooBig
        line, col = node.start_mark.line + 1, node.start_mark.column + 1
        key_at = (key.start_mark.line + 1, key.start_mark.column + 1) if key is not None \
            else (0, 0)
        if isinstance(node, yaml.ScalarNode):
            return Node(self._scalar(node, path), self.name, line, col, path, *key_at)
        if id(node) in self.open:
            self._problem(node, path, "an alias refers to the value that contains it (this "
                          "anchored value)")
            return Node(None, self.name, line, col, path, *key_at)
        self.open.add(id(node))
        try:
            if isinstance(node, yaml.MappingNode):
                self._expect_tag(node, path, f"{_CORE}map")
                value: object = self._mapping(node, path, depth)
            else:
                self._expect_tag(node, path, f"{_CORE}seq")
                value = [self.convert(v, f"{path}[{i}]", depth + 1)
                         for i, v in enumerate(node.value)]
        finally:
            self.open.discard(id(node))
        return Node(value, self.name, line, col, path, *key_at)

    def _expect_tag(self, node: yaml.Node, path: str, tag: str) -> None:
        if node.tag != tag:
            self._problem(node, path, f"unsupported YAML tag {shown(_short_tag(node.tag))}; "
                          "write plain values, without tags")

    def _mapping(self, node: yaml.MappingNode, path: str, depth: int) -> dict[str, Node]:
        items: dict[str, Node] = {}
        for key_node, value_node in node.value:
            key = self._key(key_node, path)
            if key is None:
                continue
            child_path = f"{path}.{key}" if path else key
            if key in items:
                self._problem(key_node, child_path, f"duplicate key {shown(key)}; it is first "
                              f"given on line {items[key].key_line}")
                continue
            items[key] = self.convert(value_node, child_path, depth + 1, key_node)
        return items

    def _key(self, node: yaml.Node, path: str) -> str | None:
        """Return a mapping key's text, or None (after recording why) when it is no text."""
        if not isinstance(node, yaml.ScalarNode):
            self._problem(node, path, "a key must be plain text, not a list or mapping")
            return None
        if node.tag == f"{_CORE}merge":
            self._problem(node, path, "merge keys ('<<') are not supported; write the keys "
                          "out")
            return None
        if node.tag not in _SCALAR_KINDS and node.tag not in _AS_TEXT:
            self._problem(node, path, f"unsupported YAML tag {shown(_short_tag(node.tag))}; "
                          "write plain keys, without tags")
            return None
        return str(node.value)

    def _scalar(self, node: yaml.ScalarNode, path: str) -> object:
        if node.tag == _STR or node.tag in _AS_TEXT:  # text as written: no constructor needed
            return node.value
        kind = _SCALAR_KINDS.get(node.tag)
        if kind is None:
            self._problem(node, path, f"unsupported YAML tag {shown(_short_tag(node.tag))}; "
                          "write plain values, without tags")
            return None
        try:
            return self.constructor.construct_object(node)
        except Exception:  # PyYAML raises ValueError, KeyError, IndexError... on bad text
            self._problem(node, path, f"{shown(node.value)} is not a valid {kind}")
            return None


def _short_tag(tag: str) -> str:
    """Return a tag as a file writes it: ``!!binary`` for ``tag:yaml.org,2002:binary``."""
    return "!!" + tag[len(_CORE):] if tag.startswith(_CORE) else tag


def is_file(path: str | Path) -> bool:
    """Return whether ``path`` names a regular file; False (never an error) for a name the
    system cannot look up (too long, holding a NUL character, not permitted)."""
    try:
        return Path(path).is_file()
    except (OSError, ValueError):
        return False


def output_file_problem(path: str | Path) -> str | None:
    """Return why no file can be written at ``path`` (no name, a folder there, a file where a
    folder above it must be, a name the system cannot take), or None when it can be tried.
    Missing folders above it are fine: commands make them. Never fails."""
    if not str(path):
        return "no file name given"
    if "\x00" in str(path):
        return "a file name cannot hold a NUL character"
    try:
        if Path(path).is_dir():
            return f"{shown(str(path))} is a folder, not a file"
    except (OSError, ValueError) as err:
        return f"cannot write {shown(str(path))}: {escape(str(err))}"
    return _blocked_above(Path(path))


def output_folder_problem(path: str | Path) -> str | None:
    """Return why no folder can be made or written into at ``path`` (no name, a file there or
    where a folder above it must be, a name the system cannot take), or None. Never fails."""
    if not str(path):
        return "no folder name given"
    if "\x00" in str(path):
        return "a folder name cannot hold a NUL character"
    try:
        if Path(path).exists() and not Path(path).is_dir():
            return f"{shown(str(path))} is a file, not a folder"
    except (OSError, ValueError) as err:
        return f"cannot write into {shown(str(path))}: {escape(str(err))}"
    return _blocked_above(Path(path))


def _blocked_above(path: Path) -> str | None:
    """Return why the folders above ``path`` cannot hold it (the nearest that exists is a
    file), or None."""
    for parent in path.parents:
        try:
            if parent.exists():
                return None if parent.is_dir() else \
                    f"{shown(str(parent))} is a file, not a folder"
        except (OSError, ValueError) as err:
            return f"cannot write under {shown(str(parent))}: {escape(str(err))}"
    return None


def unknown_keys(node: Node, allowed: Iterable[str]) -> list[Problem]:
    """Return a problem for each key of mapping ``node`` not in ``allowed``, with a did-you-mean
    (for a typo or a change of case)."""
    allowed = list(allowed)
    problems = []
    assert isinstance(node.value, dict)
    for key, child in node.value.items():
        if key not in allowed:
            close = suggest(key, allowed)
            hint = f"; did you mean '{close}'?" if close else f"; expected one of {allowed}"
            problems.append(Problem(child.file, child.key_line or child.line,
                                    child.key_column or child.column, child.path,
                                    f"unknown key {shown(key)}{hint}"))
    return problems


def expect_mapping(node: Node) -> list[Problem]:
    """Return a problem when ``node`` is not a mapping."""
    return [] if isinstance(node.value, dict) else [
        node.problem(f"expected a mapping, got {describe(node.value)}")]


def expect_number(node: Node, lo: float | None = None, hi: float | None = None,
                  range_name: str = "range") -> list[Problem]:
    """Return a problem when ``node`` is not a finite number within [lo, hi] (the
    ``range_name``); NaN and infinities are refused."""
    v = node.value
    if isinstance(v, bool) or not isinstance(v, int | float):
        return [node.problem(f"expected a number, got {describe(v)}")]
    if isinstance(v, float) and not math.isfinite(v):
        return [node.problem(f"expected a finite number, got {v}")]
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        return [node.problem(f"{v} is outside the {range_name} [{lo}, {hi}]")]
    return []


# -- command-line values: argparse ``type=`` functions ----------------------------------------

MAX_SEED = 2**32 - 1
"""The largest seed a command line takes (every random generator of the project accepts it)."""
MAX_SEEDS = 10_000
"""The most seeds a ``--seeds`` range may name."""
MAX_COUNT = 1_000_000
"""The largest count (trials, scenes, workers, epochs...) a command line takes: more than any
run finishes, and few enough that no command sizes an array or a pool by it and runs out of
memory before its first step."""


def positive_int(text: str) -> int:
    """Return the whole number from 1 to MAX_COUNT written in ``text``.

    Raises argparse.ArgumentTypeError (argparse then exits 2 naming the flag) otherwise.
    """
    value = _whole(text, "a whole number, 1 or more")
    if value < 1:
        raise argparse.ArgumentTypeError(f"{shown(text)} must be 1 or more")
    if value > MAX_COUNT:
        raise argparse.ArgumentTypeError(f"{shown(text)} is more than any run takes: give at "
                                         f"most {MAX_COUNT}")
    return value


def non_negative_int(text: str) -> int:
    """Return the whole number 0 or more written in ``text``; raises ArgumentTypeError
    otherwise."""
    value = _whole(text, "a whole number, 0 or more")
    if value < 0:
        raise argparse.ArgumentTypeError(f"{shown(text)} must be 0 or more")
    return value


def seed(text: str) -> int:
    """Return the seed written in ``text``: a whole number from 0 to MAX_SEED.

    Raises argparse.ArgumentTypeError otherwise.
    """
    value = _whole(text, f"a seed, a whole number from 0 to {MAX_SEED}")
    if not 0 <= value <= MAX_SEED:
        raise argparse.ArgumentTypeError(f"{shown(text)} is not a seed: give a whole number "
                                         f"from 0 to {MAX_SEED}")
    return value


def seed_list(text: str) -> list[int]:
    """Return the seeds written as a range ``LO-HI`` (both included) or a list ``A,B,C``.

    Raises argparse.ArgumentTypeError for anything else: a seed out of range, ``HI`` below
    ``LO``, or more than MAX_SEEDS seeds.
    """
    usage = "write seeds as a range LO-HI (1-5) or a list (1,3,7)"
    if "-" in text:
        parts = text.split("-")
        if len(parts) != 2:
            raise argparse.ArgumentTypeError(f"cannot read {shown(text)}: {usage}")
        lo, hi = (_seed_in(p, text, usage) for p in parts)
        if hi < lo:
            raise argparse.ArgumentTypeError(f"{shown(text)}: the range ends ({hi}) before it "
                                             f"starts ({lo})")
        if hi - lo + 1 > MAX_SEEDS:
            raise argparse.ArgumentTypeError(f"{shown(text)} names {hi - lo + 1} seeds; at "
                                             f"most {MAX_SEEDS}")
        return list(range(lo, hi + 1))
    seeds = [_seed_in(p, text, usage) for p in text.split(",")]
    if len(seeds) > MAX_SEEDS:
        raise argparse.ArgumentTypeError(f"{len(seeds)} seeds; at most {MAX_SEEDS}")
    return seeds


def index_list(text: str) -> list[int]:
    """Return the comma-separated whole numbers (each 0 or more) written in ``text``.

    Raises argparse.ArgumentTypeError otherwise.
    """
    return [non_negative_int(p) for p in text.split(",")]


def _seed_in(part: str, text: str, usage: str) -> int:
    try:
        return seed(part)
    except argparse.ArgumentTypeError as err:
        raise argparse.ArgumentTypeError(f"cannot read {shown(text)}: {err}; {usage}") from None


def _whole(text: str, what: str) -> int:
    try:
        return int(text.strip(), 10)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{shown(text)} is not {what}") from None
