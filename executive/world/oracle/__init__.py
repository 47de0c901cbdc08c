"""The labelling oracle: ground truth for grasp data, outside any robot's world.

``heap`` drops objects on a bare floor in a pybullet client of its own and renders them from
free cameras; ``grasp_truth`` judges top-down grasps on a heap's true geometry by ray casts.
"""
