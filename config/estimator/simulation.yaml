# licd estimator, simulation (lic-sim) defaults: the paper's Table I.
# Units are in the key names or in the comment after each value. Unknown keys are errors.
imu:
  gyro_noise_density: 1.6968e-04   # rad/s/sqrt(Hz), white noise
  gyro_random_walk: 1.9393e-05     # rad/s^2/sqrt(Hz), bias random walk
  accel_noise_density: 2.0e-3      # m/s^2/sqrt(Hz), white noise
  accel_random_walk: 3.0e-3        # m/s^3/sqrt(Hz), bias random walk
  max_gap_s: 0.05                  # IMU 200 Hz: longer spacing is reported as a gap
filter:
  use_fej: true                    # first-estimates Jacobians (consistency)
init:
  window_s: 0.5                    # still window: the first pose 0.5 s after the data start at rest
  still_accel_std: 0.1             # m/s^2, spread sqrt(trace(cov(a_m))) over the window
  still_gyro_std: 0.02             # rad/s
  motion_accel_std: 0.3            # m/s^2
  wait_for_motion: false           # start at rest at once (zero-velocity updates hold it)
  in_motion: true                  # no still window: start in motion (gravity from the rotated mean)
  motion_window_s: 1.0             # s
  motion_sigma_accel: 0.5          # m/s^2, mean acceleration over the window (tilt error ~ a/g)
  motion_sigma_velocity: 1.0       # m/s, velocity unknown in motion
  recovery_gap_s: 0.25             # IMU gap that restarts the filter, seeded by the last estimate
  recovery_window_s: 0.2           # s of IMU after the gap before the restart
  recovery_sigma_angular_accel: 1.0  # rad/s^2, heading uncertainty growth over a gap
  sigma_roll_pitch: 0.01           # rad
  sigma_yaw: 1.0e-4                # rad
  sigma_velocity: 0.01             # m/s
  sigma_position: 1.0e-4           # m
  sigma_gyro_bias: 5.0e-3          # rad/s
  sigma_accel_bias: 0.05           # m/s^2
zero_velocity:
  enabled: true
  window_s: 0.5
  sigma_velocity: 0.01             # m/s
camera:                            # 10 Hz
  enabled: true
  calibration:
    # Nominal optical frame on an x-forward IMU; lic-sim writes its own extrinsics.
    R_CtoI: [0, 0, 1,  -1, 0, 0,  0, -1, 0]
    p_IinC: [0.0, 0.0, 0.0]        # m
    dt_CtoI: 0.0                   # s, t_imu = t_cam + dt_CtoI
    estimate_extrinsics: true
    estimate_time_offset: true
    sigma_rotation_rad: 0.001
    sigma_translation_m: 0.01
    sigma_time_offset_s: 0.01      # Table I: time offset 0.01 s
  pixel_noise_px: 1.0              # Table I: pixel projection noise 1 px
  focal_length_px: 458.654         # EuRoC cam0 fx (lic-sim uses the EuRoC camera)
  max_clones: 11                   # Table I
  max_slam_points: 12              # Table I (simulation)
  max_slam_updates: 20             # updates before a SLAM point is retired (KLT drift, docs/vio-tuning.md)
  max_msckf_features: 60
  chi2_multiplier: 1.0
  time_offset_model: clone_jacobian
lidar:                             # 7 Hz
  enabled: false                   # LiDAR subsystem: issue 5
  calibration:
    R_LtoI: [1, 0, 0,  0, 1, 0,  0, 0, 1]
    p_IinL: [0.0, 0.0, 0.0]        # m
    dt_LtoI: 0.0                   # s
    estimate_extrinsics: true
    estimate_time_offset: true
    sigma_rotation_rad: 0.001      # Table I: rot. LtoI 0.001 rad
    sigma_translation_m: 0.01      # Table I: pos. IinL 0.01 m
    sigma_time_offset_s: 0.01      # Table I: time offset 0.01 s
  point_noise_m: 0.03              # Table I
  max_clones: 8                    # Table I
  max_slam_planes: 8               # Table I
