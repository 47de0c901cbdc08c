"""The trial log: JSON Lines, one record per stage attempt (see docs/trial_log.md).

Records hold what the robot observed; ground truth, for scoring only, sits under ``truth``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import IO

import numpy as np

SCHEMA = "executive.trial_log/2"


def _plain(value: object) -> object:
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


class TrialLog:
    """Collects records in memory and, given a path, writes each as it comes (so nothing
    recorded is lost if the run stops)."""

    def __init__(self, path: str | Path | None, header: dict) -> None:
        self.records: list[dict] = []
        self._file: IO[str] | None = None
        if path is not None:
            Path(path).parent.mkdir(parents=True, exist_ok=True)
            self._file = open(path, "w")  # noqa: SIM115 - kept open for the mission's length
        self.write({"schema": SCHEMA, "type": "header", **header})

    def write(self, record: dict) -> None:
        """Append one record."""
        record = _plain(record)
        self.records.append(record)
        if self._file is not None:
            self._file.write(json.dumps(record) + "\n")
            self._file.flush()

    def close(self) -> None:
        """Close the file, if any."""
        if self._file is not None:
            self._file.close()
            self._file = None

    def stages(self, stage: str | None = None) -> list[dict]:
        """Return the stage records (of one ``stage`` if given)."""
        return [r for r in self.records if r.get("type") == "stage"
                and (stage is None or r["stage"] == stage)]
