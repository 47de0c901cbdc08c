name: faults
description: >
  The machine-shop trial with faults injected on purpose, to watch detection and recovery:
  the first grasp of every object misses, a third of the transports drop their object, and
  the first close-up of each object disagrees about its class.
world:
  objects: machine_shop
  per_class: 2
  seed: 1
  reality: [hsr]
faults:
  - {fault: grasp.miss, attempt: 1}
  - {fault: transport.drop, probability: 0.3}
  - {fault: perceive.misclassify, attempt: 1}
recovery:
  table:
    grasp.miss:
      - {action: replan_excluding, times: 2}
      - {action: skip_object}
outputs:
  report: out/faults.report.json
