"""A large mission file loads quickly, and the caps that stop junk do not refuse it.

A 1 MB mission (the most ``configfile.MAX_BYTES`` reads) that means it - a long description and
tens of thousands of object ids - loads in-process in well under 2 s and validates from a cold
start in under 10 s. The caps bound what junk costs instead: values repeated by aliases
(MAX_NODES), values written out (MAX_VALUES, sized so a file of ids that fills MAX_BYTES still
loads), and the spelling search for unknown ids (MAX_SUGGESTED_IDS). No test runs a mission.
"""

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from executive import configfile
from executive.configfile import MAX_BYTES, MAX_VALUES, ConfigError, load, loads
from executive.mission import MAX_SUGGESTED_IDS, load_mission
from executive.world.catalogue.objects import MACHINE_SHOP

ROOT = Path(__file__).resolve().parent.parent
IDS = [o.id for o in MACHINE_SHOP]
PROSE = ("The mission clears the machine shop floor, object by object, into the five class "
         "bins; this line is here to make the description long. ")


def _large_mission(path: Path, size: int = MAX_BYTES) -> list[str]:
    """Write a valid mission of just under ``size`` bytes to ``path``: a description of about
    half of it, then object ids from MACHINE_SHOP in a flow list, eight to a line. Return the
    ids."""
    head = ["name: large", "description: >-"]
    while sum(len(line) + 1 for line in head) < size // 2:
        head.append("  " + PROSE)
    head += ["world:", "  reality: [hsr]", "  ids: ["]
    used = sum(len(line) + 1 for line in head) + len("\n  ]\n")
    ids: list[str] = []
    lines: list[str] = []
    while True:
        chunk = [IDS[(len(ids) + k) % len(IDS)] for k in range(8)]
        line = "    " + ", ".join(chunk)
        if used + len(line) + 2 > size:  # the line and its ",\n"
            break
        lines.append(line)
        used += len(line) + 2
        ids += chunk
    path.write_text("\n".join(head) + "\n" + ",\n".join(lines) + "\n  ]\n")
    return ids


@pytest.fixture(scope="module")
def large(tmp_path_factory):
    """Return a valid 1 MB mission file and the ids it lists."""
    path = tmp_path_factory.mktemp("large") / "large.yaml"
    ids = _large_mission(path)
    assert MAX_BYTES - 200 <= path.stat().st_size <= MAX_BYTES
    return path, ids


def test_a_1_mb_mission_loads_in_process_in_under_2_s(large):
    path, ids = large
    started = time.perf_counter()
    mission = load_mission(path)
    took = time.perf_counter() - started
    assert mission.world.ids == tuple(ids) and len(ids) > 20_000
    assert took < 2.0, f"load_mission took {took:.2f} s"


def test_validate_on_a_1_mb_mission_finishes_in_under_10_s_with_start_up(large):
    path, _ = large
    env = {k: v for k, v in os.environ.items() if k != "EXECUTIVE_NO_PLUGINS"}
    started = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "executive.cli", "validate", str(path)],
                          capture_output=True, text=True, timeout=60, cwd=ROOT, env=env)
    took = time.perf_counter() - started
    assert done.returncode == 0 and "Traceback" not in done.stderr, done.stderr
    assert f"{path}: ok" in done.stdout
    assert took < 10.0, f"executive validate took {took:.2f} s"


def test_a_file_of_ids_filling_max_bytes_is_not_refused_by_the_value_caps(tmp_path):
    shortest = sorted(IDS, key=len)[:3]
    count = (MAX_BYTES - 40) // (len(max(shortest, key=len)) + 2)
    path = tmp_path / "ids.yaml"
    path.write_text("world:\n  ids: [" + ", ".join(shortest[i % 3] for i in range(count))
                    + "]\n")
    assert path.stat().st_size <= MAX_BYTES and count < MAX_VALUES
    started = time.perf_counter()
    assert len(load_mission(path).world.ids) == count
    assert time.perf_counter() - started < 5.0


def test_junk_of_more_than_max_values_values_is_refused_quickly_where_it_passes_the_cap(
        tmp_path):
    path = tmp_path / "junk.yaml"
    path.write_text("description: [" + ",".join(["1"] * (MAX_BYTES // 2 - 20)) + "]\n")
    started = time.perf_counter()
    with pytest.raises(ConfigError) as caught:
        load(path)
    assert time.perf_counter() - started < 5.0
    past = MAX_VALUES - 3  # the list item past the cap: the root, the key and the list count
    column = len("description: [") + 2 * past + 1
    assert [str(p) for p in caught.value.problems] == [
        f"{path}:1:{column}: <top>: the file holds more than {MAX_VALUES} values; is it the "
        "right file?"]


def test_aliases_still_may_repeat_no_more_than_max_nodes_values(tmp_path):
    lines = ["a: &a [1, 2, 3, 4, 5, 6, 7, 8, 9]"]  # 10 values, repeated by each alias
    lines.append("b: [" + ", ".join(["*a"] * (configfile.MAX_NODES // 10)) + "]")
    assert loads("\n".join(lines)).value["b"].value[-1].plain() == list(range(1, 10))
    with pytest.raises(ConfigError, match="expands to more than 10000 values through its "
                                          "aliases"):
        loads("\n".join(lines) + "\nc: *a\n")


def test_many_distinct_unknown_ids_are_each_reported_and_only_the_first_get_a_did_you_mean(
        tmp_path):
    count = 20_000
    path = tmp_path / "typos.yaml"
    path.write_text("world:\n  ids: [" + ", ".join(f"battery_box_{i}x" for i in range(count))
                    + ", battery_box_0x, battery_box_1]\n")
    started = time.perf_counter()
    with pytest.raises(ConfigError) as caught:
        load_mission(path)
    assert time.perf_counter() - started < 5.0
    messages = [p.message for p in caught.value.problems]
    assert len(messages) == count + 1  # the repeated typo too; the last id is right
    assert all("did you mean" in m for m in messages[:MAX_SUGGESTED_IDS])
    assert messages[MAX_SUGGESTED_IDS] == f"no object with id 'battery_box_{MAX_SUGGESTED_IDS}x'"
    assert messages[-1] == messages[0]


LOADERS = [configfile._PyLoader] + ([configfile._CLoader]
                                    if hasattr(configfile, "_CLoader") else [])


def _positions(node: configfile.Node) -> list:
    """Return every value of a node tree with where it stands."""
    found = [(node.path, node.line, node.column, node.key_line, node.key_column)]
    children = node.value.values() if isinstance(node.value, dict) else \
        node.value if isinstance(node.value, list) else []
    for child in children:
        found += _positions(child)
    return found


@pytest.mark.parametrize("loader", LOADERS, ids=lambda c: c.__name__)
def test_both_parsers_read_the_same_values_positions_and_bad_characters(loader, monkeypatch):
    reference = {p: (load(p).plain(), _positions(load(p)))
                 for p in sorted((ROOT / "missions").glob("*.yaml"))}
    monkeypatch.setattr(configfile, "_Loader", loader)
    for path, expected in reference.items():
        node = load(path)
        assert (node.plain(), _positions(node)) == expected
    for text, where in [("a: éé\x1b\n", "1:6"), ("a: b\nc: ü\x07\n", "2:5"),
                        ("a: 1\nb: \ud800\n", "2:4")]:
        with pytest.raises(ConfigError) as caught:
            loads(text, "f.yaml")
        assert str(caught.value.problems[0]).startswith(f"f.yaml:{where}: <top>: invalid YAML: "
                                                        "character U+")
