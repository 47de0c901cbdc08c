"""The Stage protocol every stage behaviour follows, with a fake skill (on purpose) on a clock
the test controls: RUNNING on the first tick, then SUCCESS or FAILURE; the failure on the
blackboard; one record logged per run; the stage's time budget; faults armed by attempt."""

import numpy as np
import py_trees
import pytest
from py_trees.behaviours import StatusQueue
from py_trees.common import Status

from executive.behaviours import keys
from executive.behaviours.context import MissionContext
from executive.behaviours.stage import Stage
from executive.behaviours.tree import build_root
from executive.fault_seam import FaultSeam
from executive.faults import FaultInjector, parse_fault
from executive.recovery import RecoveryMachine
from executive.robot.errors import DeadlineExceeded, MotionTimeout
from executive.robot.site import bin_centres
from executive.skills.failures import SkillFailure
from executive.world.faults import WorldFaults

GRASP_BUDGET_S = 30.0


class ScriptedClock:
    """A stand-in robot (on purpose) that only has a clock: ``wait`` advances it a second at a
    time and, like the world's step, raises DeadlineExceeded once it is past the deadline."""

    def __init__(self, start_s=100.0):
        self.time_s = start_s
        self.deadline_s = None
        self.deadlines = []

    def set_deadline(self, t):
        self.deadline_s = t
        self.deadlines.append(t)

    def wait(self, seconds):
        end = self.time_s + seconds
        while self.time_s < end:
            self.time_s += 1.0
            if self.deadline_s is not None and self.time_s > self.deadline_s:
                raise DeadlineExceeded(f"the robot's clock passed {self.deadline_s:.1f} s")


def succeed(stage):
    stage.context.robot.wait(4.0)
    return {"width_m": 0.031}


def miss(stage):
    raise SkillFailure("grasp.miss", "gripper closed to 0.4 mm: nothing between the jaws")


def blocked(stage):
    raise MotionTimeout("arm_lift did not arrive in 8.0 s")


def overrun(stage):
    stage.context.robot.wait(10 * GRASP_BUDGET_S)
    return {"width_m": 0.031}


class FakeSkillStage(Stage):
    """A stage whose skill is fake (on purpose): each run() plays the next scripted act and
    notes what was armed in the world and the deadline while it ran."""

    stage = "grasp"
    title = "fake grasp"

    def __init__(self, script):
        super().__init__()
        self.script = list(script)
        self.seen = []

    def run(self):
        ctx = self.context
        self.seen.append({"armed": set(ctx.faults.world.armed),
                          "deadline_s": ctx.robot.deadline_s})
        return self.script.pop(0)(self)

    def describe(self, outputs):
        return f"jaws closed to {outputs['width_m'] * 1e3:.0f} mm"


class FakeAlignStage(FakeSkillStage):
    stage = "align"
    title = "fake align"


class FakeVerifyStage(FakeSkillStage):
    stage = "verify"
    title = "fake verify"


class FakePerceiveStage(FakeSkillStage):
    stage = "perceive"
    title = "fake perceive"

    def describe(self, outputs):
        return "scripted scene"


def empty_floor(stage):
    raise SkillFailure("perceive.empty", "no object stands on the workspace floor")


def _context(faults=()):
    clock = ScriptedClock()
    records, retreats = [], []
    context = MissionContext(
        robot=clock, classifier=None, planner=None, controller=None, recovery=RecoveryMachine(),
        faults=FaultSeam(FaultInjector(tuple(parse_fault(f) for f in faults), seed=0),
                         WorldFaults()),
        bins=bin_centres(), timeouts_s={"grasp": GRASP_BUDGET_S},
        rng=np.random.default_rng(0), log=records.append, set_deadline=clock.set_deadline,
        retreat=retreats.append)
    return context, records, retreats


@pytest.fixture(autouse=True)
def clean_blackboard():
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


@pytest.fixture
def writer():
    """A blackboard client standing in for the stages before: sets the object and attempt."""
    client = py_trees.blackboard.Client(name="test", namespace=keys.NAMESPACE)
    for key in (keys.OBJECT, keys.ATTEMPT, keys.FAILURE):
        client.register_key(key, access=py_trees.common.Access.WRITE)
    return client


def _tree(stage, context):
    tree = py_trees.trees.BehaviourTree(stage)
    tree.setup(context=context)
    return tree


def _tick(tree):
    tree.tick()
    return tree.root.status, tree.root.feedback_message


def _run_once(tree):
    """Tick a stage through one run: RUNNING first, then its result (returned)."""
    assert _tick(tree) == (Status.RUNNING, "starting")
    status = _tick(tree)[0]
    assert status in (Status.SUCCESS, Status.FAILURE)
    return status


