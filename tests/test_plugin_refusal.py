"""Plugin effects run code: refusing them (EXECUTIVE_NO_PLUGINS=1, --no-plugins) and listing
them (``executive validate``).

A reality file may name an effect as ``module:Class``, which imports the module. With refusal
on, each such effect is a located problem and exit status 2, and the module is never imported:
the plugin modules here write a marker file as they are imported, to show it. No test runs a
mission or starts a simulation.
"""

import os
import sys
import textwrap
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context

import pytest

from executive.cli import main
from executive.configfile import ConfigError
from executive.world.reality import (
    NO_PLUGINS_ENV,
    load_reality,
    plugin_modules,
    plugins_refused,
    reality_path,
    refusing_plugins,
)

REFUSED = "plugin effects are refused (EXECUTIVE_NO_PLUGINS / --no-plugins): would import module"


@pytest.fixture(autouse=True)
def _plugins_allowed(monkeypatch):
    """Start every test with plugins allowed, whatever the environment running the tests says;
    the variable is put back afterwards."""
    monkeypatch.setenv(NO_PLUGINS_ENV, "")


@pytest.fixture
def lab(tmp_path, monkeypatch):
    """Return (the marker file, a mission, its reality file): the reality names the plugin
    ``lab_glare:Glare`` on line 3, between two built-in effects; importing ``lab_glare``
    writes the marker. The module is forgotten afterwards."""
    marker = tmp_path / "lab_glare_was_imported"
    (tmp_path / "lab_glare.py").write_text(textwrap.dedent(f"""\
        from pathlib import Path

        from executive.world.effects import Effect

        Path({str(marker)!r}).write_text("imported")


        class Glare(Effect):
            name = "glare"
            prior = {{"gain": (1.0, 3.0)}}
    """))
    reality = tmp_path / "lab.yaml"
    reality.write_text(textwrap.dedent("""\
        effects:
          - type: latency
          - type: lab_glare:Glare
            params: {gain: 1.5}
          - type: jaw_arc
    """))
    mission = tmp_path / "mission.yaml"
    mission.write_text(f"world: {{reality: ['{reality}']}}\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    yield marker, mission, reality
    sys.modules.pop("lab_glare", None)


def _main(argv, capsys):
    """Return the exit status and what the command wrote on stdout and stderr."""
    status = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    return status, out, err


# -- refusing ---------------------------------------------------------------------------------


@pytest.mark.parametrize("argv", [
    ["validate", "{mission}", "--no-plugins"],
    ["--no-plugins", "validate", "{mission}"],
    ["run", "{mission}", "--no-plugins"],
    ["run", "{mission}", "--no-plugins", "--reality", "{reality}"],
    ["--no-plugins", "world", "effects", "--reality", "{reality}"],
])
def test_no_plugins_refuses_a_plugin_effect_as_a_located_error_without_importing_it(
        argv, lab, capsys):
    marker, mission, reality = lab
    argv = [a.format(mission=mission, reality=reality) for a in argv]
    status, _, err = _main(argv, capsys)
    assert status == 2
    assert f"{reality}:3:11: effects[1].type: {REFUSED} lab_glare" in err
    assert not marker.exists() and "lab_glare" not in sys.modules
    assert os.environ[NO_PLUGINS_ENV] == ""  # put back as it was once the command ends


def test_the_environment_variable_refuses_plugins_without_the_flag(lab, capsys, monkeypatch):
    marker, mission, reality = lab
    monkeypatch.setenv(NO_PLUGINS_ENV, "1")
    status, _, err = _main(["validate", mission], capsys)
    assert status == 2
    assert f"{reality}:3:11: effects[1].type: {REFUSED} lab_glare" in err
    with pytest.raises(ConfigError, match="would import module lab_glare"):
        load_reality(reality)
    assert not marker.exists() and "lab_glare" not in sys.modules


def test_the_marker_plugin_is_imported_when_plugins_are_allowed(lab, capsys):
    marker, mission, _ = lab
    status, out, _ = _main(["validate", mission], capsys)
    assert status == 0 and f"{mission}: ok" in out
    assert marker.exists()


def test_built_in_effects_still_load_with_plugins_refused(tmp_path, capsys):
    mission = tmp_path / "m.yaml"
    mission.write_text("world: {reality: [hsr, workshop]}\n")
    status, out, err = _main(["validate", "--no-plugins", mission], capsys)
    assert (status, out, err) == (0, f"{mission}: ok\n", "")
    with refusing_plugins():
        assert "depth_noise" in load_reality(reality_path("hsr")).names


def test_a_refused_plugin_is_reported_with_the_file_s_other_problems(tmp_path, lab, capsys):
    marker, _, _ = lab
    reality = tmp_path / "mixed.yaml"
    reality.write_text(textwrap.dedent("""\
        effects:
          - type: depth_noize
          - type: lab_glare:Glare
          - type: other.module:Thing
          - type: jaw_arc
            params: {radius_mm: 5}
          - type: not a module:X
    """))
    status, _, err = _main(["--no-plugins", "world", "effects", "--reality", reality], capsys)
    assert status == 2
    assert f"{reality}:2:11: effects[0].type: unknown effect 'depth_noize'" in err
    assert f"{reality}:3:11: effects[1].type: {REFUSED} lab_glare" in err
    assert f"{reality}:4:11: effects[2].type: {REFUSED} other.module" in err
    assert f"{reality}:6:25: effects[3].params.radius_mm: 5 is outside the prior range" in err
    assert f"{reality}:7:11: effects[4].type: 'not a module:X' is not a 'module:Class' name" \
        in err
    assert not marker.exists()


@pytest.mark.parametrize("value, refused", [
    ("", False), ("0", False), ("false", False), ("No", False), (" off ", False),
    ("1", True), ("yes", True), ("true", True),
])
def test_the_environment_variable_refuses_for_any_value_but_empty_0_false_no_off(
        value, refused, monkeypatch):
    monkeypatch.setenv(NO_PLUGINS_ENV, value)
    assert plugins_refused() is refused


def test_refusal_is_put_back_as_it_was_after_the_block(monkeypatch):
    monkeypatch.delenv(NO_PLUGINS_ENV)
    with refusing_plugins():
        assert plugins_refused()
    assert NO_PLUGINS_ENV not in os.environ
    monkeypatch.setenv(NO_PLUGINS_ENV, "0")
    with refusing_plugins(False):
        assert not plugins_refused()
    with pytest.raises(RuntimeError), refusing_plugins():
        raise RuntimeError
    assert os.environ[NO_PLUGINS_ENV] == "0"


def _load(path: str) -> None:
    load_reality(path)


def test_refusal_reaches_worker_processes(lab):
    marker, _, reality = lab
    with refusing_plugins(), ProcessPoolExecutor(1, mp_context=get_context("spawn")) as pool, \
            pytest.raises(ConfigError, match="would import module lab_glare"):
        pool.submit(_load, str(reality)).result()
    assert not marker.exists()


# -- listing ----------------------------------------------------------------------------------


def test_validate_lists_the_plugin_modules_a_mission_s_realities_import(tmp_path, lab, capsys):
    _, mission, reality = lab
    second = tmp_path / "second.yaml"
    second.write_text("effects:\n  - {type: lab_glare:Glare}\n  - {type: depth_noise}\n")
    mission.write_text(f"world: {{reality: ['{reality}', hsr, '{second}']}}\n")
    status, out, _ = _main(["validate", mission], capsys)
    assert status == 0
    assert out == f"{mission}: ok\n  plugins: lab_glare (from {reality}:3, {second}:2)\n"


def test_validate_prints_no_plugins_line_for_built_in_effects_only(tmp_path, capsys):
    first, second = tmp_path / "a.yaml", tmp_path / "b.yaml"
    first.write_text("world: {reality: [hsr]}\n")
    second.write_text("world: {reality: [workshop]}\n")
    status, out, _ = _main(["validate", first, second], capsys)
    assert (status, out) == (0, f"{first}: ok\n{second}: ok\n")


def test_plugin_modules_lists_without_importing_and_skips_what_imports_nothing(tmp_path, lab):
    marker, _, reality = lab
    odd = tmp_path / "odd.yaml"
    odd.write_text(textwrap.dedent("""\
        effects:
          - type: a.b.c:D
          - type: ":X"
          - type: [x:Y]
          - not a mapping
          - type: depth_noise
          - {type: "e:F:G"}
    """))
    broken = tmp_path / "broken.yaml"
    broken.write_text("effects: [\n")
    uses = plugin_modules([reality, odd, broken, tmp_path / "missing.yaml"])
    assert [(u.module, u.type_name, str(u)) for u in uses] == [
        ("lab_glare", "lab_glare:Glare", f"{reality}:3"), ("a.b.c", "a.b.c:D", f"{odd}:2")]
    assert not marker.exists()
