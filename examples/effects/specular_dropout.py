"""An effect from outside the project's library, written only against the public ``Effect``
hooks, as another lab would: specular dropout.

Shiny parts and a bright floor return no depth where the projector's light comes straight
back: a structured-light sensor reports holes, most of them near the image centre, where the
surface faces the camera. The project's own effects add noise to depth but never remove it,
so the diagnosis has no candidate for this and should say so.

Use it by putting this folder on ``PYTHONPATH`` and naming ``specular_dropout:SpecularDropout``
in a reality file.
"""

import numpy as np

from executive.world.effects import Effect


class SpecularDropout(Effect):
    name = "specular_dropout"
    prior = {"fraction": (0.0, 0.5), "radius": (0.2, 0.8)}
    defaults = {"fraction": 0.0, "radius": 0.5}
    source = "structured-light depth holes on specular surfaces; range a guess"

    def on_depth(self, depth_m, k, rng):
        v, u = np.mgrid[0:depth_m.shape[0], 0:depth_m.shape[1]]
        r = np.hypot(u - k.cx, v - k.cy) / np.hypot(k.cx, k.cy)
        lost = (r < self.params["radius"]) & (rng.random(depth_m.shape)
                                               < self.params["fraction"])
        return np.where(lost, 0.0, depth_m)
