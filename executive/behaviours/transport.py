"""Transport: carry the object to the bin of its class."""

from __future__ import annotations

from ..skills.stages.transport import bin_for, transport
from . import keys
from .stage import Stage


class Transport(Stage):
    """SUCCESS over the bin; FAILURE transport.drop when the jaws closed on nothing on the way."""

    stage = "transport"
    title = "transport"
    table_row = "drop"

    def run(self) -> dict:
        ctx = self.context
        label = self.bb.get(keys.TARGET).label
        width = transport(ctx.robot, bin_for(label, ctx.bins), self.bb.get(keys.HELD_WIDTH),
                          self.signals)
        return {"bin": label, "width_m": width}

    def describe(self, outputs: dict) -> str:
        return f"over the {outputs['bin']} bin"
