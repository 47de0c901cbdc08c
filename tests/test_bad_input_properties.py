"""Bad input, by mutation: the packaged missions and realities, damaged at random, either load or
raise ConfigError with located problems; never any other exception.

The mutations are what a hand, an editor or a disk does to a file: flipped bytes, YAML tags and
aliases typed in, lines deleted, duplicated or moved, values of the wrong type or range, the
whole file saved in another encoding (the strategies are in ``bad_input_strategies.py``, which
``make fuzz`` runs too). Loading starts no simulation, so each example is fast.
"""

import contextlib
import io

from bad_input_strategies import MISSIONS, REALITIES, check_problems, damaged
from hypothesis import HealthCheck, given, settings

from executive.cli import main
from executive.configfile import ConfigError
from executive.mission import load_mission, validate
from executive.world.reality import load_reality

SETTINGS = {"deadline": 5000, "database": None,
            "suppress_health_check": [HealthCheck.too_slow, HealthCheck.data_too_large]}


@settings(max_examples=300, **SETTINGS)
@given(data=damaged(MISSIONS))
def test_a_damaged_mission_loads_or_is_a_config_error(data, tmp_path_factory):
    path = tmp_path_factory.getbasetemp() / "damaged_mission.yaml"
    path.write_bytes(data)
    try:
        load_mission(path)
    except ConfigError as err:
        assert err.problems
        check_problems(err.problems)
    check_problems(validate([path]))  # the mission's reality files too


@settings(max_examples=300, **SETTINGS)
@given(data=damaged(REALITIES))
def test_a_damaged_reality_loads_or_is_a_config_error(data, tmp_path_factory):
    path = tmp_path_factory.getbasetemp() / "damaged_reality.yaml"
    path.write_bytes(data)
    try:
        load_reality(path)
    except ConfigError as err:
        assert err.problems
        check_problems(err.problems)


@settings(max_examples=250, **SETTINGS)
@given(data=damaged(MISSIONS + REALITIES, text_only=True))
def test_text_edits_alone_load_or_are_config_errors(data, tmp_path_factory):
    path = tmp_path_factory.getbasetemp() / "edited.yaml"
    path.write_bytes(data)
    for load in (load_mission, load_reality):
        try:
            load(path)
        except ConfigError as err:
            check_problems(err.problems)


@settings(max_examples=150, **SETTINGS)
@given(data=damaged(MISSIONS))
def test_validate_on_a_damaged_mission_exits_0_or_2_without_a_traceback(data,
                                                                        tmp_path_factory):
    path = tmp_path_factory.getbasetemp() / "validated_mission.yaml"
    path.write_bytes(data)
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        status = main(["validate", str(path)])
    assert status in (0, 2)
    assert "Traceback" not in err.getvalue()
    assert (status == 0) == (out.getvalue() == f"{path}: ok\n")
