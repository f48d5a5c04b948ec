// Estimator configuration: the shipped files parse, defaults follow the paper, and every bad
// input is an error naming its key.
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "licd/core/estimator/config.hpp"

namespace licd::estimator {
namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Config, ShippedSimulationFileFollowsThePaperTable) {
  const ConfigResult r = parse_estimator_config(read_text(std::string(LICD_SOURCE_DIR) +
                                                          "/config/estimator/simulation.yaml"));
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_DOUBLE_EQ(r.config.imu.gyro_noise_density, 1.6968e-04);
  EXPECT_DOUBLE_EQ(r.config.imu.accel_random_walk, 3.0e-3);
  EXPECT_EQ(r.config.camera.max_clones, 11);
  EXPECT_EQ(r.config.camera.max_slam_points, 12);
  EXPECT_EQ(r.config.lidar.max_clones, 8);
  EXPECT_EQ(r.config.lidar.max_slam_planes, 8);
  EXPECT_DOUBLE_EQ(r.config.lidar.point_noise_m, 0.03);
  EXPECT_DOUBLE_EQ(r.config.camera.calibration.R_StoI(0, 2), 1.0);
  EXPECT_DOUBLE_EQ(r.config.camera.calibration.R_StoI(1, 0), -1.0);
}

TEST(Config, ShippedRealPlatformFileParses) {
  const ConfigResult r = parse_estimator_config(read_text(std::string(LICD_SOURCE_DIR) +
                                                          "/config/estimator/real_platform.yaml"));
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.config.camera.max_slam_points, 20);
  EXPECT_TRUE(r.config.lidar.enabled);
}

TEST(Config, EmptyTextGivesDefaults) {
  const ConfigResult r = parse_estimator_config("");
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.config.camera.max_clones, 11);
  EXPECT_TRUE(r.config.camera.calibration.estimate_time_offset);
}

TEST(Config, OnlineCalibrationSwitchesPerSensor) {
  const ConfigResult s = parse_estimator_config(
      "camera: {calibration: {estimate_extrinsics: false}, time_offset_model: feature_velocity}\n"
      "lidar: {calibration: {estimate_time_offset: false}}\n");
  ASSERT_TRUE(s.ok) << s.error;
  EXPECT_FALSE(s.config.camera.calibration.estimate_extrinsics);
  EXPECT_TRUE(s.config.camera.calibration.estimate_time_offset);
  EXPECT_TRUE(s.config.lidar.calibration.estimate_extrinsics);
  EXPECT_FALSE(s.config.lidar.calibration.estimate_time_offset);
  EXPECT_EQ(s.config.camera.time_offset_model, TimeOffsetModel::kFeatureVelocity);
}

void expect_error(const std::string& yaml, const std::string& fragment) {
  const ConfigResult r = parse_estimator_config(yaml);
  EXPECT_FALSE(r.ok) << yaml;
  EXPECT_NE(r.error.find(fragment), std::string::npos) << "error was: " << r.error;
}

TEST(Config, BadInputsAreErrorsNamingTheKey) {
  expect_error("imu: {gyro_noise_densty: 1e-4}", "imu.gyro_noise_densty: unknown key");
  expect_error("foo: 1", "foo: unknown key");
  expect_error("imu: {gyro_noise_density: fast}", "imu.gyro_noise_density: expected number in [1e-09, 1], got \"fast\"");
  expect_error("imu: {gyro_noise_density: -1}", "imu.gyro_noise_density: expected number in [1e-09, 1], got \"-1\"");
  expect_error("camera: {max_clones: 1}", "camera.max_clones: expected integer in 2..100, got \"1\"");
  expect_error("camera: {max_clones: 5.5}", "camera.max_clones: expected integer");
  expect_error("camera: {enabled: maybe}", "camera.enabled: expected true or false");
  expect_error("camera: {calibration: {p_IinC: [1, 2]}}", "camera.calibration.p_IinC: expected a list of 3 numbers");
  expect_error("camera: {calibration: {R_CtoI: [1, 0, 0, 0, 2, 0, 0, 0, 1]}}",
               "camera.calibration.R_CtoI: not a rotation");
  expect_error("camera: {time_offset_model: guess}", "camera.time_offset_model: expected one of");
  expect_error("camera: 3", "camera: expected a mapping");
  expect_error("imu: {gyro_noise_density: .nan}", "imu.gyro_noise_density");
  expect_error("init: {still_accel_std: 0.5, motion_accel_std: 0.1}", "init.motion_accel_std: must exceed");
  expect_error("imu: [1, 2", "YAML syntax error");
}

TEST(Config, EveryProblemOfADocumentIsReportedAtOnce) {
  const ConfigResult r = parse_estimator_config("foo: 1\nimu: {gyro_noise_density: -1}\ncamera: {max_clones: 1}\n");
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.error.find("foo: unknown key"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("imu.gyro_noise_density"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("camera.max_clones"), std::string::npos) << r.error;
}

TEST(Config, AbsentKeysKeepTheirDefaults) {
  const ConfigResult defaults = parse_estimator_config("");
  const ConfigResult partial = parse_estimator_config("camera: {max_clones: 7}");
  ASSERT_TRUE(defaults.ok && partial.ok) << partial.error;
  EXPECT_EQ(partial.config.camera.max_clones, 7);
  EXPECT_EQ(partial.config.camera.max_slam_points, defaults.config.camera.max_slam_points);
  EXPECT_EQ(partial.config.imu.gyro_noise_density, defaults.config.imu.gyro_noise_density);
  EXPECT_TRUE(partial.config.camera.calibration.R_StoI.isApprox(defaults.config.camera.calibration.R_StoI));
}

TEST(Config, EveryKeyHasAUnitAndADescription) {
  const auto keys = estimator_config_keys();
  EXPECT_GT(keys.size(), 40u);
  for (const ConfigKey& k : keys) {
    EXPECT_FALSE(k.unit.empty()) << k.key;
    EXPECT_FALSE(k.description.empty()) << k.key;
  }
}

}  // namespace
}  // namespace licd::estimator
