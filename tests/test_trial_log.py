"""The trial log (schema 2): stages read from the tree, every stage's signals, logs collected as
a robot writes them (no seed, no truth), and a reader that locates every problem."""

import json

import pytest

from executive.cli import main
from executive.diagnosis.collect import TRUTH_DIR
from executive.record.log_reader import LogError, read_log, read_logs
from executive.record.trial_log import SCHEMA

TWO_OBJECTS = "guard/missions/two_objects.yaml"
ONE_OBJECT = "tests/missions/one_object.yaml"
"""The cheapest whole mission, for comparing workers."""
STAGE_SIGNALS = {
    "perceive": {"floor_residual_mm", "floor_tilt_deg", "floor_height_mm", "floor_rgb_mean",
                 "invalid_depth_fraction"},
    "plan": {"quality", "planned_height_mm"},
    "align": {"close_offset_mm", "quality", "planned_height_mm"},
    "grasp": {"seen_width_mm", "opening_mm", "seen_size_mm", "grip_force_n", "close_width_mm"},
    "verify": {"lift_width_mm", "hold_width_mm"},
    "transport": {"leg_widths_mm"},
    "drop": {"release_width_mm"},
    "return": {"localisation_residual_mm", "localisation_residual_deg"},
}


@pytest.fixture(scope="module")
def collected(tmp_path_factory):
    """One trial of the two-object mission collected in the hsr reality."""
    out = tmp_path_factory.mktemp("real")
    assert main(["collect", TWO_OBJECTS, "--reality", "hsr", "--trials", "1", "--seed", "3",
                 "--out", str(out), "--json"]) == 0
    return out


def _lines(path):
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_a_collected_log_names_its_stages_and_carries_no_seed_and_no_truth(collected):
    records = _lines(collected / "trial_0001.jsonl")
    header = records[0]
    assert header["schema"] == SCHEMA
    assert header["stages"] == ["perceive", "choose", "plan", "align", "grasp", "verify",
                                "transport", "drop", "return"]
    assert "seed" not in header
    assert all("truth" not in r for r in records)
    truth = json.loads((collected / TRUTH_DIR / "trial_0001.json").read_text())
    assert truth["seed"] == 3
    assert len(truth["record_truth"]) == len(records) - 1  # one per record, in order
    assert {o["object"] for o in truth["scene"]} == {o["id"] for o in truth["objects"]}


def test_every_stage_record_carries_its_stages_signals(collected):
    stage_records = [r for r in _lines(collected / "trial_0001.jsonl")[1:]
                     if r["type"] == "stage" and r["outcome"] == "success"
                     and "skipped" not in r["outputs"]]
    seen = {r["stage"] for r in stage_records}
    assert set(STAGE_SIGNALS) <= seen
    for r in stage_records:
        assert STAGE_SIGNALS.get(r["stage"], set()) <= set(r["signals"]), r["stage"]


def test_survey_detections_carry_what_a_scene_is_rebuilt_from(collected):
    perceive = next(r for r in _lines(collected / "trial_0001.jsonl")
                    if r.get("stage") == "perceive" and r["outcome"] == "success")
    for d in perceive["outputs"]["detections"]:
        assert {"centroid", "label", "footprint_m", "yaw_rad", "height_m"} <= set(d)
        assert d["footprint_m"][0] >= d["footprint_m"][1] > 0


def test_the_reader_drops_seed_and_truth_whatever_they_say(collected, tmp_path):
    lines = _lines(collected / "trial_0001.jsonl")
    plain, _ = read_log(collected / "trial_0001.jsonl")
    lines[0]["seed"] = 999
    for r in lines[1:]:
        r["truth"] = {"object": "made_up", "class": "nuts"}
    altered = tmp_path / "altered.jsonl"
    altered.write_text("\n".join(json.dumps(r) for r in lines) + "\n")
    read, _ = read_log(altered)
    assert "seed" not in read.header
    assert read.records == plain.records
    assert read.header == plain.header


def test_run_log_carries_seed_and_truth_for_scoring(tmp_path):
    log = tmp_path / "run.jsonl"
    assert main(["run", TWO_OBJECTS, "--seed", "2", "--log", str(log), "--json",
                 "--reality", "hsr"]) in (0, 1)
    records = _lines(log)
    assert records[0]["seed"] == 2
    assert all("truth" in r for r in records[1:] if r["type"] == "stage")


def _write_log(path, records):
    header = {"schema": SCHEMA, "type": "header", "stages": ["perceive", "grasp"]}
    path.write_text("\n".join(json.dumps(r) if isinstance(r, dict) else r
                              for r in [header, *records]) + "\n")
    return path


