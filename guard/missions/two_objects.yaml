name: guard_two_objects
description: >
  Two machine-shop objects, for the behaviour guard's one run per injected fault kind: small
  enough that every fault's detection and recovery runs in well under a minute.
world:
  objects: machine_shop
  ids: [wrench_1, glue_tube_1]
  seed: 1
  reality: [hsr]
robot:
  controller: cylinder
grasp:
  policy: pca
