#include "licd/daemon/daemon_config.hpp"

#include <arpa/inet.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string_view>

namespace licd::daemon {
namespace {
using config::MapReader;

constexpr std::int64_t kMaxPort = 65535;

bool is_ip_address(const std::string& text) {
  unsigned char buffer[16];
  return inet_pton(AF_INET, text.c_str(), buffer) == 1 || inet_pton(AF_INET6, text.c_str(), buffer) == 1;
}

std::string address(MapReader& m, const std::string& key, const std::string& fallback) {
  const bool present = m.has(key);
  const std::string v = m.string(key, fallback);
  if (present && !v.empty() && !is_ip_address(v)) {
    m.error(key, "expected an IPv4 or IPv6 address, got \"" + v + "\"");
  }
  return v;
}

std::uint16_t port(MapReader& m, const std::string& key, std::optional<std::int64_t> fallback) {
  return static_cast<std::uint16_t>(m.integer(key, 1, kMaxPort, fallback));
}

QueueConfig read_queue(MapReader m, const QueueConfig& defaults) {
  QueueConfig q;
  q.capacity = static_cast<std::size_t>(m.integer("capacity", 2, 1 << 20, static_cast<std::int64_t>(defaults.capacity)));
  const std::string policy = m.choice("drop", {"newest", "oldest"},
                                      defaults.policy == DropPolicy::kDropNewest ? "newest" : "oldest");
  q.policy = policy == "oldest" ? DropPolicy::kDropOldest : DropPolicy::kDropNewest;
  return q;
}

void read_sensors(MapReader m, DaemonConfig& c) {
  {
    MapReader imu = m.child("imu");
    c.imu.enabled = imu.boolean("enabled", c.imu.enabled);
    c.imu.device = imu.string("device", c.imu.device);
    c.imu.baud = static_cast<int>(imu.integer("baud", 9600, 4'000'000, c.imu.baud));
    c.imu.rate_hz = imu.number("rate_hz", 1, 2000, c.imu.rate_hz);
    c.imu.queue = read_queue(imu.child("queue"), c.imu.queue);
  }
  {
    MapReader lidar = m.child("lidar");
    c.lidar.enabled = lidar.boolean("enabled", c.lidar.enabled);
    c.lidar.bind_address = address(lidar, "bind_address", c.lidar.bind_address);
    c.lidar.data_port = port(lidar, "data_port", c.lidar.data_port);
    c.lidar.position_port = port(lidar, "position_port", c.lidar.position_port);
    c.lidar.source_address = address(lidar, "source_address", c.lidar.source_address);
    // One socket per port: with both streams on one port the position packets would be taken
    // for data packets (and SO_REUSEADDR would let a second socket share it silently).
    if (c.lidar.data_port == c.lidar.position_port) {
      lidar.error("position_port", "equal to data_port (" + std::to_string(c.lidar.data_port) +
                                       "): the data and position streams need ports of their own");
    }
    c.lidar.queue = read_queue(lidar.child("queue"), c.lidar.queue);
  }
  MapReader camera = m.child("camera");
  c.camera.enabled = camera.boolean("enabled", c.camera.enabled);
  c.camera.device = camera.string("device", c.camera.device);
  c.camera.width = static_cast<int>(camera.integer("width", 16, 8192, c.camera.width));
  c.camera.height = static_cast<int>(camera.integer("height", 16, 8192, c.camera.height));
  c.camera.fps = camera.number("fps", 1, 500, c.camera.fps);
  c.camera.calibration = camera.string("calibration", c.camera.calibration);
  c.camera.name = camera.string("name", c.camera.name);
  c.camera.queue = read_queue(camera.child("queue"), c.camera.queue);
}

// True when the `estimator:` sub-tree writes the dotted key itself. (Recursive: assigning a
// YAML::Node would overwrite the tree, not rebind the handle.)
bool node_sets(const YAML::Node& node, const std::string& dotted) {
  if (!node.IsDefined() || !node.IsMap()) return false;
  const std::size_t dot = dotted.find('.');
  if (dot == std::string::npos) return static_cast<bool>(node[dotted]);
  const YAML::Node child = node[dotted.substr(0, dot)];
  return node_sets(child, dotted.substr(dot + 1));
}

bool estimator_sets(const YAML::Node& estimator, const std::string& dotted) {
  return estimator.IsDefined() && node_sets(estimator, dotted);
}

// One rig configuration: a value written in `extrinsics:` / `noise:` replaces the estimator's
// (its `estimator:` key or default); writing the same quantity in both places is an error, so
// that no section is read and then ignored. Absent keys keep the estimator's value.
class RigReader {
 public:
  explicit RigReader(const YAML::Node& estimator) : estimator_(estimator) {}

