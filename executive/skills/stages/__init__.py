"""The declutter stages as skills, one module per stage, mirroring ``behaviours/``: perceive,
choose, plan, align, grasp, verify, transport, drop and return (``home``).

Each works through a ``robot.RobotInterface`` and raises ``SkillFailure`` with what the robot
observed when it cannot do its job. None of them knows py_trees.
"""
