"""Drop: open the jaws over the bin."""

from __future__ import annotations

from ..skills.stages.drop import drop
from .stage import Stage


class Drop(Stage):
    """SUCCESS once the jaws are open over the bin."""

    stage = "drop"
    title = "drop into bin"
    table_row = "drop"

    def run(self) -> dict:
        return {"width_m": drop(self.context.robot, self.signals)}

    def describe(self, outputs: dict) -> str:
        return "released into the bin"
