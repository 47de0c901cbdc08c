"""Fault specifications and the injector that fires them."""

import pytest

from executive.faults import FaultInjector, FaultSpec, parse_fault


def test_an_attempt_spec_and_a_probability_spec_parse():
    assert parse_fault("grasp.miss@1") == FaultSpec("grasp.miss", attempt=1)
    assert parse_fault("transport.drop:0.3") == FaultSpec("transport.drop", probability=0.3)
    assert parse_fault("verify.timeout@2").stage == "verify"


@pytest.mark.parametrize("text, message", [
    ("grasp.mis@1", "did you mean 'grasp.miss'"),
    ("grasp.miss", "NAME@ATTEMPT"),
    ("grasp.miss:1.5", "must lie in [0, 1]"),
    ("grasp.miss@0", "must be 1 or more"),
])
def test_a_bad_spec_says_what_is_wrong(text, message):
    with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("]", r"\]")):
        parse_fault(text)


def test_each_fault_belongs_to_the_stage_it_spoils():
    stages = {name: parse_fault(f"{name}@1").stage for name in (
        "perceive.empty", "camera.depth_hole", "perceive.misclassify", "grasp.miss",
        "grasp.slip", "transport.drop", "control.ik_fail", "control.base_error")}
    assert stages == {"perceive.empty": "perceive", "camera.depth_hole": "perceive",
                      "perceive.misclassify": "perceive", "grasp.miss": "grasp",
                      "grasp.slip": "verify", "transport.drop": "transport",
                      "control.ik_fail": "align", "control.base_error": "align"}


def test_an_attempt_fault_fires_on_that_attempt_only():
    injector = FaultInjector((FaultSpec("grasp.miss", attempt=1),), seed=0)
    assert injector.firing("grasp", 1) == ["grasp.miss"]
    assert injector.firing("grasp", 2) == []
    assert injector.firing("verify", 1) == []


def test_a_probability_fault_fires_at_its_rate_and_repeats_for_a_seed():
    def draws(seed):
        injector = FaultInjector((FaultSpec("transport.drop", probability=0.3),), seed)
        return [bool(injector.firing("transport", 1)) for _ in range(2000)]

    assert 0.27 < sum(draws(4)) / 2000 < 0.33
    assert draws(4) == draws(4)
