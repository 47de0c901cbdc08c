description: >
  A head-tilt encoder zeroed 1 degree off: add it to `hsr` (`--reality hsr --reality
  examples/realities/head_tilt.yaml`) to make "real" data the hsr simulation lacks.
effects:
  - type: head_tilt_bias
    params: {bias_deg: 1.0}
