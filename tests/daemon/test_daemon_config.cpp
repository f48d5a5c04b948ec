#include <gtest/gtest.h>

#include <fstream>

#include "licd/daemon/daemon_config.hpp"

namespace licd::daemon {
namespace {

// The messages of the ConfigError that parsing yaml_text raises (empty if it parses).
std::vector<std::string> errors_of(const std::string& yaml_text) {
  try {
    parse_daemon_config(YAML::Load(yaml_text));
  } catch (const config::ConfigError& e) {
    std::vector<std::string> out;
    for (const auto& issue : e.issues()) out.push_back(issue.text());
    return out;
  }
  return {};
}

bool has_prefix(const std::vector<std::string>& errors, const std::string& text) {
  for (const auto& e : errors)
    if (e.rfind(text, 0) == 0) return true;
  return false;
}

bool contains(const std::vector<std::string>& errors, const std::string& text) {
  for (const auto& e : errors)
    if (e == text) return true;
  return false;
}

// An error at `path` whose message mentions `text`.
bool has_error(const std::vector<std::string>& errors, const std::string& path, const std::string& text) {
  for (const auto& e : errors)
    if (e.rfind(path + ": ", 0) == 0 && e.find(text) != std::string::npos) return true;
  return false;
}

std::string dump(const std::vector<std::string>& errors) {
  std::string out;
  for (const auto& e : errors) out += e + "\n";
  return out;
}

TEST(DaemonConfig, ShippedExampleIsValidAndMeansWhatItSays) {
  const DaemonConfig c = load_daemon_config(std::string(LICD_SOURCE_DIR) + "/config/licd.yaml");
  EXPECT_TRUE(c.imu.enabled);
  EXPECT_EQ(c.imu.device, "/dev/xsens");
  EXPECT_EQ(c.lidar.data_port, 2368);
  EXPECT_EQ(c.lidar.queue.policy, DropPolicy::kDropOldest);
  ASSERT_EQ(c.udp.size(), 2u);
  EXPECT_EQ(c.udp[1].host, "239.255.76.67");
  EXPECT_EQ(c.udp[1].format, PoseFormat::kJson);
  ASSERT_EQ(c.mavlink.size(), 1u);
  EXPECT_EQ(c.mavlink[0].component_id, 197);
  EXPECT_TRUE(c.can.empty());
  EXPECT_DOUBLE_EQ(c.sensor_timeout_s, 0.5);
}

TEST(DaemonConfig, EmptyFileGivesDefaults) {
  const DaemonConfig c = parse_daemon_config(YAML::Load(""));
  EXPECT_EQ(c.imu.baud, 921600);
  EXPECT_TRUE(c.udp.empty());
  EXPECT_TRUE(c.lidar_extrinsic.q_ItoX.isApprox(Eigen::Quaterniond::Identity()));
}

// One rig configuration: every `extrinsics:` / `noise:` value is the estimator's.
TEST(DaemonConfig, RigSectionsReachTheEstimatorConfig) {
  const DaemonConfig c = parse_daemon_config(YAML::Load(R"(
extrinsics:
  lidar: {q_ItoL_wxyz: [0.7071068, 0, 0, 0.7071068], p_IinL: [0.1, -0.2, 0.3], dt_LtoI: -0.004}
  camera: {q_ItoC_wxyz: [0.5, 0.5, -0.5, 0.5], p_IinC: [0.01, 0.02, 0.03], dt_CtoI: 0.007}
noise:
  imu: {sigma_a: 0.011, sigma_g: 0.0012, sigma_ba: 0.0013, sigma_bg: 0.000014}
  lidar: {sigma_point: 0.05}
  camera: {sigma_pixel: 1.7}
)"));
  const auto& e = c.estimator_config;
  const Eigen::Matrix3d R_ItoL = Eigen::Quaterniond(0.7071068, 0, 0, 0.7071068).normalized().toRotationMatrix();
  EXPECT_TRUE(e.lidar.calibration.R_StoI.isApprox(R_ItoL.transpose(), 1e-9));
  EXPECT_TRUE(e.lidar.calibration.p_IinS.isApprox(Eigen::Vector3d(0.1, -0.2, 0.3)));
  EXPECT_DOUBLE_EQ(e.lidar.calibration.dt_StoI, -0.004);
  Eigen::Matrix3d R_CtoI_nominal;
  R_CtoI_nominal << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  EXPECT_TRUE(e.camera.calibration.R_StoI.isApprox(R_CtoI_nominal, 1e-9));
  EXPECT_TRUE(e.camera.calibration.p_IinS.isApprox(Eigen::Vector3d(0.01, 0.02, 0.03)));
  EXPECT_DOUBLE_EQ(e.camera.calibration.dt_StoI, 0.007);
  EXPECT_DOUBLE_EQ(e.imu.accel_noise_density, 0.011);
  EXPECT_DOUBLE_EQ(e.imu.gyro_noise_density, 0.0012);
  EXPECT_DOUBLE_EQ(e.imu.accel_random_walk, 0.0013);
  EXPECT_DOUBLE_EQ(e.imu.gyro_random_walk, 0.000014);
  EXPECT_DOUBLE_EQ(e.lidar.point_noise_m, 0.05);
  EXPECT_DOUBLE_EQ(e.camera.pixel_noise_px, 1.7);
  EXPECT_DOUBLE_EQ(c.noise.sigma_pixel, 1.7);  // the daemon's view is the estimator's
}

TEST(DaemonConfig, AbsentRigKeysKeepTheEstimatorsValues) {
  const DaemonConfig c = parse_daemon_config(YAML::Load(R"(
estimator: {lidar: {point_noise_m: 0.02, calibration: {p_IinL: [1, 2, 3]}}}
)"));
  EXPECT_DOUBLE_EQ(c.estimator_config.lidar.point_noise_m, 0.02);
  EXPECT_DOUBLE_EQ(c.noise.sigma_lidar_point, 0.02);
  EXPECT_TRUE(c.lidar_extrinsic.p_IinX.isApprox(Eigen::Vector3d(1, 2, 3)));
}

TEST(DaemonConfig, SameQuantityInBothPlacesIsAnError) {
  const auto errors = errors_of(R"(
extrinsics: {lidar: {p_IinL: [0, 0, 0.1]}}
noise: {camera: {sigma_pixel: 2}}
estimator: {lidar: {calibration: {p_IinL: [1, 2, 3]}}, camera: {pixel_noise_px: 1.5}}
)");
  EXPECT_TRUE(has_error(errors, "extrinsics.lidar.p_IinL", "estimator.lidar.calibration.p_IinL")) << dump(errors);
  EXPECT_TRUE(has_error(errors, "noise.camera.sigma_pixel", "estimator.camera.pixel_noise_px")) << dump(errors);
  EXPECT_EQ(errors.size(), 2u) << dump(errors);
}

TEST(DaemonConfig, HealthAndOutputFrameSections) {
  const DaemonConfig c = parse_daemon_config(YAML::Load(R"(
health: {imu_only_timeout_s: 0.3, max_speed_mps: 20}
output_frame: {q_ItoB_wxyz: [0, 0, 0, 1], p_IinB: [-0.4, 0, 0.1]}
)"));
  EXPECT_DOUBLE_EQ(c.health.imu_only_timeout_s, 0.3);
  EXPECT_DOUBLE_EQ(c.health.max_speed_mps, 20);
  EXPECT_NEAR(std::abs(c.output_frame.q_ItoB.z()), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(c.output_frame.p_IinB.x(), -0.4);
  EXPECT_TRUE(has_error(errors_of("health: {max_position_sigma_m: 5, lost_position_sigma_m: 2}"),
                        "health.lost_position_sigma_m", "at least"));
}

TEST(DaemonConfig, ReadsValuesGiven) {
  const DaemonConfig c = parse_daemon_config(YAML::Load(R"(
sensors: {camera: {enabled: yes, fps: 30}, lidar: {source_address: 192.168.1.201}}
extrinsics: {lidar: {q_ItoL_wxyz: [0.7071068, 0, 0, 0.7071068], p_IinL: [0.1, -0.2, 0.3], dt_LtoI: -0.004}}
outputs: {can: [{interface: can0, fd: true, cycle_ms: 10}]}
realtime: {estimator: {priority: 40, cpus: [1]}, poses: {priority: 60}}
status: {contribution_window_s: 0.25}
estimator: {camera: {pixel_noise_px: 2.5}, filter: {use_fej: false}}
)"));
  EXPECT_TRUE(c.camera.enabled);
  EXPECT_DOUBLE_EQ(c.camera.fps, 30);
  EXPECT_EQ(c.lidar.source_address, "192.168.1.201");
  EXPECT_NEAR(c.lidar_extrinsic.q_ItoX.z(), std::sqrt(0.5), 1e-6);
  EXPECT_DOUBLE_EQ(c.lidar_extrinsic.p_IinX.y(), -0.2);
  EXPECT_DOUBLE_EQ(c.lidar_extrinsic.dt_XtoI, -0.004);
  ASSERT_EQ(c.can.size(), 1u);
  EXPECT_TRUE(c.can[0].fd);
  EXPECT_EQ(c.can[0].cycle_ms, 10);
  EXPECT_EQ(c.realtime.estimator.priority, 40);
  EXPECT_EQ(c.realtime.estimator.cpus, std::vector<int>{1});
  EXPECT_EQ(c.realtime.poses.priority, 60);
  EXPECT_TRUE(c.realtime.poses.cpus.empty());
  EXPECT_EQ(c.realtime.imu.priority, 0);
  EXPECT_DOUBLE_EQ(c.contribution_window_s, 0.25);
  EXPECT_DOUBLE_EQ(c.estimator_config.camera.pixel_noise_px, 2.5);  // read by the estimator's validator
  EXPECT_FALSE(c.estimator_config.use_fej);
  EXPECT_DOUBLE_EQ(c.estimator["camera"]["pixel_noise_px"].as<double>(), 2.5);
}

TEST(DaemonConfig, WrongTypeNamesTheFullPath) {
  const auto errors = errors_of(R"(
outputs:
  udp:
    - {host: a, port: 5600}
    - {host: b, port: abc}
)");
  EXPECT_TRUE(contains(errors, "outputs.udp[1].port: expected integer in 1..65535, got \"abc\"")) << dump(errors);
  EXPECT_EQ(errors.size(), 1u) << dump(errors);
}

TEST(DaemonConfig, OutOfRangeValuesAreErrors) {
  const auto errors = errors_of(R"(
sensors: {imu: {rate_hz: 0}, lidar: {data_port: 70000}}
outputs: {mavlink: [{host: x, port: 14580, system_id: 256}], can: [{interface: can0, cycle_ms: 5000}]}
noise: {imu: {sigma_a: -1}}
realtime: {imu: {priority: 120}}
)");
  EXPECT_TRUE(contains(errors, "sensors.imu.rate_hz: expected number in [1, 2000], got \"0\"")) << dump(errors);
  EXPECT_TRUE(contains(errors, "sensors.lidar.data_port: expected integer in 1..65535, got \"70000\""));
  EXPECT_TRUE(contains(errors, "outputs.mavlink[0].system_id: expected integer in 0..255, got \"256\""));
  EXPECT_TRUE(contains(errors, "outputs.can[0].cycle_ms: expected integer in 1..1000, got \"5000\""));
  EXPECT_TRUE(contains(errors, "noise.imu.sigma_a: expected number in [1e-09, 10], got \"-1\""));
  EXPECT_TRUE(contains(errors, "realtime.imu.priority: expected integer in 0..99, got \"120\""));
  EXPECT_EQ(errors.size(), 6u) << dump(errors);
}

TEST(DaemonConfig, MavlinkLinksUdpPeerDiscoveryAndSerial) {
  const DaemonConfig c = parse_daemon_config(YAML::Load(R"(
outputs:
  mavlink:
    - {host: 127.0.0.1, port: 14580}
    - {bind_port: 14540, messages: both, rate_hz: 30}
    - {transport: serial, device: /dev/ttyTHS1, baud: 921600, flow_control: true, system_id: 1}
)"));
  ASSERT_EQ(c.mavlink.size(), 3u);
  EXPECT_EQ(c.mavlink[0].transport, MavlinkTransport::kUdp);
  EXPECT_EQ(c.mavlink[0].port, 14580);
  EXPECT_EQ(c.mavlink[0].bind_port, 0);
  EXPECT_EQ(c.mavlink[0].system_id, 0);  // follow the autopilot
  EXPECT_TRUE(c.mavlink[1].host.empty());
  EXPECT_EQ(c.mavlink[1].bind_port, 14540);
  EXPECT_EQ(c.mavlink[1].messages, MavlinkMessages::kBoth);
  EXPECT_EQ(c.mavlink[2].transport, MavlinkTransport::kSerial);
  EXPECT_EQ(c.mavlink[2].device, "/dev/ttyTHS1");
  EXPECT_TRUE(c.mavlink[2].flow_control);
  EXPECT_EQ(c.mavlink[2].system_id, 1);

  const auto errors = errors_of(R"(
outputs:
  mavlink:
    - {host: 127.0.0.1}
    - {}
    - {transport: serial, baud: 12345}
    - {transport: udp, bind_port: 14540, device: /dev/ttyS0}
    - {bind_port: 14540, signing_key_file: /k, signing_credential: k}
)");
  EXPECT_TRUE(has_prefix(errors, "outputs.mavlink[0].port: required with host")) << dump(errors);
  EXPECT_TRUE(has_prefix(errors, "outputs.mavlink[1].bind_port: required without host")) << dump(errors);
  EXPECT_TRUE(has_prefix(errors, "outputs.mavlink[2].device")) << dump(errors);
  EXPECT_TRUE(has_prefix(errors, "outputs.mavlink[2].baud: not a standard serial rate: 12345")) << dump(errors);
  EXPECT_TRUE(has_prefix(errors, "outputs.mavlink[3].device")) << dump(errors);  // unknown for UDP
  EXPECT_TRUE(has_prefix(errors, "outputs.mavlink[4].signing_credential: give signing_key_file or")) << dump(errors);
}

TEST(DaemonConfig, MavlinkSerialOnTheCommandLine) {
  DaemonConfig c;
  add_command_line_outputs(c, {}, {"127.0.0.1:14580"}, {}, {"/dev/ttyACM0", "/dev/ttyS1:57600"});
  ASSERT_EQ(c.mavlink.size(), 3u);
  EXPECT_EQ(c.mavlink[0].transport, MavlinkTransport::kUdp);
  EXPECT_EQ(c.mavlink[1].device, "/dev/ttyACM0");
  EXPECT_EQ(c.mavlink[1].baud, 921600);
  EXPECT_EQ(c.mavlink[2].device, "/dev/ttyS1");
  EXPECT_EQ(c.mavlink[2].baud, 57600);
  EXPECT_THROW(add_command_line_outputs(c, {}, {}, {}, {"/dev/ttyS1:1234"}), config::ConfigError);
}

TEST(DaemonConfig, UnknownKeysAreErrorsAtEveryLevel) {
  const auto errors = errors_of(R"(
sensor: {}
sensors: {imu: {baudrate: 115200}}
outputs: {udp: [{host: a, port: 1, fromat: json}]}
)");
  EXPECT_TRUE(contains(errors, "sensor: unknown key")) << dump(errors);
  EXPECT_TRUE(contains(errors, "sensors.imu.baudrate: unknown key"));
  EXPECT_TRUE(contains(errors, "outputs.udp[0].fromat: unknown key"));
  EXPECT_EQ(errors.size(), 3u) << dump(errors);
}

TEST(DaemonConfig, StructuralAndSemanticErrors) {
  const auto errors = errors_of(R"(
sensors: {imu: [1, 2], lidar: {source_address: velodyne.local}}
extrinsics: {lidar: {q_ItoL_wxyz: [0.5, 0, 0, 0], p_IinL: [0, 0]}, camera: {p_IinC: [0, x, 0]}}
outputs: {udp: [{port: 5600, format: xml}], mavlink: {host: a}}
realtime: {lock_memory: maybe}
)");
  EXPECT_TRUE(contains(errors, "sensors.imu: expected a mapping, got a sequence")) << dump(errors);
  EXPECT_TRUE(contains(errors, "sensors.lidar.source_address: expected an IPv4 or IPv6 address, got \"velodyne.local\""));
  EXPECT_TRUE(contains(errors, "extrinsics.lidar.q_ItoL_wxyz: expected a unit quaternion (norm 1 +- 1e-3), got norm 0.5"));
  EXPECT_TRUE(contains(errors, "extrinsics.lidar.p_IinL: expected a list of 3 numbers, got a sequence"));
  EXPECT_TRUE(contains(errors, "extrinsics.camera.p_IinC[1]: expected number in [-10, 10], got \"x\""));
  EXPECT_TRUE(contains(errors, "outputs.udp[0].host: required key missing"));
  EXPECT_TRUE(contains(errors, "outputs.udp[0].format: expected one of binary, json, got \"xml\""));
  EXPECT_TRUE(contains(errors, "outputs.mavlink: expected a list, got a mapping"));
  EXPECT_TRUE(contains(errors, "realtime.lock_memory: expected true or false, got \"maybe\""));
  EXPECT_EQ(errors.size(), 9u) << dump(errors);
}

TEST(DaemonConfig, EstimatorOptionsGoThroughTheEstimatorsValidator) {
  const auto errors = errors_of("estimator: {camera: {pixel_noise_px: -1}}\n");
  ASSERT_EQ(errors.size(), 1u) << dump(errors);
  EXPECT_EQ(errors[0].rfind("estimator: ", 0), 0u) << errors[0];
  EXPECT_NE(errors[0].find("camera.pixel_noise_px"), std::string::npos) << errors[0];
  const auto unknown = errors_of("estimator: {kamera: {}}\n");
  ASSERT_EQ(unknown.size(), 1u);
  EXPECT_NE(unknown[0].find("kamera"), std::string::npos) << unknown[0];
}

TEST(DaemonConfig, ShippedEstimatorFilesAreValidEstimatorSections) {
  for (const char* name : {"simulation.yaml", "real_platform.yaml"}) {
    const YAML::Node estimator = YAML::LoadFile(std::string(LICD_SOURCE_DIR) + "/config/estimator/" + name);
    YAML::Node root;
    root["estimator"] = estimator;
    EXPECT_NO_THROW(parse_daemon_config(root)) << name;
  }
}

TEST(DaemonConfig, FileErrorsAreConfigErrors) {
  EXPECT_THROW(load_daemon_config("/nonexistent/licd.yaml"), config::ConfigError);
  const std::string path = testing::TempDir() + "/licd_bad.yaml";
  std::ofstream(path) << "sensors: {imu: [unclosed\n";
  try {
    load_daemon_config(path);
    FAIL() << "expected a syntax error";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("YAML syntax error"), std::string::npos) << e.what();
  }
}

TEST(DaemonConfig, ErrorMessageListsEveryIssue) {
  try {
    parse_daemon_config(YAML::Load("a: 1\nb: 2\n"));
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_STREQ(e.what(), "invalid configuration:\n  a: unknown key\n  b: unknown key");
  }
}

TEST(HostPort, ParsesCommandLineEndpoints) {
  const auto a = parse_host_port("10.0.0.2:14550");
  ASSERT_TRUE(a);
  EXPECT_EQ(a->host, "10.0.0.2");
  EXPECT_EQ(a->port, 14550);
  const auto b = parse_host_port("[::1]:5600");
  ASSERT_TRUE(b);
  EXPECT_EQ(b->host, "::1");
  for (const char* bad : {"host", "host:", ":80", "h:0", "h:65536", "h:12x", "::1:80", "[::1:80"}) {
    EXPECT_FALSE(parse_host_port(bad)) << bad;
  }
}

}  // namespace
}  // namespace licd::daemon
