# licd estimator for the EuRoC MAV datasets (ASL, ETH Zurich; Burri et al., IJRR 2016):
# ADIS16448 IMU at 200 Hz, MT9V034 global-shutter camera cam0 at 20 Hz (752x480), no LiDAR.
#
#   lic-replay --config config/datasets/euroc.yaml --recording V1_01_easy --trajectory-out est.txt
#
# The camera-IMU extrinsics and the intrinsics are not set here: they come from the dataset's
# own mav0/cam0/sensor.yaml and mav0/imu0/sensor.yaml (T_BS). A key set here overrides the
# dataset (e.g. camera.calibration.R_CtoI). The dataset stamps camera and IMU on one clock.
imu:
  # White noise: the dataset's imu0/sensor.yaml states the ADIS16448's datasheet densities
  # (gyro 1.6968e-4 rad/s/sqrt(Hz), accel 2.0e-3 m/s^2/sqrt(Hz)), the IMU on a bench. On the
  # Firefly the rotors shake it: V1_01's real stream has sample-to-sample noise of
  # 1.2e-3..3.9e-3 rad/s/sqrt(Hz) and 0.041..0.10 m/s^2/sqrt(Hz) per axis in flight
  # (0.0012..0.003 and 0.015..0.041 standing with the rotors on), 10-50x the datasheet.
  # With the datasheet values the filter integrates the vibration as if it were motion
  # (0.42 m of false motion in 3.7 s standing, tests/replay/test_euroc_real.cpp). These are
  # the per-axis RMS of the flight figures. Bias random walks: the datasheet's.
  gyro_noise_density: 2.7e-03      # rad/s/sqrt(Hz)
  gyro_random_walk: 1.9393e-05     # rad/s^2/sqrt(Hz)
  accel_noise_density: 8.0e-2      # m/s^2/sqrt(Hz)
  accel_random_walk: 3.0e-3        # m/s^3/sqrt(Hz)
  max_gap_s: 0.025                 # 200 Hz: four missed samples
filter:
  use_fej: true
init:
  # Every EuRoC sequence starts on the ground: initialize at the take-off, from the still
  # window before it. The rotors spin while the MAV stands: on V1_01's stand the specific
  # force spreads by 0.24-1.1 m/s^2 and the rate by 0.016-0.085 rad/s over 1 s windows
  # (sqrt(trace(cov)), measured on ../shared/data/real/euroc_V1_01_micro), the take-off by
  # 2.1-2.4 m/s^2. "Still" on this IMU is vibration below the take-off's.
  window_s: 1.0
  still_accel_std: 1.3             # m/s^2
  still_gyro_std: 0.12             # rad/s
  motion_accel_std: 1.5            # m/s^2
  wait_for_motion: true
  # Standing, tilt and accelerometer bias are one unknown: V1_01's stand puts the specific
  # force 2.7 deg from Vicon's up (0.46 m/s^2 of bias along y). Both sigmas cover that.
  sigma_roll_pitch: 0.035          # rad (2 deg: what 0.35 m/s^2 of bias hides)
  sigma_yaw: 1.0e-4                # rad
  sigma_velocity: 0.01             # m/s
  sigma_position: 1.0e-4           # m
  sigma_gyro_bias: 5.0e-3          # rad/s
  sigma_accel_bias: 0.35           # m/s^2
zero_velocity:
  enabled: true
  window_s: 0.5
  sigma_velocity: 0.01             # m/s
camera:                            # 20 Hz
  enabled: true
  calibration:
    estimate_extrinsics: true
    estimate_time_offset: true
    sigma_rotation_rad: 0.005      # the dataset's Kalibr calibration: good to a few mrad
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
  enabled: false                   # EuRoC has no LiDAR
