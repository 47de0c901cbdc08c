"""The label file (JSON Lines, executive.grasp_labels/1) and the frame .npz labels are given on."""

import json

import numpy as np
import pytest

from executive.skills.preference.labels import (
    SCHEMA,
    Correction,
    FrameFileError,
    GraspLabel,
    ImageGrasp,
    LabelFileError,
    append_label,
    read_frame,
    read_labels,
    write_frame,
)

GRASP = ImageGrasp(u=321.5, v=198.0, angle=-0.4, width_px=74.8, depth=0.975)
TIME = "2025-05-01T10:02:11+00:00"


def label(**changes) -> GraspLabel:
    fields = dict(frame="seed3.npz", object=0, grasp=GRASP, operator="ana", time=TIME,
                  label="good")
    fields.update(changes)
    return GraspLabel(**fields)


def line(**changes) -> str:
    record = label().as_dict()
    for key, value in changes.items():
        if value is None:
            record.pop(key, None)
        else:
            record[key] = value
    return json.dumps(record)


def test_labels_round_trip_through_the_file(tmp_path):
    path = tmp_path / "labels.jsonl"
    written = [label(), label(label=None, score=0.25, object="scoop_1"),
               label(label="bad", correction=Correction(4.0, -2.5, 0.1), operator="ben")]
    for each in written:
        append_label(path, each)
    assert read_labels(path) == written
    first = json.loads(path.read_text().splitlines()[0])
    assert first["schema"] == SCHEMA and "score" not in first and "correction" not in first
    assert written[0].frame_path(path) == tmp_path / "seed3.npz"


def test_appending_keeps_every_earlier_line_and_ends_a_line_cut_short(tmp_path):
    path = tmp_path / "labels.jsonl"
    append_label(path, label())
    before = path.read_bytes()
    append_label(path, label(label="bad"))
    assert path.read_bytes().startswith(before)
    with open(path, "ab") as out:  # a crash in the middle of a write
        out.write(b'{"schema": "executive.gra')
    append_label(path, label(score=0.5))
    lines = path.read_text().splitlines()
    assert len(lines) == 4 and json.loads(lines[3])["score"] == 0.5
    with pytest.raises(LabelFileError) as err:
        read_labels(path)
    assert len(err.value.problems) == 1
    assert err.value.problems[0].startswith(f"{path}:3: not a JSON object")


def test_a_malformed_file_is_rejected_naming_every_bad_line_and_field_at_once(tmp_path):
    path = tmp_path / "labels.jsonl"
    lines = [
        line(),                                                   # 1 good
        line(score=1.4),                                          # 2
        "{not json",                                              # 3
        "",                                                       # 4 blank: skipped
        line(label="maybe", grasp={"u": 1, "v": 2, "angle": 0, "width_px": -3, "depth": 1}),
        line(label=None),                                         # 6 no judgement
        line(schema="executive.grasp_labels/2", operator=None),   # 7
        line(time="yesterday", object=-1, frame="/abs/seed3.npz"),  # 8
        line(correction={"du": 1, "dv": "2"}, scroe=0.3),         # 9
        "[1, 2]",                                                 # 10
    ]
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(LabelFileError) as err:
        read_labels(path)
    problems = err.value.problems
    expected = [
        f"{path}:2: score: 1.4 is outside [0, 1]",
        f"{path}:3: not a JSON object",
        f"{path}:5: grasp.width_px: -3 must be more than 0",
        f"{path}:5: label: \"maybe\" is not 'good' or 'bad'",
        f"{path}:6: label, score, correction: none given",
        f"{path}:7: operator: missing",
        f"{path}:7: schema: \"executive.grasp_labels/2\" is not '{SCHEMA}'",
        f"{path}:8: frame: '/abs/seed3.npz' is absolute",
        f"{path}:8: object: -1 is neither an instance index",
        f"{path}:8: time: \"yesterday\" is no ISO-8601 time",
        f"{path}:9: scroe: unknown field",
        f"{path}:9: correction.dv: \"2\" is not a finite number",
        f"{path}:9: correction.dtheta: missing",
        f"{path}:10: expected a JSON object",
    ]
    for start in expected:
        assert any(p.startswith(start) for p in problems), (start, problems)
    assert not any(p.startswith(f"{path}:1:") or p.startswith(f"{path}:4:") for p in problems)
    assert len(problems) == len(expected)
    assert str(err.value).count("\n") == len(expected) - 1


def test_a_label_is_checked_when_made_and_a_missing_file_is_named(tmp_path):
    with pytest.raises(LabelFileError, match=r"score: 2\.0 is outside \[0, 1\]"):
        label(score=2.0)
    with pytest.raises(LabelFileError, match="none given"):
        label(label=None)
    missing = tmp_path / "none.jsonl"
    with pytest.raises(LabelFileError, match=f"{missing}: cannot read the label file"):
        read_labels(missing)
    (tmp_path / "empty.jsonl").write_text("")
    assert read_labels(tmp_path / "empty.jsonl") == []


def synthetic_frame(h: int = 48, w: int = 64) -> dict:
    rng = np.random.default_rng(0)
    return dict(rgb=rng.integers(0, 255, (h, w, 3), dtype=np.uint8),
                depth=np.full((h, w), 0.95, np.float32),
                intrinsics=(60.0, 60.0, w / 2, h / 2),
                candidates=np.array([[30.0, 20.0, 0.3, 25.0, 0.94],
                                     [10.0, 12.0, -1.2, 20.0, 0.95]]),
                quality=np.array([0.9, 0.4]))


def test_frames_round_trip_and_bad_ones_name_the_file_and_array(tmp_path):
    arrays = synthetic_frame()
    path = write_frame(tmp_path / "f.npz", **arrays, camera_pose=np.eye(4),
                       objects=np.array([0, 1]))
    frame = read_frame(path)
    assert np.array_equal(frame.rgb, arrays["rgb"]) and frame.depth.dtype == np.float32
    assert frame.intrinsics == arrays["intrinsics"] and frame.grasp(1).angle == -1.2
    assert frame.object_of(1) == 1 and frame.camera_pose.shape == (4, 4)
    plain = read_frame(write_frame(tmp_path / "g.npz", **arrays))
    assert plain.camera_pose is None and plain.object_of(1) == 0

    with pytest.raises(FrameFileError, match=f"{tmp_path / 'none.npz'}: no such file"):
        read_frame(tmp_path / "none.npz")
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(FrameFileError, match="junk.npz: not a readable .npz"):
        read_frame(tmp_path / "junk.npz")
    np.savez(tmp_path / "short.npz", rgb=arrays["rgb"], depth=arrays["depth"][:5],
             intrinsics=[1, 2, 3], candidates=np.zeros((2, 4)), quality=np.zeros(3))
    with pytest.raises(FrameFileError) as err:
        read_frame(tmp_path / "short.npz")
    named = [p.split(":")[1].strip() for p in err.value.problems]
    assert named == ["depth", "intrinsics", "candidates", "quality"]
    assert all(p.startswith(f"{tmp_path / 'short.npz'}: ") for p in err.value.problems)
    np.savez(tmp_path / "part.npz", rgb=arrays["rgb"])
    with pytest.raises(FrameFileError, match="part.npz: depth: missing"):
        read_frame(tmp_path / "part.npz")
    with pytest.raises(FrameFileError, match="candidates: expected"):
        write_frame(tmp_path / "bad.npz", **{**arrays, "candidates": np.zeros(3)})
    assert not (tmp_path / "bad.npz").exists()
