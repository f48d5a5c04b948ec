#pragma once
// Estimator configuration: every parameter named, with its unit, parsed from YAML text.
// Defaults are the paper's simulation values (Table I) unless noted; config/estimator/*.yaml
// holds the simulation and real-platform files. Unknown keys, wrong types and out-of-range
// values are errors that name the key (dotted path, e.g. "camera.pixel_noise_px").
#include <string>
#include <vector>

#include <Eigen/Core>

#include "licd/core/estimator/clone_ops.hpp"
#include "licd/core/estimator/imu_model.hpp"
#include "licd/core/estimator/motion_initializer.hpp"
#include "licd/core/estimator/static_initializer.hpp"
#include "licd/core/estimator/zero_velocity.hpp"
#include "licd/core/lidar/lidar_updater.hpp"

namespace licd::estimator {

// Sensor-to-IMU calibration prior and whether each part is estimated online.
struct CalibrationConfig {
  Eigen::Matrix3d R_StoI = Eigen::Matrix3d::Identity();  // rotation sensor -> IMU
  Eigen::Vector3d p_IinS = Eigen::Vector3d::Zero();       // m, IMU origin in the sensor frame
  double dt_StoI = 0.0;                                   // s, t_imu = t_sensor + dt_StoI
  bool estimate_extrinsics = true;
  bool estimate_time_offset = true;
  double sigma_rotation_rad = 0.001;   // initial 1-sigma of each axis
  double sigma_translation_m = 0.01;
  double sigma_time_offset_s = 0.01;
};

struct CameraConfig {
  bool enabled = true;
  CalibrationConfig calibration;
  double pixel_noise_px = 1.0;          // 1-sigma of a tracked corner
  double focal_length_px = 460.0;       // converts pixel noise into normalized coordinates
  int max_clones = 11;                  // sliding window length
  int max_slam_points = 12;             // simulation 12, real platform 20
  int max_slam_updates = 20;            // lifetime of a SLAM point (KLT drift, docs/vio-tuning.md)
  int max_msckf_features = 60;          // MSCKF features per update
  double chi2_multiplier = 1.0;         // scales the 95% chi-square threshold
  TimeOffsetModel time_offset_model = TimeOffsetModel::kCloneJacobian;
  // Iterated MSCKF update (PointUpdateOptions): linearizations at most, and the pose
  // correction above which the update is linearized again.
  int max_update_iterations = 4;
  double iterate_above_m = 0.02;
  double iterate_above_rad = 0.002;
};

struct LidarConfig {
  bool enabled = false;                 // LiDAR clones, plane tracking and updates (LidarUpdater)
  CalibrationConfig calibration;
  double point_noise_m = 0.03;          // 1-sigma of a LiDAR point
  int max_clones = 8;
  int max_slam_planes = 8;
  // Front end (keys lidar.deskew.*, lidar.extraction.*, lidar.tracking.*, lidar.update.*; the
  // point noise, window, SLAM planes and FEJ come from the fields above, see lidar_options_from).
  lidar::LidarOptions frontend;
};

struct EstimatorConfig {
  ImuNoise imu;
  double imu_max_gap_s = 0.05;          // longer sample spacing is reported as a gap
  bool use_fej = true;                  // first-estimates Jacobians
  StaticInitConfig init;
  MotionInitConfig motion_init;         // init.in_motion, init.motion_*, init.recovery_*
  ZeroVelocityConfig zero_velocity;
  CameraConfig camera;
  LidarConfig lidar;
};

struct ConfigResult {
  bool ok = false;
  EstimatorConfig config;
  std::string error;  // names the offending key when !ok
};

// Parses YAML text; keys absent from the text keep their defaults: EstimatorConfig{}'s, or
// those given (a dataset's calibration, which the configuration overrides).
ConfigResult parse_estimator_config(const std::string& yaml_text);
ConfigResult parse_estimator_config(const std::string& yaml_text, const EstimatorConfig& defaults);

// Every key with its unit and description, for documentation and `--help`.
struct ConfigKey {
  std::string key;
  std::string unit;
  std::string description;
};
std::vector<ConfigKey> estimator_config_keys();

}  // namespace licd::estimator
