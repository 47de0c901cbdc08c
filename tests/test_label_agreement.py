"""The physical trials the ray-cast labels are checked against, in full pybullet."""

import numpy as np

from executive.experiments.label_agreement import physical_trial
from executive.skills.control import GraspPose
from executive.world.catalogue.objects import by_id
from executive.world.oracle.heap import Heap


def test_a_part_that_pivots_in_the_jaws_is_a_failed_trial():
    # The open-end wrench gripped across one end's prongs: square it hangs still; 20 degrees
    # off, the pads hold the prongs' corners and the wrench turns about the jaw axis.
    with Heap([by_id("wrench_1")], np.random.default_rng(0), settle_s=0.2,
              placements=[(0.0, 0.0, 0.0)]) as heap:
        square = physical_trial(heap, GraspPose(0.071, 0.0, 0.0045, np.pi / 2), seed=0)
        off = physical_trial(heap, GraspPose(0.071, 0.0, 0.0045, np.pi / 2 + np.deg2rad(20)),
                             seed=0)
    assert (square, off) == ("success", "pivoted")
