name: grasp_levels
description: >
  The grasp-benchmark objects of all three shape-complexity levels, cleared into the bins by
  the nearest-first tree (the benchmark objects have no class: each goes to the scrap bin).
world:
  objects: benchmark
  levels: [1, 2, 3]
  seed: 1
  reality: [hsr]
grasp:
  policy: pca