def test_stage_runs_nothing_on_its_first_tick_and_succeeds_with_the_skills_outputs(writer):
    writer.set(keys.OBJECT, 3)
    writer.set(keys.ATTEMPT, 2)
    writer.set(keys.FAILURE, None)  # as the tree's start leaves it
    context, records, _ = _context()
    stage = FakeSkillStage([succeed])
    tree = _tree(stage, context)
    assert _tick(tree) == (Status.RUNNING, "starting")
    assert stage.seen == [] and records == [] and context.robot.time_s == 100.0
    assert _tick(tree) == (Status.SUCCESS, "jaws closed to 31 mm")
    (record,) = records
    assert record["type"] == "stage" and record["stage"] == "grasp"
    assert record["outcome"] == "success" and "failure" not in record
    assert record["outputs"] == {"width_m": 0.031}
    assert (record["object"], record["attempt"], record["faults"]) == (3, 2, [])
    assert record["sim_s"] == 4.0 and record["t_s"] == 104.0
    assert context.stage_times["grasp"] == [pytest.approx(4.0 + record["compute_ms"] / 1e3)]
    assert writer.get(keys.FAILURE) is None  # a success leaves no failure behind


def test_stage_fails_with_the_skills_failure_on_the_blackboard_and_in_its_record(writer):
    writer.set(keys.FAILURE, None)
    context, records, _ = _context()
    tree = _tree(FakeSkillStage([miss]), context)
    assert _tick(tree)[0] == Status.RUNNING
    message = "gripper closed to 0.4 mm: nothing between the jaws"
    assert _tick(tree) == (Status.FAILURE, f"grasp.miss: {message}")
    assert writer.get(keys.FAILURE) == ("grasp.miss", message, "grasp")
    (record,) = records
    assert record["outcome"] == "failure" and "outputs" not in record
    assert record["failure"] == {"kind": "grasp.miss", "message": message}
    # No blackboard object yet: the stage counts it as object 0, attempt 1.
    assert (record["object"], record["attempt"]) == (0, 1)


def test_stage_fails_with_timeout_when_a_motion_times_out(writer):
    context, records, _ = _context()
    tree = _tree(FakeSkillStage([blocked]), context)
    assert _tick(tree)[0] == Status.RUNNING
    assert _tick(tree) == (Status.FAILURE, "grasp.timeout: arm_lift did not arrive in 8.0 s")
    assert writer.get(keys.FAILURE) == ("grasp.timeout", "arm_lift did not arrive in 8.0 s",
                                        "grasp")
    assert records[0]["failure"]["kind"] == "grasp.timeout"


def test_stage_fails_with_timeout_when_the_clock_passes_its_deadline(writer):
    context, records, _ = _context()
    stage = FakeSkillStage([overrun])
    tree = _tree(stage, context)
    assert _tick(tree)[0] == Status.RUNNING
    assert _tick(tree) == (Status.FAILURE, "grasp.timeout: ran past its 30 s budget")
    # The deadline was the stage's budget from its start, and is lifted when the stage ends.
    assert stage.seen[0]["deadline_s"] == 100.0 + GRASP_BUDGET_S
    assert context.robot.deadlines == [100.0 + GRASP_BUDGET_S, None]
    assert writer.get(keys.FAILURE) == ("grasp.timeout", "ran past its 30 s budget", "grasp")
    (record,) = records
    assert record["failure"] == {"kind": "grasp.timeout", "message": "ran past its 30 s budget"}
    assert GRASP_BUDGET_S < record["sim_s"] <= GRASP_BUDGET_S + 1.0


def test_a_stage_without_a_budget_gets_600_s():
    context, records, _ = _context()
    stage = FakeVerifyStage([succeed])
    tree = _tree(stage, context)
    assert _run_once(tree) == Status.SUCCESS
    assert stage.seen[0]["deadline_s"] == 100.0 + 600.0


def test_each_run_takes_two_ticks_and_statuses_follow_the_script(writer):
    context, records, _ = _context()
    tree = _tree(FakeSkillStage([succeed, miss, blocked, overrun, succeed]), context)
    statuses = [_tick(tree)[0] for _ in range(10)]
    assert statuses == [Status.RUNNING, Status.SUCCESS, Status.RUNNING, Status.FAILURE,
                        Status.RUNNING, Status.FAILURE, Status.RUNNING, Status.FAILURE,
                        Status.RUNNING, Status.SUCCESS]
    assert [r["outcome"] for r in records] == ["success", "failure", "failure", "failure",
                                               "success"]
    assert [r.get("failure", {}).get("kind") for r in records] == [
        None, "grasp.miss", "grasp.timeout", "grasp.timeout", None]
    # The failure of the last failed run stays on the blackboard for Recover to take.
    assert writer.get(keys.FAILURE)[0] == "grasp.timeout"


