"""Return: drive back to the survey pose; the object is done, the next one starts."""

from __future__ import annotations

from ..skills.stages.home import return_home
from . import keys
from .stage import Stage


class ReturnHome(Stage):
    """SUCCESS at home with the object counted as placed."""

    stage = "return"
    title = "return"
    table_row = "return"

    def run(self) -> dict:
        ctx = self.context
        return_home(ctx.robot, self.signals)
        track = getattr(ctx.recovery.ledger.target, "track", None)
        if track is not None:
            ctx.tracks.end(track, "placed")
        ctx.recovery.placed()
        keys.publish(self.bb, ctx.recovery.ledger)
        return {}

    def describe(self, outputs: dict) -> str:
        return "home"
