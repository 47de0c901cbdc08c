"""Mission files: the YAML a user runs, parsed and checked once, into frozen typed objects.

A mission names the world (object set, how many, seed, realities), the robot's controller,
perception, the grasp policy, the recovery table, faults to inject, stage time budgets and
outputs. ``load_mission`` reports every problem in a file at once, each with its line, column
and field; see ``docs/missions.md``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

from .configfile import (
    ConfigError,
    Node,
    Problem,
    describe,
    expect_mapping,
    expect_number,
    is_file,
    load,
    output_file_problem,
    shown,
    suggest,
    unknown_keys,
)
from .faults import STAGES, FaultSpec, check_fault
from .recovery import ACTIONS, DEFAULT_TABLE, Rung
from .skills.control import CONTROLLERS, Controller
from .skills.grasping.policies import POLICIES, PolicySpec
from .world.reality import reality_path

OBJECT_SETS = ("machine_shop", "benchmark")
DEFAULT_TIMEOUTS_S = {"perceive": 240.0, "choose": 10.0, "plan": 10.0, "align": 90.0,
                      "grasp": 60.0, "verify": 30.0, "transport": 120.0, "drop": 30.0,
                      "return": 120.0}


@dataclass(frozen=True)
class WorldSpec:
    objects: str = "machine_shop"
    per_class: int = 2
    levels: tuple[int, ...] = (1, 2, 3)
    seed: int = 0
    reality: tuple[str, ...] = ("hsr",)
    ids: tuple[str, ...] = ()
    """Explicit catalogue ids to place instead of drawing from the object set."""


@dataclass(frozen=True)
class RecoverySpec:
    table: dict[str, tuple[Rung, ...]] = field(default_factory=lambda: dict(DEFAULT_TABLE))
    max_attempts_per_object: int = 4
    max_failures: int = 30


@dataclass(frozen=True)
class Outputs:
    report: str | None = None
    log: str | None = None
    rerun: str | None = None


@dataclass(frozen=True)
class Mission:
    """A validated mission."""

    name: str
    path: str
    world: WorldSpec = WorldSpec()
    controller: Controller = CONTROLLERS["cylinder"]
    policy: PolicySpec = POLICIES["pca"]
    classifier: str | None = None
    recovery: RecoverySpec = RecoverySpec()
    faults: tuple[FaultSpec, ...] = ()
    timeouts_s: dict[str, float] = field(default_factory=lambda: dict(DEFAULT_TIMEOUTS_S))
    outputs: Outputs = Outputs()


TOP_KEYS = ("name", "description", "world", "robot", "perception", "grasp", "recovery",
            "faults", "timeouts_s", "outputs")


class _Reader:
    """Collects problems while reading typed fields out of nodes."""

    def __init__(self) -> None:
        self.problems: list[Problem] = []

    def mapping(self, node: Node | None, allowed: Iterable[str]) -> dict[str, Node]:
        """Return the fields of mapping ``node`` whose keys are ``allowed`` (empty for None),
        recording a problem for each other key, or for a node that is no mapping."""
        if node is None:
            return {}
        found = expect_mapping(node)
        if found:
            self.problems += found
            return {}
        allowed = tuple(allowed)
        self.problems += unknown_keys(node, allowed)
        return {k: v for k, v in node.value.items() if k in allowed}  # type: ignore[union-attr]

    def number(self, node: Node | None, default: float, lo: float | None = None,
               hi: float | None = None, integer: bool = False) -> float:
        if node is None:
            return default
        found = expect_number(node, lo, hi)
        if not found and integer and not isinstance(node.value, int):
            found = [node.problem(f"expected a whole number, got {describe(node.value)}")]
        self.problems += found
        return default if found else node.value  # type: ignore[return-value]

    def choice(self, node: Node | None, default: str, choices: Iterable[str], what: str) -> str:
        if node is None:
            return default
        choices = tuple(choices)
        if not isinstance(node.value, str):
            self.problems.append(node.problem(f"expected one of {list(choices)} for the "
                                              f"{what}, got {describe(node.value)}"))
            return default
        if node.value not in choices:
            close = suggest(node.value, choices)
            hint = f"did you mean '{close}'? " if close else ""
            self.problems.append(node.problem(f"unknown {what} {shown(node.value)}; {hint}"
                                              f"expected one of {list(choices)}"))
            return default
        return node.value

    def text(self, node: Node | None, default: str | None) -> str | None:
        if node is None:
            return default
        if not isinstance(node.value, str):
            self.problems.append(node.problem(f"expected text, got {describe(node.value)}"))
            return default
        return node.value

    def output_path(self, node: Node | None) -> str | None:
        """Read a path a file will be written at, recording why none can be (a folder there,
        a file where a folder above it must be)."""
        path = self.text(node, None)
        problem = output_file_problem(path) if path is not None else None
        if problem:
            self.problems.append(node.problem(problem))  # type: ignore[union-attr]
            return None
        return path

    def items(self, node: Node | None, read: Callable[[Node], object]) -> list:
        if node is None:
            return []
        if not isinstance(node.value, list):
            self.problems.append(node.problem("expected a list"))
            return []
        return [v for v in (read(item) for item in node.value) if v is not None]


def _world(r: _Reader, node: Node | None, base: Path) -> WorldSpec:
    f = r.mapping(node, ("objects", "per_class", "levels", "seed", "reality", "ids"))
    objects = r.choice(f.get("objects"), "machine_shop", OBJECT_SETS, "object set")
    levels = tuple(r.items(f.get("levels"), lambda n: int(r.number(n, 1, 1, 3, integer=True))))
    realities = tuple(r.items(f.get("reality"), lambda n: _reality(r, n, base))) \
        if "reality" in f else (str(reality_path("hsr")),)
    ids = tuple(r.items(f.get("ids"), _ObjectIds(r)))
    return WorldSpec(objects, int(r.number(f.get("per_class"), 2, 1, 8, integer=True)),
                     levels or (1, 2, 3), int(r.number(f.get("seed"), 0, 0, None, integer=True)),
                     realities, ids)


MAX_SUGGESTED_IDS = 100
"""The most distinct unknown object ids a file gets a did-you-mean for (each costs a spelling
search of the catalogue); the others are reported without one."""


class _ObjectIds:
    """Reads the object ids of ``world.ids``, each distinct text looked up once, so a file
    listing tens of thousands of ids loads in a fraction of a second."""

    def __init__(self, r: _Reader) -> None:
        self.r = r
        self.catalogue: set[str] | None = None
        """Every id ``by_id`` knows, looked up without its linear search (read with the first
        id: importing the catalogue takes a while)."""
        self.read: dict[str, str | None] = {}
        """Each distinct text read so far: its id, or None with ``unknown`` saying why."""
        self.unknown: dict[str, str] = {}

    def __call__(self, node: Node) -> str | None:
        """Return the catalogue id ``node`` names, or None after recording the problem: no
        text, or no such object (with a did-you-mean for the first MAX_SUGGESTED_IDS)."""
        text = self.r.text(node, None)
        if text is None:
            return None
        if text not in self.read:
            self.read[text] = self._look_up(text)
        if self.read[text] is None:
            self.r.problems.append(node.problem(self.unknown[text]))
        return self.read[text]

    def _look_up(self, text: str) -> str | None:
        from .world.catalogue.objects import BENCHMARK, HARD_CASES, MACHINE_SHOP, by_id

        if self.catalogue is None:
            self.catalogue = {o.id for o in MACHINE_SHOP + BENCHMARK + HARD_CASES}
        if text in self.catalogue:
            return text
        if len(self.unknown) >= MAX_SUGGESTED_IDS:
            self.unknown[text] = f"no object with id {shown(text)}"
            return None
        try:
            return by_id(text).id
        except KeyError as err:
            self.unknown[text] = str(err).strip("'\"")
            return None


def _reality(r: _Reader, node: Node, base: Path) -> str | None:
    name = r.text(node, None)
    if name is None:
        return None
    path = reality_path(name)
    if not path.is_absolute() and not is_file(path):
        path = base / name
    if not is_file(path):
        r.problems.append(node.problem(f"no packaged reality or file {shown(name)}"))
        return None
    return str(path)


def _rung(r: _Reader, node: Node) -> Rung | None:
    f = r.mapping(node, ("action", "times"))
    if "action" not in f:
        r.problems.append(node.problem("missing required key 'action'"))
        return None
    action = r.choice(f["action"], "", ACTIONS, "recovery action")
    times = int(r.number(f.get("times"), 0, 0, 100, integer=True))
    return Rung(action, times) if action else None


def _recovery(r: _Reader, node: Node | None) -> RecoverySpec:
    from .skills.failures import FAILURE_KINDS

    f = r.mapping(node, ("table", "max_attempts_per_object", "max_failures"))
    table = dict(DEFAULT_TABLE)
    for kind, ladder in r.mapping(f.get("table"), FAILURE_KINDS).items():
        rungs = tuple(r.items(ladder, lambda n: _rung(r, n)))
        if rungs:
            table[kind] = rungs
    return RecoverySpec(table, int(r.number(f.get("max_attempts_per_object"), 4, 1, 50, True)),
                        int(r.number(f.get("max_failures"), 30, 1, 1000, True)))


def _fault(r: _Reader, node: Node) -> FaultSpec | None:
    f = r.mapping(node, ("fault", "attempt", "probability"))
    if "fault" not in f:
        r.problems.append(node.problem("missing required key 'fault'"))
        return None
    name = r.text(f["fault"], None)
    if name is None:
        return None
    attempt = f.get("attempt")
    probability = f.get("probability")
    a = int(r.number(attempt, 0, integer=True)) if attempt is not None else None
    p = float(r.number(probability, 0.0)) if probability is not None else None
    problem = check_fault(name, a, p)
    if problem:
        r.problems.append(node.problem(problem))
        return None
    return FaultSpec(name, a, p)


def load_mission(path: str | Path) -> Mission:
    """Return the Mission in ``path``. Raises ConfigError with every problem in the file."""
    root = load(path)
    r = _Reader()
    f = r.mapping(root, TOP_KEYS)
    base = Path(path).resolve().parent
    robot = r.mapping(f.get("robot"), ("controller",))
    perception = r.mapping(f.get("perception"), ("classifier",))
    grasp = r.mapping(f.get("grasp"), ("policy",))
    r.text(f.get("description"), None)  # read by people alone, but it must be text
    timeouts = dict(DEFAULT_TIMEOUTS_S)
    for stage, node in r.mapping(f.get("timeouts_s"), STAGES).items():
        timeouts[stage] = float(r.number(node, DEFAULT_TIMEOUTS_S[stage], 1.0, 3600.0))
    out = r.mapping(f.get("outputs"), ("report", "log", "rerun"))
    mission = Mission(
        name=r.text(f.get("name"), Path(path).stem) or Path(path).stem,
        path=str(path),
        world=_world(r, f.get("world"), base),
        controller=CONTROLLERS[r.choice(robot.get("controller"), "cylinder", CONTROLLERS,
                                        "controller")],
        policy=POLICIES[r.choice(grasp.get("policy"), "pca", POLICIES, "grasp policy")],
        classifier=r.text(perception.get("classifier"), None),
        recovery=_recovery(r, f.get("recovery")),
        faults=tuple(r.items(f.get("faults"), lambda n: _fault(r, n))),
        timeouts_s=timeouts,
        outputs=Outputs(*(r.output_path(out.get(k)) for k in ("report", "log", "rerun"))),
    )
    if r.problems:
        raise ConfigError(r.problems)
    return mission


def validate(paths: Iterable[str | Path]) -> list[Problem]:
    """Return every problem in every mission file and in the reality files each valid one
    names, each problem once (empty when all are valid)."""
    return validate_missions(paths)[0]


def validate_missions(paths: Iterable[str | Path]) -> tuple[list[Problem], list[Mission]]:
    """Return every problem in every mission file and in the reality files each valid one
    names, each problem once, and the missions found valid with their reality files (in the
    order given). Never raises ConfigError: problems are returned."""
    from .world.reality import load_reality

    problems: list[Problem] = []
    missions = []
    for path in paths:
        try:
            mission = load_mission(path)
            load_reality(mission.world.reality)
        except ConfigError as err:
            problems += [p for p in err.problems if p not in problems]
        else:
            missions.append(mission)
    return problems, missions
