"""Drop: open the jaws over the bin."""

from __future__ import annotations

from ..skills.stages.drop import check_release, drop
from ..skills.stages.transport import bin_for
from . import keys
from .stage import Stage


class Drop(Stage):
    """SUCCESS once the jaws are open over the bin and a look at the floor around it finds
    nothing beside the bins; FAILURE drop.outside_bin when it does."""

    stage = "drop"
    title = "drop into bin"
    table_row = "drop"

    def run(self) -> dict:
        ctx = self.context
        width = drop(ctx.robot, self.signals)
        check_release(ctx.robot, bin_for(self.bb.get(keys.TARGET).label, ctx.bins), ctx.rng,
                      self.signals)
        return {"width_m": width}

    def describe(self, outputs: dict) -> str:
        return "released into the bin"
