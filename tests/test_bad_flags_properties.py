"""Bad input, by generation: every flag of every command, given a bad value (negative, zero,
NaN, text, huge, a missing file, a folder where a file belongs...), is refused up front: exit
status 2, a message naming the flag, no traceback, and no world, pool, cluster or server
started. Each example is over in well under a second.

The flags come from the parser itself (``bad_flags.flags``): a new flag without a kind fails
``test_every_flag_has_a_kind`` until it is given one.
"""

import pytest
from bad_flags import Flag, Place, bad_lines, flags, names_the_flag, run_cli, warm_up
from hypothesis import HealthCheck, given, settings

SETTINGS = {"deadline": None, "database": None, "derandomize": True,
            "suppress_health_check": [HealthCheck.too_slow,
                                      HealthCheck.function_scoped_fixture]}
EXAMPLES = 6
"""Examples a flag: some 900 command lines in all."""
SECONDS = 1.0
"""The longest a refusal may take."""

FLAGS = flags()


@pytest.fixture(scope="module")
def place(tmp_path_factory) -> Place:
    warm_up()
    return Place(tmp_path_factory.mktemp("bad_flags"))


def test_every_flag_has_a_kind():
    assert len(FLAGS) > 100
    assert {f.command for f in FLAGS} >= {("run",), ("bench", "declutter"), ("grasp", "plan"),
                                          ("perceive",), ("diagnose",), ("label",)}


@pytest.mark.parametrize("flag", FLAGS, ids=str)
def test_a_bad_value_of_any_flag_is_refused_up_front_naming_it(flag: Flag, place: Place):
    @settings(max_examples=EXAMPLES, **SETTINGS)
    @given(line=bad_lines(place, [flag]))
    def check(line):
        outcome = run_cli(list(line.argv))
        assert outcome.escaped is None, f"{line.argv}: {outcome.escaped!r}"
        assert outcome.status == 2, f"{line.argv}: exit {outcome.status}\n{outcome.err}"
        assert "Traceback" not in outcome.err, outcome.err
        assert names_the_flag(line, outcome.err), f"{line.argv}: {outcome.err}"
        assert outcome.seconds < SECONDS, f"{line.argv}: {outcome.seconds:.2f} s"

    check()
