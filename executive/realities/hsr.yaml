description: >
  The HSR as Dex-Net MM measured it: Xtion depth noise (Sect. IV-A), base odometry and joint
  error that reproduce Table I through the controllers' motion, arm height error (the main
  failure mode of Sect. V-B), a small camera calibration error, and jaws closing along an arc.
effects:
  - type: depth_noise
    params: {sigma_center_mm: 2.0, sigma_corner_mm: 10.0, per_metre_mm: 4.0}
  - type: camera_extrinsic_error
    params: {sigma_deg: 0.12, sigma_mm: 1.2}
  - type: base_motion_error
    params: {per_metre: 0.015, per_rad: 0.005, per_metre_yaw_rad: 0.002, floor_mm: 0.5}
  - type: joint_error
    params: {sigma_deg: 0.15}
  - type: arm_height_error
    params: {bias_mm: 3.0, sigma_mm: 2.0}
  - type: jaw_arc
    params: {radius_mm: 100.0, neutral_width_mm: 70.0}
