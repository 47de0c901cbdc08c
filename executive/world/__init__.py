"""The simulated HSR world: everything a real robot could not observe stays in this package.

``world.World`` is the simulator (``physics``, ``motion``, ``gripper`` and ``sensing`` mixed in),
``simulated_robot.SimulatedRobot`` the robot contract over it, ``truth.Truth`` (``world.truth``)
the read-only ground truth for scoring, recording and experiments, ``effects/`` and ``reality``
what the nominal simulation leaves out, ``faults`` the faults injected on purpose;
``catalogue/`` holds the objects and ``oracle/`` the grasp labels from true geometry.
"""
