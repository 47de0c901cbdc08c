"""Transport: carry the object to the bin of its class."""

from __future__ import annotations

from ..skills.stages.transport import Dropped, bin_for, transport
from . import keys
from .stage import Stage


class Transport(Stage):
    """SUCCESS over the bin; FAILURE transport.drop when the jaws closed on nothing on the way,
    the object's track then predicting it on the floor where the hand lost it."""

    stage = "transport"
    title = "transport"
    table_row = "drop"

    def run(self) -> dict:
        ctx = self.context
        target = self.bb.get(keys.TARGET)
        try:
            width = transport(ctx.robot, bin_for(target.label, ctx.bins),
                              self.bb.get(keys.HELD_WIDTH), self.signals)
        except Dropped as fell:
            if target.track is not None:
                ctx.tracks.dropped(target.track, fell.fell_at_xy)
            raise
        return {"bin": target.label, "width_m": width}

    def describe(self, outputs: dict) -> str:
        return f"over the {outputs['bin']} bin"
