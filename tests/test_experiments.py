"""The world's checks against the paper: Table I ordering, depth noise, speed, the commands."""

import json

import pytest

from executive.cli import main
from executive.experiments.imprecision import Trial, imprecision, run_trial, target_grid
from executive.experiments.noise import depth_noise_study
from executive.skills.control import CONTROLLERS
from executive.world.reality import NOMINAL, load_reality, reality_path


@pytest.fixture(scope="module")
def hsr():
    return load_reality(reality_path("hsr"))


@pytest.fixture(scope="module")
def table_one(hsr):
    return imprecision(16, hsr, seed=0, workers=2)["controllers"]


def test_table_one_orders_the_controllers_ik_then_tuned_then_cylinder(table_one):
    errors = [table_one[c]["err_mm"] for c in ("ik", "ik_tuned", "cylinder")]
    assert errors[0] > errors[1] > errors[2]


def test_table_one_errors_are_of_the_papers_size(table_one):
    for row in table_one.values():
        assert row["err_mm"] == pytest.approx(row["paper_err_mm"], rel=0.3)


def test_a_nominal_world_reaches_every_target_within_a_millimetre():
    result = imprecision(4, NOMINAL, seed=0)["controllers"]
    assert all(row["err_mm"] < 1.5 for row in result.values())


def test_the_same_trial_gives_the_same_error(hsr):
    trial = Trial(CONTROLLERS["ik_tuned"], target_grid(1)[0], 7, hsr)
    assert run_trial(trial) == run_trial(trial)


def test_the_noise_study_measures_the_centre_quieter_than_the_corners(hsr):
    result = depth_noise_study(hsr, frames=8)
    assert result["sigma_center_mm"] == pytest.approx(2.0, abs=0.8)
    assert result["sigma_corner_mm"] > 3 * result["sigma_center_mm"]
    assert len(result["boxes"]) == 24


def test_world_commands_print_the_documented_json(capsys):
    assert main(["world", "objects", "--json"]) == 0
    objects = json.loads(capsys.readouterr().out)["objects"]
    assert len(objects) == 65
    assert set(objects[0]) >= {"id", "class", "level", "mass_kg", "size_m"}
    # Nominal: the open-loop pick (the grasp from the truth) lands the box in its bin; in the
    # hsr reality it does so on about 3 seeds of 4 (17 of 24, seeds 0-23).
    assert main(["world", "speed", "--nominal", "--json"]) == 0
    speed = json.loads(capsys.readouterr().out)
    assert speed["placed_in_bin"] is True
    assert speed["realtime_factor"] > 0 and speed["render_ms"] > 0


def test_the_imprecision_command_prints_a_table_beside_the_paper(capsys):
    assert main(["world", "imprecision", "--trials", "2"]) == 0
    out = capsys.readouterr().out
    assert "Table I" in out and "cylinder" in out and "10.5" in out


def test_snapshot_writes_a_picture(tmp_path, capsys):
    out = tmp_path / "view.png"
    assert main(["world", "snapshot", "--out", str(out), "--json"]) == 0
    assert out.stat().st_size > 10_000
    assert json.loads(capsys.readouterr().out)["width"] == 1920
