"""Strategies that damage configuration files, shared by the property tests and ``make fuzz``.

The damage is what a hand, an editor or a disk does to a file: flipped bytes, YAML tags and
aliases typed in, lines deleted, duplicated or moved, values of the wrong type or range, the
whole file saved in another encoding. ``check_problems`` says whether the problems a load
reports are located and readable.
"""

from __future__ import annotations

import re
from pathlib import Path

from hypothesis import strategies as st

from executive.configfile import Problem

ROOT = Path(__file__).resolve().parent.parent
MISSIONS = sorted((ROOT / "missions").glob("*.yaml"))
"""The packaged missions: what a user copies and edits."""
REALITIES = sorted((ROOT / "executive" / "realities").glob("*.yaml"))
"""The packaged reality files."""

SNIPPETS = [
    "!foo ", "!!int ", "!!bool ", "!!float ", "!!str ", "!!null ", "!!binary ", "!!timestamp ",
    "!!set ", "!!omap ", "!!map ", "!!seq ", "!!python/name:os.system ",
    "!!python/object/apply:os.system ", "&a ", "*a", "*a ", "&a [*a] ", "&b {x: *b} ",
    "<<: *a\n", "<<: {x: 1}\n", "? [k]\n: ", "? {k: 1}\n: ", "\t", "- ", ": ", "{", "[", "}",
    "]", ",", "'", '"', "#", "\\e", "\x00", "\x1b[2J", "\u202e", "---\n", "...\n",
    "%YAML 1.1\n", ".nan", ".inf", "-.inf", "2024-02-30", "2024-01-01", "0x", "1e999", "~",
    "null", "yes", "\ufeff", "é", "=", "|\n", ">\n", "@", "`", "%",
]
"""Text typed into a file at a random place."""

VALUES = [
    "-1", "0", "1", "0.5", ".nan", ".NaN", ".inf", "-.inf", "abc", "[]", "{}", "null", "true",
    "2024-02-30", "2024-01-01", "2024-01-01T10:00:00Z", "99999999999999999999", "1" * 5000,
    '"\\e[31mred"', '"\\0"', "!!int abc", "!!bool maybe", "!!float x", "!!binary '@@'",
    "!foo bar", "*a", "&a [*a]", "[[[[[[]]]]]]", "1:30", "0o17", "0b101", "+.5", "1_000",
    "{a: 1, a: 2}", "''", "Cylinder", "HSR", "depth_noise", ":X", ".rel:X", "os:system",
    "executive.world.effects:Effect", "executive.world.effects.base:Effect", "[hsr, hsr]",
    "[no_such]", "{fault: grasp.miss}", "[{action: skip_object, times: .nan}]",
]
"""Values put in place of a scalar."""

ENCODINGS = ["utf-8"] * 12 + ["utf-8-sig", "utf-16", "utf-16-le", "utf-16-be", "utf-32",
                              "latin-1", "cp1252", "shift_jis", "ascii"]
"""How a damaged file is saved: mostly as UTF-8, so most damage reaches the checks of the
content."""

_VALUE = re.compile(r"(?<=: )[^\s{\[#][^\n,}\]]*")


def _insert(draw, text: str) -> str:
    at = draw(st.integers(0, len(text)))
    return text[:at] + draw(st.sampled_from(SNIPPETS)) + text[at:]


def _replace_value(draw, text: str) -> str:
    spots = list(_VALUE.finditer(text))
    if not spots:
        return text
    spot = draw(st.sampled_from(spots))
    return text[:spot.start()] + draw(st.sampled_from(VALUES)) + text[spot.end():]


def _delete_line(draw, text: str) -> str:
    lines = text.splitlines(keepends=True)
    del lines[draw(st.integers(0, len(lines) - 1))]
    return "".join(lines)


def _duplicate_line(draw, text: str) -> str:
    lines = text.splitlines(keepends=True)
    n = draw(st.integers(0, len(lines) - 1))
    lines.insert(draw(st.integers(0, len(lines))), lines[n])
    return "".join(lines)


def _move_line(draw, text: str) -> str:
    lines = text.splitlines(keepends=True)
    line = lines.pop(draw(st.integers(0, len(lines) - 1)))
    lines.insert(draw(st.integers(0, len(lines))), line)
    return "".join(lines)


def _indent_line(draw, text: str) -> str:
    lines = text.splitlines(keepends=True)
    n = draw(st.integers(0, len(lines) - 1))
    lines[n] = draw(st.sampled_from(["  ", " ", "    ", "\t"])) + lines[n] \
        if draw(st.booleans()) else lines[n].lstrip(" ")
    return "".join(lines)


def _alias_bomb(draw, text: str) -> str:
    levels = draw(st.integers(1, 9))
    lines = ['z0: &z0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    lines += [f"z{i}: &z{i} [{','.join([f'*z{i - 1}'] * 9)}]" for i in range(1, levels)]
    return "\n".join(lines) + "\n" + text


TEXT_MUTATIONS = [_insert, _insert, _replace_value, _replace_value, _replace_value,
                  _delete_line, _duplicate_line, _move_line, _indent_line, _alias_bomb]


@st.composite
def damaged(draw, sources: list[Path], text_only: bool = False) -> bytes:
    """Return the bytes of one of ``sources`` after a few random mutations: text edits, then
    (unless ``text_only``) another encoding and flipped bytes."""
    text = draw(st.sampled_from(sources)).read_text()
    for _ in range(draw(st.integers(1, 4))):
        text = draw(st.sampled_from(TEXT_MUTATIONS))(draw, text)
        if not text:
            break
    if text_only:
        return text.encode("utf-8", "surrogatepass")
    data = text.encode(draw(st.sampled_from(ENCODINGS)), "replace")
    for _ in range(draw(st.sampled_from([0, 0, 0, 1, 2, 3])) if data else 0):
        at = draw(st.integers(0, len(data) - 1))
        data = data[:at] + bytes([draw(st.integers(0, 255))]) + data[at + 1:]
    return data


def check_problems(problems: list[Problem] | tuple[Problem, ...]) -> None:
    """Fail unless every problem is located and readable: FILE:LINE:COL: field: message, with
    no raw control characters and nothing of the parser's insides."""
    for problem in problems:
        text = str(problem)
        assert re.match(r"^.+:\d+:\d+: .+: .+$", text, re.DOTALL), text
        assert not any(ord(c) < 32 or c == "\x7f" for c in text), text
        assert "Node(" not in text and "tag=" not in text, text
