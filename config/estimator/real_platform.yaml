# licd estimator, real platform: Velodyne VLP-16, Xsens MTi IMU (400 Hz), global-shutter
# camera (20 Hz, 1920x1200): the paper's Table IV. All time offsets start at zero and are
# estimated online, as in the paper. Replace the extrinsics with the platform's calibration.
imu:
  # Xsens MTi-100 series datasheet densities (0.01 deg/s/sqrt(Hz), 60 ug/sqrt(Hz)), random
  # walks inflated to cover temperature drift.
  gyro_noise_density: 1.75e-4      # rad/s/sqrt(Hz)
  gyro_random_walk: 4.0e-5         # rad/s^2/sqrt(Hz)
  accel_noise_density: 6.0e-4      # m/s^2/sqrt(Hz)
  accel_random_walk: 1.0e-3        # m/s^3/sqrt(Hz)
  max_gap_s: 0.02                  # 400 Hz: eight missed samples
filter:
  use_fej: true
init:
  window_s: 0.5                    # still window: the first pose 0.5 s after the data start at rest
  still_accel_std: 0.1
  still_gyro_std: 0.02
  motion_accel_std: 0.3
  wait_for_motion: false           # start at rest at once (zero-velocity updates hold it)
  in_motion: true                  # no still window: start in motion (gravity from the rotated mean)
  motion_window_s: 1.0             # s
  motion_sigma_accel: 0.5          # m/s^2, mean acceleration over the window (tilt error ~ a/g)
  motion_sigma_velocity: 1.0       # m/s, velocity unknown in motion
  recovery_gap_s: 0.25             # IMU gap that restarts the filter, seeded by the last estimate
  recovery_window_s: 0.2           # s of IMU after the gap before the restart
  recovery_sigma_angular_accel: 1.0  # rad/s^2, heading uncertainty growth over a gap
  sigma_roll_pitch: 0.01
  sigma_yaw: 1.0e-4
  sigma_velocity: 0.01
  sigma_position: 1.0e-4
  sigma_gyro_bias: 5.0e-3
  sigma_accel_bias: 0.05
zero_velocity:
  enabled: true
  window_s: 0.5
  sigma_velocity: 0.01
camera:
  enabled: true
  calibration:
    R_CtoI: [0, 0, 1,  -1, 0, 0,  0, -1, 0]   # nominal: optical axis along IMU x
    p_IinC: [0.0, 0.0, 0.0]
    dt_CtoI: 0.0
    estimate_extrinsics: true
    estimate_time_offset: true
    sigma_rotation_rad: 0.02
    sigma_translation_m: 0.05
    sigma_time_offset_s: 0.02
  pixel_noise_px: 1.5
  focal_length_px: 1400.0          # of the 1920x1200 camera; set from its calibration
  max_clones: 11                   # Table IV
  max_slam_points: 20              # Table IV
  max_slam_updates: 20             # updates before a SLAM point is retired (KLT drift, docs/vio-tuning.md)
  max_msckf_features: 60
  chi2_multiplier: 1.0
  time_offset_model: clone_jacobian
lidar:
  enabled: true                    # consumed once the LiDAR subsystem (issue 5) lands
  calibration:
    R_LtoI: [1, 0, 0,  0, 1, 0,  0, 0, 1]
    p_IinL: [0.0, 0.0, 0.0]
    dt_LtoI: 0.0
    estimate_extrinsics: true
    estimate_time_offset: true
    sigma_rotation_rad: 0.02
    sigma_translation_m: 0.05
    sigma_time_offset_s: 0.02
  point_noise_m: 0.03
  max_clones: 8                    # Table IV
  max_slam_planes: 8               # Table IV
