name: three_objects
description: >
  Three machine-shop objects (a box, a tube, a tool), laid out afresh on every seed: small enough
  that ten trials of "real" data and ten of simulation take minutes, for trying the diagnosis.
world:
  objects: machine_shop
  ids: [battery_box_1, glue_tube_1, wrench_1]
  seed: 1
  reality: [hsr]
robot:
  controller: cylinder
grasp:
  policy: pca
