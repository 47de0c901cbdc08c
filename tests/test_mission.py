"""Mission files: the shipped ones validate; a bad one gets every problem at once, located."""

import textwrap
from pathlib import Path

import pytest

from executive.cli import main
from executive.configfile import ConfigError
from executive.mission import load_mission, validate
from executive.recovery import Rung

MISSIONS = sorted(Path(__file__).resolve().parent.parent.glob("missions/*.yaml"))


def _write(tmp_path, text, name="m.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def test_the_shipped_missions_validate():
    assert {p.name for p in MISSIONS} >= {"machine_shop.yaml", "grasp_levels.yaml",
                                          "faults.yaml"}
    assert validate(MISSIONS) == []


def test_a_mission_is_read_into_typed_fields(tmp_path):
    mission = load_mission(_write(tmp_path, """
        world: {objects: machine_shop, per_class: 1, seed: 4}
        robot: {controller: ik_tuned}
        faults: [{fault: grasp.miss, attempt: 1}]
        recovery:
          max_attempts_per_object: 3
          table:
            grasp.miss: [{action: skip_object}]
        timeouts_s: {grasp: 12}
    """))
    assert mission.world.per_class == 1 and mission.world.seed == 4
    assert mission.controller.name == "ik_tuned"
    assert mission.faults[0].name == "grasp.miss" and mission.faults[0].attempt == 1
    assert mission.recovery.table["grasp.miss"] == (Rung("skip_object", 0),)
    assert mission.recovery.max_attempts_per_object == 3
    assert mission.timeouts_s["grasp"] == 12


def test_every_problem_is_reported_at_once_with_file_line_column_and_field(tmp_path):
    path = _write(tmp_path, """
        name: broken
        wrold: {}
        world:
          objects: machine_shp
          per_class: "two"
          seed: -1
          reality: [no_such_reality]
          ids: [batery_box_1]
        robot: {controller: cylindr}
        grasp: {policy: dexnet9}
        faults:
          - {fault: grasp.mis, attempt: 1}
          - {fault: grasp.miss}
        recovery:
          table:
            grasp.miss: [{action: dance}]
        timeouts_s: {grasp: 0}
    """)
    with pytest.raises(ConfigError) as caught:
        load_mission(path)
    lines = [str(p) for p in caught.value.problems]
    text = "\n".join(lines)
    expected = [
        f"{path}:3:1: wrold: unknown key 'wrold'; did you mean 'world'?",
        f"{path}:5:12: world.objects: unknown object set 'machine_shp'; did you mean "
        "'machine_shop'?",
        f"{path}:6:14: world.per_class: expected a number, got 'two'",
        f"{path}:7:9: world.seed: -1 is outside the range [0, None]",
        f"{path}:8:13: world.reality[0]: no packaged reality or file 'no_such_reality'",
        f"{path}:9:9: world.ids[0]: no object with id 'batery_box_1'; did you mean",
        f"{path}:10:21: robot.controller: unknown controller 'cylindr'; did you mean 'cylinder'?",
        f"{path}:11:17: grasp.policy: unknown grasp policy 'dexnet9'",
        f"{path}:13:5: faults[0]: unknown fault 'grasp.mis'; did you mean 'grasp.miss'?",
        f"{path}:14:5: faults[1]: give exactly one of 'attempt'",
        f"{path}:17:27: recovery.table.grasp.miss[0].action: unknown recovery action 'dance'",
        f"{path}:18:21: timeouts_s.grasp: 0 is outside the range [1.0, 3600.0]",
    ]
    for line in expected:
        assert line in text, f"missing: {line}\n--- got:\n{text}"
    assert len(lines) == len(expected)


def test_validate_exits_2_listing_problems_without_a_traceback(tmp_path, capsys):
    good = MISSIONS[0]
    bad = _write(tmp_path, "world: {objects: shelves}\n")
    assert main(["validate", str(good), str(bad)]) == 2
    err = capsys.readouterr().err
    assert f"{bad}:1:18: world.objects: unknown object set 'shelves'" in err
    assert "Traceback" not in err


def test_run_validates_first_and_exits_2_on_a_bad_mission(tmp_path, capsys):
    bad = _write(tmp_path, "robot: {controller: teleport}\n")
    assert main(["run", str(bad)]) == 2
    assert "robot.controller: unknown controller 'teleport'" in capsys.readouterr().err


def test_a_bad_inject_spec_exits_2(capsys):
    assert main(["run", str(MISSIONS[0]), "--inject", "grasp.mis@1"]) == 2
    assert "--inject: unknown fault 'grasp.mis'" in capsys.readouterr().err


def test_invalid_yaml_is_a_located_problem(tmp_path):
    problems = validate([_write(tmp_path, "world: [\n")])
    assert len(problems) == 1 and "invalid YAML" in problems[0].message
