#include "licd/daemon/daemon_config.hpp"

#include <arpa/inet.h>

#include <charconv>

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

Extrinsic read_extrinsic(MapReader m, const std::string& x, const std::string& dt_key) {
  Extrinsic e;
  const auto q = m.numbers<4>("q_Ito" + x + "_wxyz", -1.0, 1.0, std::array<double, 4>{1, 0, 0, 0});
  const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
  if (std::abs(quat.norm() - 1.0) > 1e-3) {
    m.error("q_Ito" + x + "_wxyz", "expected a unit quaternion (norm 1 +- 1e-3), got norm " +
                                      config::format_number(quat.norm()));
  } else {
    e.q_ItoX = quat.normalized();
  }
  const auto p = m.numbers<3>("p_Iin" + x, -10.0, 10.0, std::array<double, 3>{0, 0, 0});
  e.p_IinX = Eigen::Vector3d(p[0], p[1], p[2]);
  e.dt_XtoI = m.number(dt_key, -1.0, 1.0, 0.0);
  return e;
}

void read_noise(MapReader m, NoiseConfig& n) {
  MapReader imu = m.child("imu");
  n.sigma_a = imu.number("sigma_a", 1e-9, 10, n.sigma_a);
  n.sigma_g = imu.number("sigma_g", 1e-9, 10, n.sigma_g);
  n.sigma_ba = imu.number("sigma_ba", 1e-12, 10, n.sigma_ba);
  n.sigma_bg = imu.number("sigma_bg", 1e-12, 10, n.sigma_bg);
  n.sigma_lidar_point = m.child("lidar").number("sigma_point", 1e-6, 10, n.sigma_lidar_point);
  n.sigma_pixel = m.child("camera").number("sigma_pixel", 1e-3, 100, n.sigma_pixel);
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
    {
      MapReader ex = top.child("extrinsics");
      c.lidar_extrinsic = read_extrinsic(ex.child("lidar"), "L", "dt_LtoI");
      c.camera_extrinsic = read_extrinsic(ex.child("camera"), "C", "dt_CtoI");
    }
    read_noise(top.child("noise"), c.noise);
    c.estimator = top.opaque("estimator");
    validate_estimator(c, issues);
    read_outputs(top.child("outputs"), c);
    read_realtime(top.child("realtime"), c.realtime);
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

YAML::Node load_yaml_file(const std::string& file) {
  try {
    return YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw config::ConfigError({{file, "cannot read the file"}});
  } catch (const YAML::ParserException& e) {
    throw config::ConfigError({{file, "YAML syntax error: " + e.msg + " at line " +
                                          std::to_string(e.mark.line + 1)}});
  }
}

DaemonConfig load_daemon_config(const std::string& file) { return parse_daemon_config(load_yaml_file(file)); }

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