GOOD = {"type": "stage", "stage": "perceive", "outcome": "success", "sim_s": 1.0,
        "signals": {}}


def test_a_corrupt_and_a_truncated_line_are_named_by_file_and_line(tmp_path):
    path = _write_log(tmp_path / "bad.jsonl", [GOOD, "{not json", GOOD, '{"type": "sta'])
    with pytest.raises(LogError) as err:
        read_log(path)
    text = str(err.value)
    assert f"{path}:3: corrupt JSON" in text
    assert f"{path}:5: corrupt JSON" in text and "truncated" in text


def test_every_bad_field_of_a_record_is_reported_at_once(tmp_path):
    bad = {"type": "stage", "stage": "fly", "outcome": "maybe", "sim_s": "long"}
    path = _write_log(tmp_path / "fields.jsonl", [bad])
    with pytest.raises(LogError) as err:
        read_log(path)
    fields = {p.field for p in err.value.problems}
    assert fields == {"stage", "outcome", "sim_s", "signals"}
    assert all(p.line == 2 for p in err.value.problems)


def test_a_version_1_log_is_refused_with_what_to_do(tmp_path):
    path = tmp_path / "old.jsonl"
    path.write_text(json.dumps({"schema": "executive.trial_log/1", "type": "header"}) + "\n")
    with pytest.raises(LogError, match=r"old.jsonl:1: schema: .*executive collect"):
        read_log(path)


def test_a_log_of_another_schema_is_refused(tmp_path):
    path = tmp_path / "other.jsonl"
    path.write_text(json.dumps({"schema": "someone.else/3", "type": "header"}) + "\n")
    with pytest.raises(LogError, match="not a trial log of this project"):
        read_log(path)


def test_an_empty_folder_is_refused(tmp_path):
    with pytest.raises(LogError, match="holds no trial log"):
        read_logs(tmp_path)


def test_skip_bad_uses_the_rest_and_counts_what_it_skipped(tmp_path):
    _write_log(tmp_path / "a.jsonl", [GOOD, "{broken", GOOD])
    (tmp_path / "notes.txt").write_text("not a log")
    (tmp_path / "b.jsonl").write_text(json.dumps({"schema": "x", "type": "header"}) + "\n")
    with pytest.raises(LogError):
        read_logs(tmp_path)
    result = read_logs(tmp_path, skip_bad=True)
    assert len(result.trials) == 1 and len(result.trials[0].records) == 2
    assert len(result.skipped) == 3


def test_skip_bad_still_refuses_a_folder_with_no_usable_trial(tmp_path):
    (tmp_path / "b.jsonl").write_text("{broken\n")
    with pytest.raises(LogError):
        read_logs(tmp_path, skip_bad=True)


def test_a_folder_is_read_without_opening_its_truth(collected, monkeypatch):
    opened = []
    real_read_text = type(collected).read_text

    def spying_read_text(self, *args, **kwargs):
        opened.append(self)
        return real_read_text(self, *args, **kwargs)

    monkeypatch.setattr(type(collected), "read_text", spying_read_text)
    result = read_logs(collected)
    assert len(result.trials) == 1
    assert not any(TRUTH_DIR in p.parts for p in opened)


def test_an_unknown_reality_for_collect_exits_2(tmp_path, capsys):
    assert main(["collect", TWO_OBJECTS, "--reality", "nowhere", "--trials", "1",
                 "--out", str(tmp_path)]) == 2
    assert "nowhere" in capsys.readouterr().err


def test_one_worker_and_two_collect_the_same_logs_apart_from_wall_clock_time(tmp_path):
    import importlib.util
    import sys
    from pathlib import Path

    # The guard's list of wall-clock fields: the one place that says what may differ.
    spec = importlib.util.spec_from_file_location("guard_run", Path("guard/run.py"))
    guard = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("guard_run", guard)
    spec.loader.exec_module(guard)
    logs = {}
    for workers in ("1", "2"):
        out = tmp_path / f"w{workers}"
        assert main(["collect", ONE_OBJECT, "--reality", "hsr", "--trials", "2", "--seed", "5",
                     "--out", str(out), "--workers", workers, "--json"]) == 0
        logs[workers] = {p.name: [guard.strip_wall_clock(r) for r in _lines(p)]
                         for p in sorted(out.glob("*.jsonl"))}
    assert len(logs["1"]) == 2
    assert logs["1"] == logs["2"]
