name: one_object
description: >
  One machine-shop box: the cheapest whole mission (perceive, grasp, verify, transport, drop,
  return once), for the soak and the determinism tests.
world:
  objects: machine_shop
  ids: [battery_box_1]
  seed: 3
  reality: [hsr]
robot:
  controller: cylinder
grasp:
  policy: pca
