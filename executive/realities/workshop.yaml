description: >
  Everything in hsr.yaml plus what a real workshop adds: latency, friction and mass that differ
  from the catalogue, and a lighting change.
effects:
  - type: depth_noise
  - type: camera_extrinsic_error
  - type: base_motion_error
  - type: joint_error
  - type: arm_height_error
  - type: jaw_arc
  - type: latency
  - type: friction_scale
  - type: object_mass
  - type: lighting
