# licd estimator for the TUM visual-inertial datasets (TUM-VI; Schubert et al., IROS 2018),
# EuRoC/ASL export (dataset-*_512_16/mav0): Bosch BMI160 IMU at 200 Hz, cam0 at 20 Hz,
# 512x512, fisheye (equidistant model), hardware-synchronized with the IMU. No LiDAR.
#
#   lic-replay --config config/datasets/tumvi.yaml --recording dataset-room1_512_16 --trajectory-out est.txt
#
# Intrinsics (equidistant) and the camera-IMU extrinsics come from the dataset's sensor.yaml
# files, as for EuRoC; keys set here override them.
imu:
  # TUM-VI's IMU calibration (the dataset's imu_config: BMI160 densities as calibrated).
  gyro_noise_density: 1.6e-04      # rad/s/sqrt(Hz)
  gyro_random_walk: 2.2e-05        # rad/s^2/sqrt(Hz)
  accel_noise_density: 2.8e-3      # m/s^2/sqrt(Hz)
  accel_random_walk: 8.6e-4        # m/s^3/sqrt(Hz)
  max_gap_s: 0.025                 # 200 Hz
filter:
  use_fej: true
init:
  # Hand-held: the sequences start with the sensor held still (a hand trembles: looser bounds).
  window_s: 1.0
  still_accel_std: 0.2             # m/s^2
  still_gyro_std: 0.03             # rad/s
  motion_accel_std: 0.4            # m/s^2
  wait_for_motion: true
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
camera:                            # 20 Hz
  enabled: true
  calibration:
    estimate_extrinsics: true
    estimate_time_offset: true
    sigma_rotation_rad: 0.005
    sigma_translation_m: 0.01
    sigma_time_offset_s: 0.005
  pixel_noise_px: 1.0
  max_clones: 11
  max_slam_points: 25
  max_slam_updates: 20
  max_msckf_features: 60
  chi2_multiplier: 1.0
  time_offset_model: clone_jacobian
lidar:
  enabled: false                   # TUM-VI has no LiDAR