@pytest.mark.parametrize("fault, stage_cls, world_fault", [
    ("grasp.miss@1", FakeSkillStage, "miss"),
    ("grasp.timeout@1", FakeSkillStage, "stall"),
    ("grasp.slip@1", FakeVerifyStage, "slip"),
])
def test_a_fault_at_1_is_armed_on_the_first_run_on_each_object_only(writer, fault, stage_cls,
                                                                    world_fault):
    writer.set(keys.OBJECT, 1)
    context, records, _ = _context([fault])
    stage = stage_cls([miss, succeed, succeed])
    tree = _tree(stage, context)
    statuses = []
    for obj in (1, 1, 2):
        writer.set(keys.OBJECT, obj)
        statuses.append(_run_once(tree))
        assert context.faults.world.armed == set()  # disarmed when the stage ends
    assert statuses == [Status.FAILURE, Status.SUCCESS, Status.SUCCESS]
    assert [s["armed"] for s in stage.seen] == [{world_fault}, set(), {world_fault}]
    assert [r["faults"] for r in records] == [[fault[:-2]], [], [fault[:-2]]]
    assert context.faults.stage_runs == {(1, stage.stage): 2, (2, stage.stage): 1}


def test_a_fault_for_another_stage_is_not_armed(writer):
    writer.set(keys.OBJECT, 1)
    context, records, _ = _context(["grasp.slip@1"])  # a fault of the verify stage
    stage = FakeSkillStage([succeed])
    tree = _tree(stage, context)
    assert _run_once(tree) == Status.SUCCESS
    assert stage.seen[0]["armed"] == set() and records[0]["faults"] == []


def test_a_skill_fault_at_the_stages_start_fails_its_first_run_before_the_skill_runs(writer):
    writer.set(keys.OBJECT, 1)
    writer.set(keys.FAILURE, None)
    context, records, _ = _context(["control.ik_fail@1"])
    stage = FakeAlignStage([succeed, succeed])
    tree = _tree(stage, context)
    assert _tick(tree)[0] == Status.RUNNING
    message = "no joint solution reaches the grasp (injected fault)"
    assert _tick(tree) == (Status.FAILURE, f"control.ik_fail: {message}")
    assert stage.seen == []  # the fake skill was not called
    assert writer.get(keys.FAILURE) == ("control.ik_fail", message, "align")
    assert _run_once(tree) == Status.SUCCESS  # the second run on the object is not spoiled
    assert len(stage.seen) == 1 and stage.seen[0]["armed"] == set()  # nothing in the world
    assert [(r["outcome"], r["faults"]) for r in records] == [
        ("failure", ["control.ik_fail"]), ("success", [])]


class SkippingStage(FakeSkillStage):
    """A fake stage (on purpose) with nothing to do."""

    def skip_reason(self):
        return "nothing to carry"

    def describe(self, outputs):
        return f"skipped: {outputs['skipped']}"


def test_a_stage_with_nothing_to_do_succeeds_without_running_its_skill():
    context, records, _ = _context()
    stage = SkippingStage([miss])
    tree = _tree(stage, context)
    assert _tick(tree) == (Status.RUNNING, "starting")
    assert _tick(tree) == (Status.SUCCESS, "skipped: nothing to carry")
    assert stage.seen == [] and stage.script == [miss]
    assert records[0]["outcome"] == "success"
    assert records[0]["outputs"] == {"skipped": "nothing to carry"}


# -- the declutter tree's composition, node by node and tick by tick ---------------------------

R, S, F, N = Status.RUNNING, Status.SUCCESS, Status.FAILURE, Status.INVALID  # N: not ticked
WATCHED = ("declutter", "object after object", "pick and place", "fake perceive", "fake grasp",
           "recover")
EXPECTED = [
    # declutter, repeat, pick and place, perceive, grasp, recover
    (R, R, R, R, N, N),  # 1: the stage starts
    (R, R, R, S, R, N),  # 2: it runs and succeeds; the next child starts
    (R, R, S, S, S, N),  # 3: the object is placed; the repeat goes on
    (R, R, R, R, N, N),  # 4: the next object: the sequence restarts from perceive
    (R, R, F, F, N, S),  # 5: perceive.empty -> re_perceive
    (R, R, R, R, N, N),  # 6: perceive again
    (R, R, F, F, N, S),  # 7: perceive.empty again -> finish
    (S, F, N, N, N, N),  # 8: the guard ends the repeat; cleared? succeeds
]


def test_the_tree_ticks_its_stages_in_turn_and_every_node_has_the_expected_status():
    context, records, retreats = _context()
    perceive = FakePerceiveStage([succeed, empty_floor, empty_floor])
    grasp = StatusQueue("fake grasp", queue=[R, S], eventually=S)
    root = build_root(stages=[perceive, grasp])
    tree = py_trees.trees.BehaviourTree(root)
    tree.setup(context=context)
    nodes = {node.name: node for node in root.iterate()}
    seen = []
    for _ in EXPECTED:
        tree.tick()
        seen.append(tuple(nodes[name].status for name in WATCHED))
    assert seen == EXPECTED
    assert [(r["type"], r["outcome"]) for r in records] == [
        ("stage", "success"), ("stage", "failure"), ("recovery", "decided"),
        ("stage", "failure"), ("recovery", "decided")]
    assert [r["action"] for r in records if r["type"] == "recovery"] == ["re_perceive", "finish"]
    assert retreats == [0.0]  # re_perceive retreats without backing off; finish does not move
    assert nodes["cleared?"].feedback_message == "the workspace is clear"
