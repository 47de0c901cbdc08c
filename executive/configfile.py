"""YAML files read with positions, and the problems found in them.

Every problem names the file, the line, the column and the field path, so a user can fix all of
them in one pass: ``FILE:LINE:COL: field.path: message``.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import yaml


@dataclass(frozen=True)
class Problem:
    """One thing wrong in a configuration file."""

    file: str
    line: int
    column: int
    field: str
    message: str

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}: {self.field or '<top>'}: {self.message}"


class ConfigError(Exception):
    """Raised with every problem found in one or more configuration files."""

    def __init__(self, problems: Iterable[Problem]):
        self.problems = tuple(sorted(problems, key=lambda p: (p.file, p.line, p.column)))
        super().__init__("\n".join(str(p) for p in self.problems))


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

    Raises ConfigError when the file is missing or is not valid YAML.
    """
    name = str(path)
    try:
        text = Path(path).read_text()
    except OSError as err:
        raise ConfigError([Problem(name, 0, 0, "", f"cannot read file: {err.strerror}")]) from None
    return loads(text, name)


def loads(text: str, name: str = "<string>") -> Node:
    """Return the root Node of YAML ``text``, reporting problems under the file ``name``."""
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        line, col = (mark.line + 1, mark.column + 1) if mark else (0, 0)
        reason = getattr(err, "problem", None) or str(err)
        raise ConfigError([Problem(name, line, col, "", f"invalid YAML: {reason}")]) from None
    if root is None:
        return Node({}, name, 1, 1, "")
    return _convert(root, name, "")


def _convert(node: yaml.Node, name: str, path: str, key: yaml.Node | None = None) -> Node:
    line, col = node.start_mark.line + 1, node.start_mark.column + 1
    key_at = (key.start_mark.line + 1, key.start_mark.column + 1) if key is not None else (0, 0)
    if isinstance(node, yaml.MappingNode):
        items = {}
        for key_node, value_node in node.value:
            child = str(key_node.value)
            items[child] = _convert(value_node, name, f"{path}.{child}" if path else child,
                                    key_node)
        return Node(items, name, line, col, path, *key_at)
    if isinstance(node, yaml.SequenceNode):
        values = [_convert(v, name, f"{path}[{i}]") for i, v in enumerate(node.value)]
        return Node(values, name, line, col, path, *key_at)
    value = yaml.SafeLoader(" ").construct_object(node) if node.tag else node.value
    return Node(value, name, line, col, path, *key_at)


def unknown_keys(node: Node, allowed: Iterable[str]) -> list[Problem]:
    """Return a problem for each key of mapping ``node`` not in ``allowed``, with a did-you-mean."""
    allowed = list(allowed)
    problems = []
    assert isinstance(node.value, dict)
    for key, child in node.value.items():
        if key not in allowed:
            close = difflib.get_close_matches(key, allowed, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else f"; expected one of {allowed}"
            problems.append(Problem(child.file, child.key_line or child.line,
                                    child.key_column or child.column, child.path,
                                    f"unknown key '{key}'{hint}"))
    return problems


def expect_mapping(node: Node) -> list[Problem]:
    """Return a problem when ``node`` is not a mapping."""
    return [] if isinstance(node.value, dict) else [node.problem("expected a mapping")]


def expect_number(node: Node, lo: float | None = None, hi: float | None = None,
                  range_name: str = "range") -> list[Problem]:
    """Return a problem when ``node`` is not a number within [lo, hi] (the ``range_name``)."""
    v = node.value
    if isinstance(v, bool) or not isinstance(v, int | float):
        return [node.problem(f"expected a number, got {v!r}")]
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        return [node.problem(f"{v} is outside the {range_name} [{lo}, {hi}]")]
    return []
