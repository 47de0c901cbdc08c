"""Skills: perception, grasping and control on a RobotInterface. No py_trees here."""
