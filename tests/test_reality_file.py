"""Reality files: loading built-in and outside effects, and clear errors for bad files."""

import textwrap

import numpy as np
import pytest

from executive.cli import main
from executive.configfile import ConfigError
from executive.skills.control import LOOK
from executive.world.effects import DepthNoise, JawArc
from executive.world.reality import load_reality, packaged_realities, reality_path
from executive.world.world import World

GLARE_MODULE = '''
import numpy as np
from executive.world.effects import Effect


class Glare(Effect):
    name = "glare"
    prior = {"gain": (1.0, 3.0)}
    source = "a test effect: brightens the colour image"

    def on_rgb(self, rgb, rng):
        return np.clip(rgb.astype(float) * self.params["gain"], 0, 255).astype(np.uint8)
'''


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def test_the_packaged_realities_load():
    assert {"hsr", "workshop"} <= set(packaged_realities())
    hsr = load_reality(reality_path("hsr"))
    assert "depth_noise" in hsr.names and "base_motion_error" in hsr.names
    assert isinstance(hsr.effects[0], DepthNoise)


def test_parameters_from_the_file_reach_the_effect(tmp_path):
    path = _write(tmp_path, "r.yaml", """
        effects:
          - type: jaw_arc
            params: {radius_mm: 150}
    """)
    (effect,) = load_reality(path).effects
    assert isinstance(effect, JawArc) and effect.params["radius_mm"] == 150.0


def test_an_effect_from_a_module_outside_the_package_loads_and_acts(tmp_path, monkeypatch):
    (tmp_path / "lab_effects.py").write_text(GLARE_MODULE)
    monkeypatch.syspath_prepend(str(tmp_path))
    path = _write(tmp_path, "r.yaml", """
        effects:
          - type: lab_effects:Glare
            params: {gain: 1.4}
    """)
    reality = load_reality(path)
    assert reality.names == ("glare",)
    means = []
    for r in (load_reality(_write(tmp_path, "empty.yaml", "effects: []\n")), reality):
        with World(seed=0, reality=r) as world:
            world.move_joints(LOOK)
            means.append(world.capture().rgb.mean())
    assert means[1] > 1.25 * means[0]


def test_every_problem_in_a_bad_file_is_reported_at_once_with_its_place(tmp_path):
    path = _write(tmp_path, "bad.yaml", """
        effects:
          - type: depth_noize
          - type: jaw_arc
            params: {radius_mm: 5, radius: 1}
          - params: {}
          - type: no_such_module:Thing
        extra: 1
    """)
    with pytest.raises(ConfigError) as caught:
        load_reality(path)
    lines = [str(p) for p in caught.value.problems]
    assert len(lines) == 6
    text = "\n".join(lines)
    assert f"{path}:3:11: effects[0].type: unknown effect 'depth_noize'; did you mean " \
           "'depth_noise'?" in text
    assert "effects[1].params.radius_mm: 5 is outside the prior range [60.0, 200.0]" in text
    assert "effects[1].params.radius: unknown key 'radius'; did you mean 'radius_mm'?" in text
    assert "effects[2]: missing required key 'type'" in text
    assert "effects[3].type: cannot import module 'no_such_module'" in text
    assert f"{path}:8:1: extra: unknown key 'extra'" in text


def test_invalid_yaml_and_missing_files_are_problems_not_tracebacks(tmp_path):
    broken = _write(tmp_path, "broken.yaml", "effects: [\n")
    with pytest.raises(ConfigError, match=r"broken.yaml:\d+:\d+: <top>: invalid YAML"):
        load_reality(broken)
    with pytest.raises(ConfigError, match="cannot read file"):
        load_reality(tmp_path / "missing.yaml")


def test_the_cli_exits_2_naming_file_line_and_field_without_a_traceback(tmp_path, capsys):
    path = _write(tmp_path, "bad.yaml", """
        effects:
          - type: depth_noise
            params: {sigma_center_mm: "two"}
    """)
    assert main(["world", "speed", "--reality", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}:4:31: effects[0].params.sigma_center_mm: expected a number, got 'two'" in err
    assert "Traceback" not in err


def test_a_reality_is_deterministic_for_a_seed():
    reality = load_reality(reality_path("hsr"))
    draws = []
    for _ in range(2):
        with World(seed=11, reality=reality) as world:
            world.move_base((0.5, 0.2, 0.3))
            world.move_joints({"arm_lift": 0.2, "arm_flex": -1.0})
            draws.append(np.concatenate([world.robot.base_pose(),
                                         list(world.robot.positions().values())]))
    assert np.array_equal(draws[0], draws[1])

