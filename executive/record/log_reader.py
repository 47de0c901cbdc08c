"""Reading trial logs back: every problem located as FILE:LINE and field, seed and truth removed.

A log read here is treated as a real robot's: whatever the header's ``seed`` and the records'
``truth`` say (logs written by ``run --log`` carry both, for scoring), they are dropped on
reading, so nothing downstream can lean on them. Logs of schema ``executive.trial_log/1`` lack
the stage signals and are refused with what to do about it.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from .trial_log import SCHEMA

OLD_SCHEMAS = {"executive.trial_log/1": "it predates the stage signals the diagnosis compares; "
                                        "record it again with this version's `executive "
                                        "collect` (or `executive run --log`)"}
HIDDEN_HEADER_KEYS = frozenset({"seed"})
HIDDEN_RECORD_KEYS = frozenset({"truth"})
"""What a real robot's log cannot know, removed on reading."""
OUTCOMES = ("success", "failure")


@dataclass(frozen=True)
class LogProblem:
    """One thing wrong with a log: where (file, line from 1, field) and what."""

    path: Path
    line: int
    field: str
    message: str

    def __str__(self) -> str:
        where = f"{self.path}:{self.line}"
        if self.field:
            return f"{where}: {self.field}: {self.message}"
        return f"{where}: {self.message}"


class LogError(Exception):
    """Logs that cannot be used; ``problems`` holds every problem found, in order."""

    def __init__(self, problems: list[LogProblem]) -> None:
        self.problems = problems
        super().__init__("\n".join(map(str, problems)))

    def __reduce__(self) -> tuple:
        return (type(self), (self.problems,))


@dataclass
class TrialRecord:
    """One mission's log as read: the header (without ``seed``), its stage names in order,
    and its stage and recovery records (without ``truth``)."""

    path: Path
    header: dict
    stages: list[str]
    records: list[dict] = field(default_factory=list)
    recoveries: list[dict] = field(default_factory=list)


@dataclass
class ReadResult:
    """The trials read, and what ``skip_bad`` left out (each skipped record or file)."""

    trials: list[TrialRecord]
    skipped: list[LogProblem]


def read_log(path: str | Path, skip_bad: bool = False) -> tuple[TrialRecord, list[LogProblem]]:
    """Return one log and the problems skipped in it (only with ``skip_bad``).

    Raises LogError with every problem when the file is not a usable trial log; with
    ``skip_bad`` only a file with no usable header is refused, bad records are skipped.
    """
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
    except (OSError, UnicodeDecodeError) as err:
        raise LogError([LogProblem(path, 0, "", f"cannot be read: {err}")]) from None
    if not lines:
        raise LogError([LogProblem(path, 1, "", "empty file: not a trial log")])
    header, problems = _header(path, lines[0])
    if header is None:
        raise LogError(problems)
    stages = header["stages"]
    trial = TrialRecord(path, {k: v for k, v in header.items() if k not in HIDDEN_HEADER_KEYS},
                        list(stages))
    bad: list[LogProblem] = []
    for number, text in enumerate(lines[1:], start=2):
        record, found = _record(path, number, text, stages)
        if found:
            bad += found
            continue
        if record["type"] == "stage":
            trial.records.append(record)
        else:
            trial.recoveries.append(record)
    if bad and not skip_bad:
        raise LogError(bad)
    return trial, bad


def read_logs(directory: str | Path, skip_bad: bool = False) -> ReadResult:
    """Return every trial log (``*.jsonl``) in ``directory``, in name order, skipping its
    ``truth/`` folder unread.

    Raises LogError when the folder is missing or holds no log, and, unless ``skip_bad``,
    with every problem of every file; with ``skip_bad`` foreign files and bad records are
    skipped and counted, and only a folder left with no usable trial is refused.
    """
    directory = Path(directory)
    if not directory.is_dir():
        raise LogError([LogProblem(directory, 0, "", "no such folder of trial logs")])
    files = sorted(p for p in directory.iterdir() if p.is_file())
    logs = [p for p in files if p.suffix == ".jsonl"]
    skipped = [LogProblem(p, 0, "", "not a .jsonl trial log") for p in files
               if p.suffix != ".jsonl"]
    if not logs:
        raise LogError([LogProblem(directory, 0, "", "holds no trial log (*.jsonl)")])
    trials, problems = [], []
    for path in logs:
        try:
            trial, bad = read_log(path, skip_bad)
        except LogError as err:
            problems += err.problems
            continue
        trials.append(trial)
        skipped += bad
    if problems and not skip_bad:
        raise LogError(problems)
    skipped += problems
    if not trials:
        raise LogError(skipped or [LogProblem(directory, 0, "", "no usable trial")])
    return ReadResult(trials, skipped)


def _header(path: Path, text: str) -> tuple[dict | None, list[LogProblem]]:
    value, problem = _json(path, 1, text)
    if problem is not None:
        return None, [problem]
    if not isinstance(value, dict) or value.get("type") != "header":
        return None, [LogProblem(path, 1, "type", "the first line must be the log's header")]
    schema = value.get("schema")
    if schema in OLD_SCHEMAS:
        return None, [LogProblem(path, 1, "schema", f"'{schema}' is not read: "
                                 f"{OLD_SCHEMAS[schema]}")]
    if schema != SCHEMA:
        return None, [LogProblem(path, 1, "schema", f"expected '{SCHEMA}', got {schema!r}: "
                                 "not a trial log of this project")]
    stages = value.get("stages")
    if not (isinstance(stages, list) and stages and all(isinstance(s, str) for s in stages)):
        return None, [LogProblem(path, 1, "stages", "expected the list of stage names")]
    return value, []


def _record(path: Path, number: int, text: str,
            stages: Iterable[str]) -> tuple[dict, list[LogProblem]]:
    value, problem = _json(path, number, text)
    if problem is not None:
        return {}, [problem]
    if not isinstance(value, dict):
        return {}, [LogProblem(path, number, "", "expected a JSON object")]
    kind = value.get("type")
    if kind == "recovery":
        return {k: v for k, v in value.items() if k not in HIDDEN_RECORD_KEYS}, []
    if kind != "stage":
        return {}, [LogProblem(path, number, "type", f"expected 'stage' or 'recovery', got "
                               f"{kind!r}")]
    problems = []
    if value.get("stage") not in set(stages):
        problems.append(LogProblem(path, number, "stage", f"{value.get('stage')!r} is not one "
                                   "of the header's stages"))
    if value.get("outcome") not in OUTCOMES:
        problems.append(LogProblem(path, number, "outcome", f"expected one of {OUTCOMES}, got "
                                   f"{value.get('outcome')!r}"))
    elif value["outcome"] == "failure" and not isinstance(
            (value.get("failure") or {}).get("kind"), str):
        problems.append(LogProblem(path, number, "failure.kind", "a failure needs its kind"))
    if not isinstance(value.get("sim_s"), int | float):
        problems.append(LogProblem(path, number, "sim_s", "expected a number of seconds"))
    if not isinstance(value.get("signals"), dict):
        problems.append(LogProblem(path, number, "signals", "expected a mapping of signals"))
    if problems:
        return {}, problems
    return {k: v for k, v in value.items() if k not in HIDDEN_RECORD_KEYS}, []


def _json(path: Path, number: int, text: str) -> tuple[object, LogProblem | None]:
    try:
        return json.loads(text), None
    except json.JSONDecodeError as err:
        cut = " (the line is cut short: a truncated log?)" if err.pos >= len(text) - 1 else ""
        return None, LogProblem(path, number, "", f"corrupt JSON at column {err.colno}: "
                                f"{err.msg}{cut}")
