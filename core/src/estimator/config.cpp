#include "licd/core/estimator/config.hpp"

#include "config_schema.hpp"
#include "../lidar/lidar_options_schema.hpp"

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <stdexcept>
#include <utility>
#include <variant>

#include <Eigen/LU>
#include <yaml-cpp/yaml.h>

namespace licd::estimator {
namespace {

using config_schema::Field;
using config_schema::kInf;

void add_calibration(std::vector<Field>& f, const std::string& s, CalibrationConfig& c,
                     const std::string& sensor) {
  f.push_back({s + ".R_" + sensor + "toI", &c.R_StoI, -kInf, kInf, "-",
               "rotation " + sensor + " -> IMU, 9 numbers row-major"});
  f.push_back({s + ".p_Iin" + sensor, &c.p_IinS, -10, 10, "m", "IMU origin in the sensor frame"});
  f.push_back({s + ".dt_" + sensor + "toI", &c.dt_StoI, -1, 1, "s", "time offset, t_imu = t_sensor + dt"});
  f.push_back({s + ".estimate_extrinsics", &c.estimate_extrinsics, 0, 0, "-", "online extrinsic calibration"});
  f.push_back({s + ".estimate_time_offset", &c.estimate_time_offset, 0, 0, "-", "online time-offset calibration"});
  f.push_back({s + ".sigma_rotation_rad", &c.sigma_rotation_rad, 1e-9, 1, "rad", "prior 1-sigma per axis"});
  f.push_back({s + ".sigma_translation_m", &c.sigma_translation_m, 1e-9, 1, "m", "prior 1-sigma per axis"});
  f.push_back({s + ".sigma_time_offset_s", &c.sigma_time_offset_s, 1e-9, 1, "s", "prior 1-sigma"});
}

std::vector<Field> schema(EstimatorConfig& c) {
  std::vector<Field> f;
  f.push_back({"imu.gyro_noise_density", &c.imu.gyro_noise_density, 1e-9, 1, "rad/s/sqrt(Hz)", "gyroscope white noise"});
  f.push_back({"imu.gyro_random_walk", &c.imu.gyro_random_walk, 1e-12, 1, "rad/s^2/sqrt(Hz)", "gyroscope bias random walk"});
  f.push_back({"imu.accel_noise_density", &c.imu.accel_noise_density, 1e-9, 10, "m/s^2/sqrt(Hz)", "accelerometer white noise"});
  f.push_back({"imu.accel_random_walk", &c.imu.accel_random_walk, 1e-12, 10, "m/s^3/sqrt(Hz)", "accelerometer bias random walk"});
  f.push_back({"imu.max_gap_s", &c.imu_max_gap_s, 1e-4, 10, "s", "sample spacing reported as a gap"});
  f.push_back({"filter.use_fej", &c.use_fej, 0, 0, "-", "first-estimates Jacobians"});
  f.push_back({"init.window_s", &c.init.window_s, 0.05, 30, "s", "still window length"});
  f.push_back({"init.still_accel_std", &c.init.still_accel_std, 0, 10, "m/s^2", "max spread sqrt(tr cov) of a_m when still"});
  f.push_back({"init.still_gyro_std", &c.init.still_gyro_std, 0, 10, "rad/s", "max spread of w_m when still"});
  f.push_back({"init.motion_accel_std", &c.init.motion_accel_std, 0, 100, "m/s^2", "min spread of a_m for motion"});
  f.push_back({"init.wait_for_motion", &c.init.wait_for_motion, 0, 0, "-", "start at the onset of motion"});
  f.push_back({"init.sigma_roll_pitch", &c.init.sigma_roll_pitch, 1e-9, 1, "rad", "initial 1-sigma"});
  f.push_back({"init.sigma_yaw", &c.init.sigma_yaw, 1e-9, 4, "rad", "initial 1-sigma"});
  f.push_back({"init.sigma_velocity", &c.init.sigma_velocity, 1e-9, 10, "m/s", "initial 1-sigma"});
  f.push_back({"init.sigma_position", &c.init.sigma_position, 1e-9, 100, "m", "initial 1-sigma"});
  f.push_back({"init.sigma_gyro_bias", &c.init.sigma_gyro_bias, 1e-9, 1, "rad/s", "initial 1-sigma"});
  f.push_back({"init.sigma_accel_bias", &c.init.sigma_accel_bias, 1e-9, 10, "m/s^2", "initial 1-sigma"});
  f.push_back({"init.in_motion", &c.motion_init.enabled, 0, 0, "-", "start in motion when no still window comes"});
  f.push_back({"init.motion_window_s", &c.motion_init.window_s, 0.05, 30, "s", "IMU window of a start in motion"});
  f.push_back({"init.motion_sigma_accel", &c.motion_init.sigma_mean_accel, 1e-3, 20, "m/s^2", "1-sigma of the mean acceleration over a window"});
  f.push_back({"init.motion_sigma_velocity", &c.motion_init.sigma_velocity, 1e-3, 100, "m/s", "initial 1-sigma in motion"});
  f.push_back({"init.recovery_gap_s", &c.motion_init.recovery_gap_s, 0, 60, "s", "IMU gap that restarts the filter (0: never)"});
  f.push_back({"init.recovery_window_s", &c.motion_init.recovery_window_s, 0.02, 10, "s", "IMU after a gap before the restart"});
  f.push_back({"init.recovery_sigma_angular_accel", &c.motion_init.sigma_angular_accel, 1e-3, 100, "rad/s^2", "1-sigma over a gap"});
  f.push_back({"zero_velocity.enabled", &c.zero_velocity.enabled, 0, 0, "-", "zero-velocity updates when still"});
  f.push_back({"zero_velocity.window_s", &c.zero_velocity.window_s, 0.01, 10, "s", "IMU window judged for stillness"});
  f.push_back({"zero_velocity.sigma_velocity", &c.zero_velocity.sigma_velocity, 1e-6, 10, "m/s", "pseudo-measurement noise"});
  f.push_back({"camera.enabled", &c.camera.enabled, 0, 0, "-", "camera updates"});
  add_calibration(f, "camera.calibration", c.camera.calibration, "C");
  f.push_back({"camera.pixel_noise_px", &c.camera.pixel_noise_px, 1e-3, 100, "px", "1-sigma of a feature"});
  f.push_back({"camera.focal_length_px", &c.camera.focal_length_px, 1, 1e5, "px", "for the normalized noise"});
  f.push_back({"camera.max_clones", &c.camera.max_clones, 2, 100, "-", "sliding window length"});
  f.push_back({"camera.max_slam_points", &c.camera.max_slam_points, 0, 1000, "-", "SLAM points in the state"});
  f.push_back({"camera.max_slam_updates", &c.camera.max_slam_updates, 1, 1000000, "-", "updates before a SLAM point is retired"});
  f.push_back({"camera.max_msckf_features", &c.camera.max_msckf_features, 0, 10000, "-", "MSCKF features per update"});
  f.push_back({"camera.chi2_multiplier", &c.camera.chi2_multiplier, 0.1, 100, "-", "scales the 95% threshold"});
  f.push_back({"camera.max_update_iterations", &c.camera.max_update_iterations, 1, 100, "-", "linearizations of an MSCKF update"});
  f.push_back({"camera.iterate_above_m", &c.camera.iterate_above_m, 0, 100, "m", "pose correction that relinearizes"});
  f.push_back({"camera.iterate_above_rad", &c.camera.iterate_above_rad, 0, 10, "rad", "rotation correction that relinearizes"});
  f.push_back({"camera.time_offset_model", &c.camera.time_offset_model, 0, 0, "-", "clone_jacobian | feature_velocity"});
  f.push_back({"lidar.enabled", &c.lidar.enabled, 0, 0, "-", "LiDAR updates"});
  add_calibration(f, "lidar.calibration", c.lidar.calibration, "L");
  f.push_back({"lidar.point_noise_m", &c.lidar.point_noise_m, 1e-5, 10, "m", "1-sigma of a LiDAR point"});
  f.push_back({"lidar.max_clones", &c.lidar.max_clones, 2, 100, "-", "sliding window length"});
  f.push_back({"lidar.max_slam_planes", &c.lidar.max_slam_planes, 0, 1000, "-", "SLAM planes in the state"});
  for (Field& lf : lidar::lidar_option_fields(c.lidar.frontend, "lidar.", false)) f.push_back(std::move(lf));
  return f;
}

void check_consistency(const EstimatorConfig& c) {
  if (c.init.still_accel_std >= c.init.motion_accel_std) {
    config_schema::fail("init.motion_accel_std", "must exceed init.still_accel_std");
  }
  lidar::check_lidar_options(c.lidar.frontend, "lidar.");
}

}  // namespace

ConfigResult parse_estimator_config(const std::string& yaml_text) { return parse_estimator_config(yaml_text, EstimatorConfig{}); }

ConfigResult parse_estimator_config(const std::string& yaml_text, const EstimatorConfig& defaults) {
  ConfigResult result;
  result.config = defaults;
  result.error = config_schema::read_document(yaml_text, [&result](const YAML::Node& root) {
    if (!root.IsNull()) config_schema::walk(root, schema(result.config));
    check_consistency(result.config);
  });
  result.ok = result.error.empty();
  if (!result.ok) result.config = EstimatorConfig{};
  return result;
}

std::vector<ConfigKey> estimator_config_keys() {
  EstimatorConfig c;
  std::vector<ConfigKey> out;
  for (const Field& f : schema(c)) out.push_back({f.key, f.unit, f.description});
  return out;
}

}  // namespace licd::estimator