  // `key` in `m` overrides estimator key `estimator_key` (held in `value`). Returns whether it did.
  bool number(MapReader& m, const std::string& key, double lo, double hi, const std::string& estimator_key,
              double& value) {
    if (!m.has(key)) return false;
    const double read = m.number(key, lo, hi, value);
    if (conflict(m, key, estimator_key)) return false;
    value = read;
    return true;
  }
  template <std::size_t N>
  bool numbers(MapReader& m, const std::string& key, double lo, double hi, const std::string& estimator_key,
               std::array<double, N>& value) {
    if (!m.has(key)) return false;
    const std::array<double, N> read = m.numbers<N>(key, lo, hi, value);
    if (conflict(m, key, estimator_key)) return false;
    value = read;
    return true;
  }

 private:
  bool conflict(MapReader& m, const std::string& key, const std::string& estimator_key) {
    if (!estimator_sets(estimator_, estimator_key)) return false;
    m.error(key, "also set as estimator." + estimator_key + "; write the rig's value in one place");
    return true;
  }
  const YAML::Node& estimator_;
};

// extrinsics.<sensor> -> estimator <sensor>.calibration (R_XtoI, p_IinX, dt_XtoI).
void read_extrinsic(MapReader m, RigReader& rig, const std::string& x, const std::string& sensor,
                    estimator::CalibrationConfig& calib) {
  const std::string prefix = sensor + ".calibration.";
  const Eigen::Quaterniond q_ItoX(calib.R_StoI.transpose());
  std::array<double, 4> q{q_ItoX.w(), q_ItoX.x(), q_ItoX.y(), q_ItoX.z()};
  const std::string q_key = "q_Ito" + x + "_wxyz";
  if (rig.numbers<4>(m, q_key, -1.0, 1.0, prefix + "R_" + x + "toI", q)) {
    const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
    if (std::abs(quat.norm() - 1.0) > 1e-3) {
      m.error(q_key, "expected a unit quaternion (norm 1 +- 1e-3), got norm " + config::format_number(quat.norm()));
    } else {
      calib.R_StoI = quat.normalized().toRotationMatrix().transpose();
    }
  }
  std::array<double, 3> p{calib.p_IinS.x(), calib.p_IinS.y(), calib.p_IinS.z()};
  if (rig.numbers<3>(m, "p_Iin" + x, -10.0, 10.0, prefix + "p_Iin" + x, p)) calib.p_IinS = Eigen::Vector3d(p[0], p[1], p[2]);
  rig.number(m, "dt_" + x + "toI", -1.0, 1.0, prefix + "dt_" + x + "toI", calib.dt_StoI);
}

void read_noise(MapReader m, RigReader& rig, estimator::EstimatorConfig& e) {
  MapReader imu = m.child("imu");
  rig.number(imu, "sigma_a", 1e-9, 10, "imu.accel_noise_density", e.imu.accel_noise_density);
  rig.number(imu, "sigma_g", 1e-9, 10, "imu.gyro_noise_density", e.imu.gyro_noise_density);
  rig.number(imu, "sigma_ba", 1e-12, 10, "imu.accel_random_walk", e.imu.accel_random_walk);
  rig.number(imu, "sigma_bg", 1e-12, 10, "imu.gyro_random_walk", e.imu.gyro_random_walk);
  MapReader lidar = m.child("lidar");
  rig.number(lidar, "sigma_point", 1e-5, 10, "lidar.point_noise_m", e.lidar.point_noise_m);
  MapReader camera = m.child("camera");
  rig.number(camera, "sigma_pixel", 1e-3, 100, "camera.pixel_noise_px", e.camera.pixel_noise_px);
}

// The DaemonConfig's rig view: what the estimator will use.
Extrinsic extrinsic_of(const estimator::CalibrationConfig& calib) {
  Extrinsic x;
  x.q_ItoX = Eigen::Quaterniond(calib.R_StoI.transpose()).normalized();
  x.p_IinX = calib.p_IinS;
  x.dt_XtoI = calib.dt_StoI;
  return x;
}

NoiseConfig noise_of(const estimator::EstimatorConfig& e) {
  NoiseConfig n;
  n.sigma_a = e.imu.accel_noise_density;
  n.sigma_g = e.imu.gyro_noise_density;
  n.sigma_ba = e.imu.accel_random_walk;
  n.sigma_bg = e.imu.gyro_random_walk;
  n.sigma_lidar_point = e.lidar.point_noise_m;
  n.sigma_pixel = e.camera.pixel_noise_px;
  return n;
}

void read_rig(MapReader& top, DaemonConfig& c) {
  RigReader rig(c.estimator);
  {
    MapReader ex = top.child("extrinsics");
    read_extrinsic(ex.child("lidar"), rig, "L", "lidar", c.estimator_config.lidar.calibration);
    read_extrinsic(ex.child("camera"), rig, "C", "camera", c.estimator_config.camera.calibration);
  }
  read_noise(top.child("noise"), rig, c.estimator_config);
  c.lidar_extrinsic = extrinsic_of(c.estimator_config.lidar.calibration);
  c.camera_extrinsic = extrinsic_of(c.estimator_config.camera.calibration);
  c.noise = noise_of(c.estimator_config);
}

bool is_serial_baud(std::int64_t baud) {
  for (std::int64_t b : {9600, 19200, 38400, 57600, 115200, 230400, 460800, 500000, 576000, 921600, 1000000,
                         1500000, 2000000, 3000000})
    if (b == baud) return true;
  return false;
}

MavlinkOutputConfig read_mavlink(MapReader& o) {
  MavlinkOutputConfig v;
  v.transport = o.choice("transport", {"udp", "serial"}, "udp") == "serial" ? MavlinkTransport::kSerial
                                                                           : MavlinkTransport::kUdp;
  if (v.transport == MavlinkTransport::kUdp) {
    v.host = o.string("host", "");
    v.port = o.has("port") ? port(o, "port", std::nullopt) : 0;
    v.bind_address = address(o, "bind_address", v.bind_address);
    v.bind_port = o.has("bind_port") ? port(o, "bind_port", std::nullopt) : 0;
    if (!v.host.empty() && v.port == 0) o.error("port", "required with host");
    if (v.host.empty() && v.port != 0) o.error("host", "required with port");
    if (v.host.empty() && v.bind_port == 0) {
      o.error("bind_port", "required without host (discovery: licd listens there for an autopilot's HEARTBEAT)");
    }
  } else {
    v.device = o.string("device", std::nullopt);
    v.baud = static_cast<int>(o.integer("baud", 1200, 4'000'000, v.baud));
    if (!is_serial_baud(v.baud)) o.error("baud", "not a standard serial rate: " + std::to_string(v.baud));
    v.flow_control = o.boolean("flow_control", v.flow_control);
  }
  v.system_id = static_cast<std::uint8_t>(o.integer("system_id", 0, 255, v.system_id));
  v.component_id = static_cast<std::uint8_t>(o.integer("component_id", 1, 255, v.component_id));
  v.rate_hz = o.number("rate_hz", 1, 1000, v.rate_hz);
  const std::string messages = o.choice("messages", {"odometry", "vision", "both"}, "odometry");
  v.messages = messages == "vision" ? MavlinkMessages::kVisionEstimates
               : messages == "both" ? MavlinkMessages::kBoth
                                    : MavlinkMessages::kOdometry;
  v.signing_key_file = o.string("signing_key_file", "");
  v.signing_credential = o.string("signing_credential", "");
  if (!v.signing_key_file.empty() && !v.signing_credential.empty()) {
    o.error("signing_credential", "give signing_key_file or signing_credential, not both");
  }
  v.signing_link_id = static_cast<std::uint8_t>(o.integer("signing_link_id", 0, 255, 0));
  return v;
}

void read_outputs(MapReader m, DaemonConfig& c) {
  m.for_each("udp", [&](MapReader& o) {
    UdpOutputConfig u;
    u.host = o.string("host", std::nullopt);
    u.port = port(o, "port", std::nullopt);
    u.format = o.choice("format", {"binary", "json"}, "binary") == "json" ? PoseFormat::kJson : PoseFormat::kBinary;
    u.multicast_ttl = static_cast<int>(o.integer("multicast_ttl", 0, 255, 1));
    u.multicast_interface = address(o, "multicast_interface", "");
    u.auth_key = o.string("auth_key", "");
    if (!u.auth_key.empty() && u.format == PoseFormat::kJson) {
      o.error("auth_key", "authentication needs format: binary (JSON lines carry no trailer)");
    }
    c.udp.push_back(u);
  });
  m.for_each("mavlink", [&](MapReader& o) { c.mavlink.push_back(read_mavlink(o)); });
  m.for_each("can", [&](MapReader& o) {
    CanOutputConfig v;
    v.interface = o.string("interface", std::nullopt);
    if (v.interface.empty() || v.interface.size() >= 16) {
      o.error("interface", "expected an interface name of 1..15 characters, got \"" + v.interface + "\"");
    }
    v.fd = o.boolean("fd", false);
    v.cycle_ms = static_cast<int>(o.integer("cycle_ms", 1, 1000, v.cycle_ms));
    c.can.push_back(v);
  });
}

ThreadRealtime read_thread(MapReader m) {
  ThreadRealtime t;
  t.priority = static_cast<int>(m.integer("priority", 0, 99, 0));
  for (std::int64_t cpu : m.integers("cpus", 0, 1023)) t.cpus.push_back(static_cast<int>(cpu));
  return t;
}

void read_realtime(MapReader m, RealtimeConfig& r) {
  r.lock_memory = m.boolean("lock_memory", false);
  r.imu = read_thread(m.child("imu"));
  r.lidar = read_thread(m.child("lidar"));
  r.camera = read_thread(m.child("camera"));
  r.estimator = read_thread(m.child("estimator"));
  r.poses = read_thread(m.child("poses"));
  r.outputs = read_thread(m.child("outputs"));
}

void read_output_frame(MapReader m, BodyFrame& b) {
  const auto q = m.numbers<4>("q_ItoB_wxyz", -1.0, 1.0, std::array<double, 4>{1, 0, 0, 0});
  const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
  if (std::abs(quat.norm() - 1.0) > 1e-3) {
    m.error("q_ItoB_wxyz", "expected a unit quaternion (norm 1 +- 1e-3), got norm " + config::format_number(quat.norm()));
  } else {
    b.q_ItoB = quat.normalized();
  }
  const auto p = m.numbers<3>("p_IinB", -100.0, 100.0, std::array<double, 3>{0, 0, 0});
  b.p_IinB = Eigen::Vector3d(p[0], p[1], p[2]);
}

void read_health(MapReader m, HealthLimits& h) {
  h.max_speed_mps = m.number("max_speed_mps", 0.1, 1000, h.max_speed_mps);
  h.max_accel_bias = m.number("max_accel_bias", 0.01, 100, h.max_accel_bias);
  h.max_gyro_bias = m.number("max_gyro_bias", 0.001, 10, h.max_gyro_bias);
  h.max_position_sigma_m = m.number("max_position_sigma_m", 0.001, 1000, h.max_position_sigma_m);
  h.lost_position_sigma_m = m.number("lost_position_sigma_m", 0.001, 10000, h.lost_position_sigma_m);
  h.rejection_window_s = m.number("rejection_window_s", 0.1, 60, h.rejection_window_s);
  h.max_rejection_rate = m.number("max_rejection_rate", 0.01, 1, h.max_rejection_rate);
  h.min_rejection_candidates = static_cast<int>(m.integer("min_rejection_candidates", 1, 100000, h.min_rejection_candidates));
  h.min_features = static_cast<int>(m.integer("min_features", 0, 10000, h.min_features));
  h.starvation_s = m.number("starvation_s", 0.05, 60, h.starvation_s);
  h.fault_hold_s = m.number("fault_hold_s", 0.05, 60, h.fault_hold_s);
  h.imu_only_timeout_s = m.number("imu_only_timeout_s", 0.05, 600, h.imu_only_timeout_s);
  h.recovery_hold_s = m.number("recovery_hold_s", 0, 600, h.recovery_hold_s);
  h.frozen_frames = static_cast<int>(m.integer("frozen_frames", 2, 1000, h.frozen_frames));
  h.dark_mean = m.number("dark_mean", 0, 255, h.dark_mean);
  if (h.lost_position_sigma_m < h.max_position_sigma_m) {
    m.error("lost_position_sigma_m", "must be at least max_position_sigma_m (" +
                                         config::format_number(h.max_position_sigma_m) + ")");
  }
}

// The estimator validates its own options (licd/core/estimator/config.hpp); its message names
// the key inside the sub-tree.
void validate_estimator(DaemonConfig& c, config::Issues& issues) {
  YAML::Emitter text;
  text << c.estimator;
  const estimator::ConfigResult result = estimator::parse_estimator_config(text.c_str());
  if (result.ok) {
    c.estimator_config = result.config;
  } else {
    issues.push_back({"estimator", result.error});
  }
}

}  // namespace

DaemonConfig parse_daemon_config(const YAML::Node& root) {
  DaemonConfig c;
  config::Issues issues;
  {
    MapReader top(root, "", issues);
    read_sensors(top.child("sensors"), c);
    c.estimator = top.opaque("estimator");
    validate_estimator(c, issues);
    read_rig(top, c);  // after the estimator: its values are the defaults
    for (const char* key : {"extrinsics", "noise"}) {
      if (root.IsMap() && root[key]) c.rig[key] = YAML::Clone(root[key]);
    }
    read_outputs(top.child("outputs"), c);
    read_realtime(top.child("realtime"), c.realtime);
    read_health(top.child("health"), c.health);
    read_output_frame(top.child("output_frame"), c.output_frame);
    {
      MapReader status = top.child("status");
      c.status_socket = status.string("socket", c.status_socket);
      c.sensor_timeout_s = status.number("sensor_timeout_s", 0.05, 10, c.sensor_timeout_s);
      c.contribution_window_s = status.number("contribution_window_s", 0.01, 60, c.contribution_window_s);
    }
  }
  if (!issues.empty()) throw config::ConfigError(std::move(issues));
  return c;
}

void reapply_rig_sections(DaemonConfig& c) {
  config::Issues issues;
  {
    MapReader top(c.rig, "", issues);
    read_rig(top, c);
  }
  if (!issues.empty()) throw config::ConfigError(std::move(issues));
}

namespace {

// The file's text, at most max_bytes + 1 of it (enough to tell it is too large); errors name the path.
std::string read_config_text(const std::string& file, std::size_t max_bytes) {
  std::error_code ec;
  const auto status = std::filesystem::status(file, ec);
  if (ec || !std::filesystem::exists(status)) throw config::ConfigError({{file, "cannot read the file: no such file"}});
  if (std::filesystem::is_directory(status)) {
    throw config::ConfigError({{file, "is a directory, expected a YAML file"}});
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) throw config::ConfigError({{file, "cannot read the file: " + std::string(std::strerror(errno))}});
  std::string text(max_bytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (in.bad()) throw config::ConfigError({{file, "cannot read the file"}});
  return text;
}

}  // namespace

YAML::Node load_yaml_file(const std::string& file) {
  return config::load_yaml_text(read_config_text(file, config::kMaxConfigBytes), file);
}

DaemonConfig load_daemon_config(const std::string& file) { return parse_daemon_config(load_yaml_file(file)); }

namespace {

constexpr std::array<std::string_view, 9> kDaemonSections = {"sensors",  "extrinsics", "noise",  "estimator",
                                                             "outputs",  "realtime",   "status", "health",
                                                             "output_frame"};

bool is_daemon_config(const YAML::Node& root) {
  if (!root.IsMap()) return true;  // let the daemon's validator report the type error
  for (const auto& kv : root) {
    const auto key = kv.first.as<std::string>("");
    for (const auto s : kDaemonSections) {
      if (key == s) return true;
    }
  }
  return root.size() == 0;
}

}  // namespace

DaemonConfig load_licd_config(const std::string& file) {
  const YAML::Node root = load_yaml_file(file);
  if (is_daemon_config(root)) return parse_daemon_config(root);
  YAML::Node wrapped(YAML::NodeType::Map);
  wrapped["estimator"] = root;
  DaemonConfig c = parse_daemon_config(wrapped);
  c.camera.enabled = c.estimator_config.camera.enabled;  // the file's own sensor switches
  c.lidar.enabled = c.estimator_config.lidar.enabled;
  return c;
}

std::optional<HostPort> parse_host_port(const std::string& text) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 >= text.size()) return std::nullopt;
  HostPort hp;
  hp.host = text.substr(0, colon);
  if (hp.host.front() == '[') {
    if (hp.host.back() != ']' || hp.host.size() < 3) return std::nullopt;
    hp.host = hp.host.substr(1, hp.host.size() - 2);
  } else if (hp.host.find(':') != std::string::npos) {
    return std::nullopt;  // an IPv6 address needs brackets
  }
  unsigned value = 0;
  const char* begin = text.data() + colon + 1;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end || value == 0 || value > 65535) return std::nullopt;
  hp.port = static_cast<std::uint16_t>(value);
  return hp;
}

