"""Bad input: a bad mission or reality file, or a bad flag, is a located error and exit 2.

Each test feeds one kind of input that used to crash (a traceback, a hang, the wrong exit
status) and checks the command line reports it as FILE:LINE:COL: field: message, every problem
at once, with exit status 2 and no traceback. No test runs a mission or starts a simulation.
"""

import pickle
import sys
import textwrap
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

from executive.cli import main
from executive.configfile import ConfigError, Problem
from executive.world.reality import load_reality


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def _exits_2(argv, capsys):
    """Return what the command wrote on stderr, after checking it exited 2 with no
    traceback."""
    assert main([str(a) for a in argv]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return err


def _mission_naming(tmp_path, reality):
    return _write(tmp_path, "m.yaml", f"world: {{reality: [{reality}]}}\n")


@pytest.fixture
def plugins(tmp_path, monkeypatch):
    """Return a function writing a plugin module into a folder on sys.path; the modules are
    forgotten afterwards."""
    monkeypatch.syspath_prepend(str(tmp_path))
    written = []

    def write(module, text):
        (tmp_path / f"{module}.py").write_text(textwrap.dedent(text))
        written.append(module)

    yield write
    for module in written:
        sys.modules.pop(module, None)


# -- the YAML loader --------------------------------------------------------------------------


def test_a_file_that_is_not_utf8_is_a_located_error(tmp_path, capsys):
    utf16 = tmp_path / "utf16.yaml"
    utf16.write_text("name: café\n", encoding="utf-16")
    latin1 = tmp_path / "latin1.yaml"
    latin1.write_bytes("name: ok\ndescription: café\n".encode("latin-1"))
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR")
    err = _exits_2(["validate", utf16, latin1, binary], capsys)
    assert f"{utf16}:1:1: <top>: the file is UTF-16 text; save it as UTF-8" in err
    assert f"{latin1}:2:17: <top>: not UTF-8 text: byte 0xe9 cannot be read" in err
    assert f"{binary}:1:1: <top>: not UTF-8 text: byte 0x89" in err


def test_tagged_scalars_that_cannot_be_read_are_located_errors(tmp_path, capsys):
    path = _write(tmp_path, "m.yaml", """\
        name: !foo bar
        description: !!python/name:os.system ''
        outputs: {report: !!binary '@@'}
        world:
          seed: !!int abc
          per_class: !!bool maybe
          ids: [2024-02-30]
    """)
    err = _exits_2(["validate", path], capsys)
    for line in [f"{path}:1:7: name: unsupported YAML tag '!foo'",
                 f"{path}:2:14: description: unsupported YAML tag '!!python/name:os.system'",
                 f"{path}:3:19: outputs.report: unsupported YAML tag '!!binary'",
                 f"{path}:5:9: world.seed: 'abc' is not a valid whole number",
                 f"{path}:6:14: world.per_class: 'maybe' is not a valid true/false value",
                 f"{path}:7:9: world.ids[0]: '2024-02-30' is not a valid date"]:
        assert line in err, f"missing: {line}\n--- got:\n{err}"


def test_a_self_referencing_alias_or_deep_nesting_is_a_located_error(tmp_path, capsys):
    looped = _write(tmp_path, "looped.yaml", "description: &a [*a]\n")
    deep = _write(tmp_path, "deep.yaml", "world: " + "[" * 400 + "]" * 400 + "\n")
    err = _exits_2(["validate", looped, deep], capsys)
    assert f"{looped}:1:14: description[0]: an alias refers to the value that contains it" \
           in err
    assert f"{deep}:1:" in err and "nested more than 64 deep" in err


def test_a_duplicate_key_is_a_located_error(tmp_path, capsys):
    path = _write(tmp_path, "m.yaml", """\
        name: first
        world: {seed: 1, seed: 2}
        name: second
    """)
    err = _exits_2(["validate", path], capsys)
    assert f"{path}:2:18: world.seed: duplicate key 'seed'; it is first given on line 2" in err
    assert f"{path}:3:1: name: duplicate key 'name'; it is first given on line 1" in err


def test_an_alias_bomb_is_refused_quickly(tmp_path, capsys):
    lines = ['a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    for prev, name in zip("abcdefgh", "bcdefghi", strict=True):
        lines.append(f"{name}: &{name} [{','.join([f'*{prev}'] * 9)}]")
    path = _write(tmp_path, "bomb.yaml", "\n".join(lines) + "\n")
    assert path.stat().st_size < 400
    started = time.perf_counter()
    err = _exits_2(["validate", path], capsys)
    assert time.perf_counter() - started < 5.0
    assert f"{path}:" in err and "the file expands to more than 10000 values" in err


def test_nan_and_infinity_are_refused_by_number_checks(tmp_path, capsys):
    path = _write(tmp_path, "m.yaml", "timeouts_s: {grasp: .nan, drop: .inf, plan: -.inf}\n")
    err = _exits_2(["validate", path], capsys)
    assert f"{path}:1:21: timeouts_s.grasp: expected a finite number, got nan" in err
    assert "timeouts_s.drop: expected a finite number, got inf" in err
    assert "timeouts_s.plan: expected a finite number, got -inf" in err


def test_messages_escape_control_characters_and_hide_parser_internals(tmp_path, capsys):
    keyed = _write(tmp_path, "keyed.yaml", "? [a, b]\n: 1\n")
    path = _write(tmp_path, "m.yaml", """\
        robot: {controller: "\\e[2Jred\\0"}
        world: {objects: {a: 1}}
        "\\e[31mgrasp": {}
    """)
    err = _exits_2(["validate", keyed, path], capsys)
    assert "\x1b" not in err and "\x00" not in err
    assert "Node" not in err and "tag=" not in err
    assert f"{keyed}:1:3: <top>: a key must be plain text, not a list or mapping" in err
    assert "robot.controller: unknown controller '\\x1b[2Jred\\x00'" in err
    assert "world.objects: expected one of ['machine_shop', 'benchmark'] for the object set, " \
           "got a mapping" in err
    assert "unknown key '\\x1b[31mgrasp'" in err


def test_a_key_typed_in_the_wrong_case_gets_a_did_you_mean(tmp_path, capsys):
    path = _write(tmp_path, "m.yaml", "WORLD: {}\nTimeouts_S: {}\nrobot: {Controller: x}\n")
    err = _exits_2(["validate", path], capsys)
    assert f"{path}:1:1: WORLD: unknown key 'WORLD'; did you mean 'world'?" in err
    assert "Timeouts_S: unknown key 'Timeouts_S'; did you mean 'timeouts_s'?" in err
    assert "robot.Controller: unknown key 'Controller'; did you mean 'controller'?" in err


# -- mission files ----------------------------------------------------------------------------


def test_an_unknown_timeout_stage_is_a_located_error_not_a_crash(tmp_path, capsys):
    path = _write(tmp_path, "m.yaml", "timeouts_s: {grap: 60, drop: 5}\n")
    err = _exits_2(["validate", path], capsys)
    assert f"{path}:1:14: timeouts_s.grap: unknown key 'grap'; did you mean 'grasp'?" in err


def test_a_description_that_is_not_text_is_a_located_error(tmp_path, capsys):
    path = _write(tmp_path, "m.yaml", "description: {a: 1}\nfaults: [{fault: [x]}]\n")
    err = _exits_2(["validate", path], capsys)
    assert f"{path}:1:14: description: expected text, got a mapping" in err
    assert f"{path}:2:18: faults[0].fault: expected text, got a list" in err


def test_an_output_path_that_cannot_be_written_is_located_in_the_mission(tmp_path, capsys):
    (tmp_path / "a_folder").mkdir()
    path = _write(tmp_path, "m.yaml", f"""\
        outputs:
          report: {tmp_path / "a_folder"}
          log: {tmp_path / "m.yaml" / "x.jsonl"}
        """)
    err = _exits_2(["validate", path], capsys)
    assert f"{path}:2:11: outputs.report: " in err and "is a folder, not a file" in err
    assert f"{path}:3:8: outputs.log: " in err and "is a file, not a folder" in err


# -- reality files and their plugins ----------------------------------------------------------


def test_an_effect_type_that_is_no_module_path_is_a_located_error(tmp_path, capsys):
    path = _write(tmp_path, "r.yaml", """\
        effects:
          - type: ":X"
          - type: ".rel:X"
          - type: "executive.world.effects:Effect"
          - type: [depth_noise]
    """)
    err = _exits_2(["world", "effects", "--reality", path], capsys)
    assert f"{path}:2:11: effects[0].type: ':X' is not a 'module:Class' name" in err
    assert f"{path}:3:11: effects[1].type: '.rel:X' is not a 'module:Class' name" in err
    assert f"{path}:4:11: effects[2].type: 'Effect' in module 'executive.world.effects' is " \
           "not an Effect subclass" in err
    assert f"{path}:5:11: effects[3].type: expected an effect name or 'module:Class', got " \
           "a list" in err


def test_a_plugin_module_that_fails_on_import_is_a_located_error(tmp_path, capsys, plugins):
    plugins("raises_on_import", "raise RuntimeError('no camera attached')\n")
    plugins("bad_syntax", "def broken(:\n")
    plugins("exits_on_import", "import sys\nsys.exit(7)\n")
    path = _write(tmp_path, "r.yaml", """\
        effects:
          - type: raises_on_import:Glare
          - type: bad_syntax:Glare
          - type: exits_on_import:Glare
          - type: depth_noize
    """)
    err = _exits_2(["validate", _mission_naming(tmp_path, path)], capsys)
    assert f"{path}:2:11: effects[0].type: importing module 'raises_on_import' failed: " \
           "RuntimeError: no camera attached" in err
    assert f"{path}:3:11: effects[1].type: importing module 'bad_syntax' failed: " \
           "SyntaxError" in err
    assert f"{path}:4:11: effects[2].type: module 'exits_on_import' called sys.exit(7)" in err
    assert f"{path}:5:11: effects[3].type: unknown effect 'depth_noize'" in err


def test_a_plugin_class_that_fails_or_declares_a_bad_prior_is_a_located_error(
        tmp_path, capsys, plugins):
    plugins("bad_classes", """\
        from executive.world.effects import Effect

        class Fails(Effect):
            name = "fails"
            def __init__(self, **params):
                raise ValueError("needs a calibration file")

        class NoDict(Effect):
            prior = [("gain", 1.0, 2.0)]

        class Backwards(Effect):
            prior = {"gain": (2.0, 1.0)}

        class Words(Effect):
            prior = {"gain": ("low", "high")}

        class FailsOnReset(Effect):
            def reset(self, rng):
                raise KeyError("offset")
    """)
    path = _write(tmp_path, "r.yaml", """\
        effects:
          - type: bad_classes:Fails
          - type: bad_classes:NoDict
          - type: bad_classes:Backwards
          - type: bad_classes:Words
          - type: bad_classes:FailsOnReset
    """)
    err = _exits_2(["world", "effects", "--reality", path], capsys)
    assert f"{path}:2:11: effects[0].type: effect 'bad_classes:Fails' failed as it was made: " \
           "ValueError: needs a calibration file" in err
    assert f"{path}:3:11: effects[1].type: effect class 'bad_classes:NoDict' has a prior that " \
           "is not a mapping" in err
    assert f"{path}:4:11: effects[2].type: effect class 'bad_classes:Backwards' has a " \
           "malformed prior for 'gain'" in err
    assert f"{path}:5:11: effects[3].type: effect class 'bad_classes:Words' has a malformed " \
           "prior for 'gain'" in err
    assert f"{path}:6:11: effects[4].type: effect 'bad_classes:FailsOnReset' failed" in err


# -- flags ------------------------------------------------------------------------------------

MISSION = "missions/machine_shop.yaml"


@pytest.mark.parametrize("argv, flag", [
    (["run", MISSION, "--seed", "-1"], "--seed"),
    (["grasp", "plan", "--depth", "d.npy", "--intrinsics", "1,1,1,1", "--seed", "-1"],
     "--seed"),
    (["bench", "grasp", "--seed", "-1"], "--seed"),
    (["world", "imprecision", "--seed", "-1"], "--seed"),
    (["bench", "grasp", "--attempts", "0"], "--attempts"),
    (["bench", "grasp", "--objects", "abc"], "--objects"),
    (["bench", "grasp", "--objects", "999"], "--objects"),
    (["bench", "declutter", MISSION, "--seeds", "abc"], "--seeds"),
    (["bench", "declutter", MISSION, "--seeds", "5-1"], "--seeds"),
    (["bench", "declutter", MISSION, "--workers", "0"], "--workers"),
    (["bench", "grasp", "--workers", "-3"], "--workers"),
    (["world", "imprecision", "--trials", "0"], "--trials"),
    (["world", "imprecision", "--trials", "-1"], "--trials"),
    (["world", "imprecision", "--workers", "0"], "--workers"),
    (["collect", MISSION, "--trials", "0", "--out", "o"], "--trials"),
    (["collect", MISSION, "--trials", "1", "--workers", "0", "--out", "o"], "--workers"),
    (["diagnose", "--real", "r", "--workers", "0"], "--workers"),
    (["diagnose", "--real", "r", "--sim-trials", "0"], "--sim-trials"),
    (["bench", "declutter", MISSION, "--inject", "grasp.mis@1"], "--inject"),
])
def test_a_bad_flag_is_refused_up_front_naming_it(argv, flag, capsys):
    err = _exits_2(argv, capsys)
    assert flag in err


# -- worker processes -------------------------------------------------------------------------


def _load_missing_reality(path: str) -> None:
    load_reality(path)


def test_a_config_error_survives_pickling_and_a_worker_process(tmp_path):
    error = ConfigError([Problem("f.yaml", 3, 4, "effects[0]", "bad"),
                         Problem("e.yaml", 1, 1, "", "worse")])
    copy = pickle.loads(pickle.dumps(error))
    assert isinstance(copy, ConfigError) and copy.problems == error.problems
    assert str(copy) == str(error)
    with ProcessPoolExecutor(max_workers=1) as pool, pytest.raises(ConfigError) as caught:
        pool.submit(_load_missing_reality, str(tmp_path / "missing.yaml")).result()
    assert "missing.yaml:0:0: <top>: cannot read file" in str(caught.value.problems[0])


def test_the_bench_commands_check_their_files_before_starting_workers(tmp_path, capsys):
    err = _exits_2(["bench", "grasp", "--reality", tmp_path / "missing.yaml", "--workers", "2"],
                   capsys)
    assert "--reality: '" in err and "missing.yaml' is no packaged reality" in err
    bad_mission = _write(tmp_path, "bad.yaml", "robot: {controller: teleport}\n")
    err = _exits_2(["bench", "declutter", bad_mission, "--workers", "2"], capsys)
    assert f"{bad_mission}:1:21: robot.controller: unknown controller 'teleport'" in err
    broken = _write(tmp_path, "broken.yaml", "effects: [{type: depth_noize}]\n")
    err = _exits_2(["bench", "declutter", _mission_naming(tmp_path, broken), "--workers", "2"],
                   capsys)
    assert f"{broken}:1:18: effects[0].type: unknown effect 'depth_noize'" in err


def test_validate_checks_the_reality_files_a_mission_names(tmp_path, capsys):
    broken = _write(tmp_path, "broken.yaml", """\
        effects:
          - type: jaw_arc
            params: {radius_mm: 5}
    """)
    mission = _mission_naming(tmp_path, broken)
    err = _exits_2(["validate", mission], capsys)
    assert f"{broken}:3:25: effects[0].params.radius_mm: 5 is outside the prior range" in err


# -- grasp plan's inputs -------------------------------------------------------------------------

INTRINSICS = "537.49,536.6,319.97,244.55"


def _depth(tmp_path, depth):
    path = tmp_path / "d.npy"
    np.save(path, depth)
    return str(path)


def _flat_depth(shape=(480, 640)):
    depth = np.full(shape, 0.9)
    depth[200:260, 300:360] = 0.85
    return depth


def test_grasp_plan_refuses_an_out_file_that_is_no_image(tmp_path, capsys):
    err = _exits_2(["grasp", "plan", "--depth", _depth(tmp_path, _flat_depth()),
                    "--intrinsics", INTRINSICS, "--out", str(tmp_path / "x.txt")], capsys)
    assert "--out: " in err and "x.txt' is no image file name" in err


def test_grasp_plan_writes_its_picture_into_a_folder_it_makes(tmp_path):
    out = tmp_path / "new" / "folder" / "grasps.png"
    assert main(["grasp", "plan", "--depth", _depth(tmp_path, _flat_depth()), "--intrinsics",
                 INTRINSICS, "--out", str(out), "--json"]) == 0
    assert out.stat().st_size > 0


def test_grasp_plan_names_infinite_depths_and_a_principal_point_outside_the_image(tmp_path,
                                                                                  capsys):
    depth = _flat_depth()
    depth[0, 0] = np.inf
    err = _exits_2(["grasp", "plan", "--depth", _depth(tmp_path, depth), "--intrinsics",
                    "537,536,700,244"], capsys)
    assert "holds infinite depths" in err and "millimetres" not in err
    err = _exits_2(["grasp", "plan", "--depth", _depth(tmp_path, _flat_depth()),
                    "--intrinsics", "537,536,700,244"], capsys)
    assert "principal point (700, 244) lies outside the 640 x 480 depth image" in err


def test_grasp_plan_names_a_camera_pose_that_is_no_matrix_of_numbers(tmp_path, capsys):
    pose = tmp_path / "pose.json"
    pose.write_text('[["a", 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]')
    err = _exits_2(["grasp", "plan", "--depth", _depth(tmp_path, _flat_depth()),
                    "--intrinsics", INTRINSICS, "--camera-pose", str(pose)], capsys)
    assert f"{pose}: expected a 4 x 4 matrix of numbers" in err


def test_grasp_plan_takes_depth_shaped_h_w_1(tmp_path):
    assert main(["grasp", "plan", "--depth", _depth(tmp_path, _flat_depth()[..., None]),
                 "--intrinsics", INTRINSICS, "--json"]) == 0
