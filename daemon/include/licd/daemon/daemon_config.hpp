#pragma once
// The daemon's configuration (one YAML file, config/licd.yaml documents every key) and its
// validation. Errors name the full key path; all errors of a file are reported at once.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <yaml-cpp/yaml.h>

#include "licd/core/estimator/config.hpp"
#include "licd/core/config/map_reader.hpp"
#include "licd/daemon/body_frame.hpp"
#include "licd/daemon/health.hpp"

namespace licd::daemon {

enum class DropPolicy { kDropNewest, kDropOldest };

struct QueueConfig {
  std::size_t capacity = 1024;
  DropPolicy policy = DropPolicy::kDropNewest;
};

struct ImuConfig {
  bool enabled = true;
  std::string device = "/dev/xsens";
  int baud = 921600;
  double rate_hz = 400;
  QueueConfig queue{4096, DropPolicy::kDropNewest};
};

struct LidarConfig {
  bool enabled = true;
  std::string bind_address = "0.0.0.0";
  std::uint16_t data_port = 2368;
  std::uint16_t position_port = 8308;
  std::string source_address;  // accept packets only from this address when set
  QueueConfig queue{16, DropPolicy::kDropOldest};
};

struct CameraConfig {
  bool enabled = false;
  std::string device = "/dev/video0";
  int width = 752;
  int height = 480;
  double fps = 20;
  std::string calibration;     // Kalibr camchain with the intrinsics (required live)
  std::string name = "cam0";   // the camera's entry in it
  QueueConfig queue{8, DropPolicy::kDropOldest};
};

// Rigid transform from the IMU frame I to a sensor frame X: p_inX = R_ItoX p_inI + p_IinX.
struct Extrinsic {
  Eigen::Quaterniond q_ItoX = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p_IinX = Eigen::Vector3d::Zero();
  double dt_XtoI = 0;  // t_imu = t_sensor + dt_XtoI
};

struct NoiseConfig {
  double sigma_a = 2.0e-3;    // accelerometer white noise, m/s^2/sqrt(Hz)
  double sigma_g = 1.6e-4;    // gyroscope white noise, rad/s/sqrt(Hz)
  double sigma_ba = 3.0e-3;   // accelerometer bias random walk, m/s^3/sqrt(Hz)
  double sigma_bg = 2.0e-5;   // gyroscope bias random walk, rad/s^2/sqrt(Hz)
  double sigma_lidar_point = 0.03;  // m
  double sigma_pixel = 1.0;         // px
};

enum class PoseFormat { kBinary, kJson };

struct UdpOutputConfig {
  std::string host;
  std::uint16_t port = 0;
  PoseFormat format = PoseFormat::kBinary;
  int multicast_ttl = 1;
  std::string multicast_interface;
  // HMAC-SHA256 trailer on every datagram (binary only; docs/pose-protocol.md): a 0600 key
  // file or credential:NAME ($CREDENTIALS_DIRECTORY/NAME). Empty: unauthenticated.
  std::string auth_key;
};

// A MAVLink companion link (docs/autopilots.md): ODOMETRY (and optionally the VISION_*
// estimates) out; HEARTBEAT at 1 Hz; TIMESYNC answered and run; HEARTBEAT / TIMESYNC /
// STATUSTEXT read from the same socket or port.
enum class MavlinkTransport { kUdp, kSerial };
enum class MavlinkMessages { kOdometry, kVisionEstimates, kBoth };

struct MavlinkOutputConfig {
  MavlinkTransport transport = MavlinkTransport::kUdp;
  // UDP: a fixed peer (host + port), or discovery (host empty): bind bind_port and send to
  // whoever sends an autopilot HEARTBEAT. Datagrams are received on the socket they are sent from.
  std::string host;
  std::uint16_t port = 0;
  std::string bind_address = "0.0.0.0";
  std::uint16_t bind_port = 0;  // 0: any (only with a fixed peer)
  // Serial (e.g. the autopilot's TELEM2).
  std::string device;
  int baud = 921600;
  bool flow_control = false;  // RTS/CTS
  std::uint8_t system_id = 0;  // 0: the autopilot's (1 until one is heard)
  std::uint8_t component_id = 197;  // MAV_COMP_ID_VISUAL_INERTIAL_ODOMETRY
  double rate_hz = 50;
  MavlinkMessages messages = MavlinkMessages::kOdometry;
  // MAVLink 2 signing: a key file (32 bytes or 64 hex digits, mode 0600) or a systemd
  // credential's name (LoadCredential=, read from $CREDENTIALS_DIRECTORY). Both empty: unsigned.
  std::string signing_key_file;
  std::string signing_credential;
  std::uint8_t signing_link_id = 0;
};

struct CanOutputConfig {
  std::string interface;
  bool fd = false;
  int cycle_ms = 20;
};

struct ThreadRealtime {
  int priority = 0;        // SCHED_FIFO 1..99; 0 = normal scheduling
  std::vector<int> cpus;   // affinity; empty = any
};

struct RealtimeConfig {
  bool lock_memory = false;  // mlockall(MCL_CURRENT | MCL_FUTURE)
  // imu: the IMU driver (the replay thread in a replay); camera: driver and tracker; poses:
  // the IMU-rate pose thread, which also sends the UDP / MAVLink datagrams; outputs: CAN.
  ThreadRealtime imu, lidar, camera, estimator, poses, outputs;
};

struct DaemonConfig {
  ImuConfig imu;
  LidarConfig lidar;
  CameraConfig camera;
  // The rig as the estimator uses it (estimator_config's calibration priors and noise): the
  // `extrinsics:` / `noise:` keys written, else the `estimator:` values or defaults.
  YAML::Node rig{YAML::NodeType::Map};  // the `extrinsics:` / `noise:` sections as written
  Extrinsic lidar_extrinsic;   // I -> L
  Extrinsic camera_extrinsic;  // I -> C
  NoiseConfig noise;
  YAML::Node estimator;  // the `estimator:` sub-tree as written
  estimator::EstimatorConfig estimator_config;  // ... as the estimator's own validator read it
  std::vector<UdpOutputConfig> udp;
  std::vector<MavlinkOutputConfig> mavlink;
  std::vector<CanOutputConfig> can;
  RealtimeConfig realtime;
  std::string status_socket = "/run/licd/status.sock";
  double sensor_timeout_s = 0.5;  // a silent sensor is reported lost after this long
  double contribution_window_s = 1.0;  // records' sensor bits: updates this recent contributed
  HealthLimits health;  // `health:` monitors and state machine (docs/health.md)
  BodyFrame output_frame;  // `output_frame:` T_ItoB: the frame every output reports

};

// Throws config::ConfigError listing every problem.
DaemonConfig parse_daemon_config(const YAML::Node& root);
// Applies the `extrinsics:` / `noise:` sections again, onto an estimator_config that was
// replaced after parsing (a replay source's calibration as the estimator's defaults): the
// operator's rig values still win. Throws config::ConfigError (as parsing would have).
void reapply_rig_sections(DaemonConfig& c);
// Reads a YAML file; unreadable files, directories, files larger than config::kMaxConfigBytes
// (refused unparsed) and syntax errors are ConfigError (path = file name).
YAML::Node load_yaml_file(const std::string& file);
// load_yaml_file + parse_daemon_config.
DaemonConfig load_daemon_config(const std::string& file);
// Loads a daemon configuration (config/licd.yaml) or an estimator-only one (the keys of
// config/estimator/*.yaml, as lic-sim writes next to a recording): a file without any of the
// daemon's top-level sections is taken as the `estimator:` section of a default daemon config,
// whose sensor switches are then the file's camera.enabled / lidar.enabled. licd and
// lic-replay read their --config with it. Throws config::ConfigError naming the key.
DaemonConfig load_licd_config(const std::string& file);

// "HOST:PORT" or "[v6addr]:PORT" as given on the command line; nullopt if malformed.
struct HostPort {
  std::string host;
  std::uint16_t port = 0;
};
std::optional<HostPort> parse_host_port(const std::string& text);

// Outputs named on the command line (--udp-out HOST:PORT, --mavlink-out HOST:PORT,
// --mavlink-serial DEVICE[:BAUD], --can-out IFACE; each repeatable), appended to the configured
// ones with default settings.
// Throws config::ConfigError naming the option and value when one is malformed.
void add_command_line_outputs(DaemonConfig& config, const std::vector<std::string>& udp_out,
                              const std::vector<std::string>& mavlink_out,
                              const std::vector<std::string>& can_out,
                              const std::vector<std::string>& mavlink_serial = {});

}  // namespace licd::daemon
