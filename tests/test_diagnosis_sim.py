"""The sim side of a diagnosis: simulated on seeds of its own, kept on disk by code version and
reused, and never laid out from anything in the real logs."""

import json

import pytest

from executive.cli import main
from executive.diagnosis import sim_logs as sim_module
from executive.diagnosis.collect import TRUTH_DIR
from executive.diagnosis.sim_logs import CACHE_ENV, SIM_SEED_BASE

ONE_BOX = "world: {ids: [battery_box_1], seed: 3}\n"


@pytest.fixture(scope="module")
def one_box(tmp_path_factory):
    folder = tmp_path_factory.mktemp("one_box")
    mission = folder / "one_box.yaml"
    mission.write_text(ONE_BOX)
    real = folder / "real"
    assert main(["collect", str(mission), "--reality", "workshop", "--trials", "1",
                 "--seed", "5", "--out", str(real), "--json"]) == 0
    return mission, real


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    """One simulation cache for the module: the drawn sim is simulated once and reused."""
    return tmp_path_factory.mktemp("cache")


def test_diagnose_simulates_the_mission_once_on_its_own_seeds(one_box, cache, tmp_path,
                                                              monkeypatch):
    mission, real = one_box
    monkeypatch.setenv(CACHE_ENV, str(cache))
    calls = []
    collect = sim_module.collect
    monkeypatch.setattr(sim_module, "collect", lambda *a, **k: calls.append(a) or collect(*a, **k))
    args = ["diagnose", "--real", str(real), "--mission", str(mission), "--sim-trials", "1",
            "--where-only", "--json", "--out"]
    assert main([*args, str(tmp_path / "first")]) == 0
    assert main([*args, str(tmp_path / "second")]) == 0
    assert len(calls) == 1  # the second diagnosis reused the first one's simulation
    (folder,) = (cache / "sim").iterdir()
    seeds = sorted(json.loads(p.read_text())["seed"] for p in (folder / TRUTH_DIR).iterdir())
    assert seeds == [SIM_SEED_BASE]
    first = json.loads((tmp_path / "first" / "report.json").read_text())
    assert set(first["stages"]) == {"perceive", "choose", "plan", "align", "grasp", "verify",
                                    "transport", "drop", "return"}


def test_seed_and_truth_in_the_real_logs_change_nothing(one_box, cache, tmp_path, monkeypatch):
    import shutil
    mission, real = one_box
    monkeypatch.setenv(CACHE_ENV, str(cache))
    altered = tmp_path / "altered"
    shutil.copytree(real, altered)
    shutil.rmtree(altered / TRUTH_DIR)
    log = next(altered.glob("*.jsonl"))
    lines = [json.loads(line) for line in log.read_text().splitlines()]
    lines[0]["seed"] = SIM_SEED_BASE  # were the sim to use it, it would copy the real scene
    for r in lines[1:]:
        r["truth"] = {"object": "battery_box_1", "class": "box"}
    log.write_text("\n".join(json.dumps(r) for r in lines) + "\n")
    reports = []
    for folder in (real, altered):
        out = tmp_path / folder.name / "report"
        assert main(["diagnose", "--real", str(folder), "--mission", str(mission),
                     "--sim-trials", "1", "--where-only", "--json", "--out", str(out)]) == 0
        reports.append((out / "report.json").read_bytes())
    assert reports[0] == reports[1]
    assert len(list((cache / "sim").iterdir())) == 1  # both used the one drawn simulation


def test_an_observed_scene_is_rebuilt_where_the_robot_saw_it(one_box, tmp_path, monkeypatch):
    from executive.diagnosis.scenes import observed_layout
    from executive.record.log_reader import read_logs
    mission, real = one_box
    (trial,) = read_logs(real).trials
    ((object_id, x, y, _),) = observed_layout(trial)
    true = json.loads(next((real / TRUTH_DIR).iterdir()).read_text())["scene"][0]
    from executive.world.catalogue.objects import by_id
    assert by_id(object_id).cls == true["class"] == "box"
    assert abs(x - true["position"][0]) < 0.03 and abs(y - true["position"][1]) < 0.03
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "cache"))
    assert main(["diagnose", "--real", str(real), "--mission", str(mission), "--scenes",
                 "observed", "--where-only", "--json"]) == 0
    (folder,) = (tmp_path / "cache" / "sim").iterdir()
    sim_scene = json.loads(next((folder / TRUTH_DIR).iterdir()).read_text())["scene"]
    assert [o["object"] for o in sim_scene] == [object_id]
    assert abs(sim_scene[0]["position"][0] - x) < 0.02
