name: machine_shop_ik
description: >
  The paper's declutter trial (Sect. V-B): ten machine-shop objects, two per class, singulated
  on the floor in front of the robot; each goes to the bin of its class.
world:
  objects: machine_shop
  per_class: 2
  seed: 1
  reality: [hsr]
robot:
  controller: ik
grasp:
  policy: pca
recovery:
  max_attempts_per_object: 4
  max_failures: 30
