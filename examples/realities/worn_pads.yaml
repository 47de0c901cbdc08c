description: >
  Finger pads worn to a third of new rubber's friction: add it to `hsr` (`--reality hsr
  --reality examples/realities/worn_pads.yaml`) to make "real" data the hsr simulation lacks.
effects:
  - type: pad_wear
    params: {scale: 0.3}
