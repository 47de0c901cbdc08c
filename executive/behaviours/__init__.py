"""py_trees behaviours: one stage each, thin wrappers that call a skill.

Each stage behaviour reads its inputs from the blackboard (namespace ``/declutter``), calls one
skill, writes its outputs and returns SUCCESS, or FAILURE with the failure on the blackboard and
what was observed in ``feedback_message``. Skills run the simulated robot to the end of the
stage within one tick, so the tree advances one stage per visit and simulated time passes inside.
"""
