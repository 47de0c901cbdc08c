"""The declutter tree's structure with scripted stages: the loop, recovery and its ending."""

import py_trees
import pytest
from py_trees.common import Access, Status

from executive.behaviours import keys
from executive.behaviours.recover import BACK_OFF_M, Recover
from executive.behaviours.tree import build_root
from executive.recovery import RecoveryMachine, Rung


class ScriptedStage(py_trees.behaviour.Behaviour):
    """A stand-in stage (on purpose): returns its scripted statuses in turn and, on FAILURE,
    writes the scripted failure kind to the blackboard as a real stage would."""

    def __init__(self, name, script):
        super().__init__(name)
        self.script = list(script)
        self.bb = self.attach_blackboard_client(name=name, namespace=keys.NAMESPACE)
        self.bb.register_key(keys.FAILURE, access=Access.WRITE)

    def update(self):
        outcome = self.script.pop(0) if self.script else "success"
        if outcome == "success":
            return Status.SUCCESS
        self.bb.set(keys.FAILURE, (outcome, "scripted", self.name))
        return Status.FAILURE


class ScriptedContext:
    """The parts of a mission context the Recover behaviour uses, with a scripted retreat."""

    def __init__(self, machine):
        self.recovery = machine
        self.robot = type("Clock", (), {"time_s": 0.0})()
        self.timeouts_s = {}
        self.retreats = []
        self.records = []
        self.busy_s = 0.0

    def retreat(self, back_off_m):
        self.retreats.append(back_off_m)

    def log(self, record):
        self.records.append(record)

    def set_deadline(self, t):
        pass


@pytest.fixture(autouse=True)
def clean_blackboard():
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


def _tree(perceive_script, grasp_script, machine=None):
    perceive = ScriptedStage("perceive", perceive_script)
    grasp = ScriptedStage("grasp", grasp_script)
    root = build_root([perceive, grasp])
    tree = py_trees.trees.BehaviourTree(root)
    context = ScriptedContext(machine or RecoveryMachine())
    for node in root.iterate():
        if isinstance(node, Recover):
            node.setup(context=context)
    return tree, context


def _tick_to_end(tree, limit=50):
    statuses = []
    for _ in range(limit):
        tree.tick()
        statuses.append(tree.root.status)
        if tree.root.status != Status.RUNNING:
            break
    return statuses


def test_objects_are_cleared_one_per_pass_until_the_workspace_is_empty():
    # Two objects placed, then the workspace looks empty twice: re-perceive, then finish.
    tree, context = _tree(["success", "success", "perceive.empty", "perceive.empty"], [])
    statuses = _tick_to_end(tree)
    assert statuses[-1] == Status.SUCCESS
    assert all(s == Status.RUNNING for s in statuses[:-1])
    assert [r["action"] for r in context.records] == ["re_perceive", "finish"]


def test_a_failed_grasp_takes_the_tables_recovery_and_the_loop_goes_on():
    tree, context = _tree(["success", "success", "perceive.empty", "perceive.empty"],
                          ["grasp.miss", "success"])
    assert _tick_to_end(tree)[-1] == Status.SUCCESS
    assert context.records[0]["action"] == "replan_excluding"
    assert context.retreats[0] == 0.0
    assert context.recovery.transitions["grasp.miss -> replan_excluding"] == 1


def test_back_off_retry_backs_the_base_away_first():
    machine = RecoveryMachine({"grasp.collision": (Rung("back_off_retry", 1),)})
    tree, context = _tree(["success", "success", "perceive.empty", "perceive.empty"],
                          ["grasp.collision"], machine)
    _tick_to_end(tree)
    assert context.retreats[0] == BACK_OFF_M == 0.25


def test_an_abort_ends_the_tree_in_failure():
    tree, context = _tree(["success"] * 5, ["grasp.miss"] * 5, RecoveryMachine(max_failures=1))
    statuses = _tick_to_end(tree)
    assert statuses[-1] == Status.FAILURE
    assert context.records[-1]["action"] == "abort"


def test_the_tree_draws_as_text_with_every_stage():
    text = py_trees.display.unicode_tree(build_root())
    for name in ("perceive", "choose nearest object", "plan grasp", "align graspable cylinder",
                 "grasp", "verify lift", "transport", "drop into bin", "return", "recover"):
        assert name in text