void add_command_line_outputs(DaemonConfig& config, const std::vector<std::string>& udp_out,
                              const std::vector<std::string>& mavlink_out,
                              const std::vector<std::string>& can_out,
                              const std::vector<std::string>& mavlink_serial) {
  config::Issues issues;
  auto endpoint = [&](const std::string& option, const std::string& value) {
    const auto hp = parse_host_port(value);
    if (!hp) issues.push_back({option, "expected HOST:PORT (port 1..65535), got \"" + value + "\""});
    return hp.value_or(HostPort{});
  };
  for (const std::string& v : udp_out) {
    const HostPort hp = endpoint("--udp-out", v);
    UdpOutputConfig u;
    u.host = hp.host;
    u.port = hp.port;
    config.udp.push_back(u);
  }
  for (const std::string& v : mavlink_out) {
    const HostPort hp = endpoint("--mavlink-out", v);
    MavlinkOutputConfig m;
    m.host = hp.host;
    m.port = hp.port;
    config.mavlink.push_back(m);
  }
  for (const std::string& v : mavlink_serial) {
    MavlinkOutputConfig m;
    m.transport = MavlinkTransport::kSerial;
    const std::size_t colon = v.rfind(':');
    m.device = v.substr(0, colon);
    if (colon != std::string::npos) {
      const std::string baud = v.substr(colon + 1);
      int value = 0;
      const auto [ptr, ec] = std::from_chars(baud.data(), baud.data() + baud.size(), value);
      if (ec != std::errc() || ptr != baud.data() + baud.size() || !is_serial_baud(value)) {
        issues.push_back({"--mavlink-serial", "expected DEVICE[:BAUD] with a standard baud rate, got \"" + v + "\""});
      }
      m.baud = value;
    }
    if (m.device.empty()) issues.push_back({"--mavlink-serial", "expected DEVICE[:BAUD], got \"" + v + "\""});
    config.mavlink.push_back(m);
  }
  for (const std::string& v : can_out) {
    if (v.empty() || v.size() >= 16) {
      issues.push_back({"--can-out", "expected an interface name of 1..15 characters, got \"" + v + "\""});
    }
    CanOutputConfig c;
    c.interface = v;
    config.can.push_back(c);
  }
  if (!issues.empty()) throw config::ConfigError(std::move(issues));
}

}  // namespace licd::daemon
