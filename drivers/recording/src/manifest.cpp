#include "licd/drivers/recording/manifest.hpp"

#include "licd/drivers/common/file_modes.hpp"

#include <array>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <fstream>
#include <set>
#include <sstream>

#include "licd/core/config/map_reader.hpp"

namespace licd::recording {
namespace {

constexpr std::size_t kMaxManifestBytes = 1U << 20U;

const std::set<std::string>& known_keys() {
  static const std::set<std::string> keys = {
      "format_version", "source", "start_monotonic_ns", "monotonic_to_realtime_ns", "start_utc",
      "lidar", "imu", "cameras", "dropped", "recorded", "closed", "error", "configuration"};
  return keys;
}

std::filesystem::path manifest_path(const std::filesystem::path& path) {
  return std::filesystem::is_directory(path) ? path / kManifestFile : path;
}

// Informative only: the start as UTC text, so that a human reading the file knows the day.
std::string utc_text(std::int64_t realtime_ns) {
  const std::time_t seconds = static_cast<std::time_t>(realtime_ns / 1'000'000'000);
  std::tm tm{};
  if (realtime_ns < 0 || gmtime_r(&seconds, &tm) == nullptr) return "";
  std::array<char, 32> text{};
  std::strftime(text.data(), text.size(), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text.data();
}

YAML::Node lidar_node(const LidarStream& s) {
  YAML::Node n;
  n["model"] = s.model;
  n["file"] = s.file;
  n["data_port"] = s.data_port;
  n["position_port"] = s.position_port;
  return n;
}

YAML::Node imu_node(const ImuStream& s) {
  YAML::Node n;
  n["model"] = s.model;
  n["file"] = s.file;
  n["rate_hz"] = s.rate_hz;
  n["baud"] = s.baud;
  return n;
}

YAML::Node camera_node(const CameraStream& s) {
  YAML::Node n;
  n["name"] = s.name;
  n["width"] = s.width;
  n["height"] = s.height;
  n["rate_hz"] = s.rate_hz;
  if (!s.calibration.empty()) n["calibration"] = s.calibration;
  return n;
}

// ---- reading, with errors that name the key ----

class Reader {
 public:
  explicit Reader(std::string origin) : origin_(std::move(origin)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    throw ManifestError(origin_ + ": key '" + key + "': " + why);
  }

  template <typename T>
  T get(const YAML::Node& parent, const std::string& key, const std::string& path) const {
    const YAML::Node node = parent[key];
    if (!node) fail(path, "missing");
    return as<T>(node, path);
  }

  template <typename T>
  T get_or(const YAML::Node& parent, const std::string& key, const std::string& path,
           T fallback) const {
    const YAML::Node node = parent[key];
    return node ? as<T>(node, path) : fallback;
  }

  template <typename T>
  T as(const YAML::Node& node, const std::string& path) const {
    if (!node.IsScalar()) fail(path, "expected a scalar");
    try {
      return node.as<T>();
    } catch (const YAML::Exception&) {
      fail(path, "cannot parse '" + node.Scalar() + "'");
    }
  }

  void require_map(const YAML::Node& node, const std::string& path) const {
    if (!node.IsMap()) fail(path, "expected a mapping");
  }

 private:
  std::string origin_;
};

// A file name the manifest gives must stay inside the recording directory: relative, and no
// ".." component (a manifest from elsewhere must not make licd read /etc/passwd or ../../x).
std::string inside_recording(const Reader& r, std::string name, const std::string& path) {
  const std::filesystem::path p(name);
  bool escapes = name.empty() || p.is_absolute() || p.has_root_name();
  for (const auto& part : p) escapes = escapes || part == "..";
  if (escapes) r.fail(path, "not a file inside the recording directory: '" + name + "'");
  return name;
}

LidarStream read_lidar(const Reader& r, const YAML::Node& n) {
  r.require_map(n, "lidar");
  LidarStream s;
  s.model = r.get<std::string>(n, "model", "lidar.model");
  s.file = inside_recording(r, r.get_or<std::string>(n, "file", "lidar.file", s.file), "lidar.file");
  s.data_port = r.get_or<std::uint16_t>(n, "data_port", "lidar.data_port", s.data_port);
  s.position_port = r.get_or<std::uint16_t>(n, "position_port", "lidar.position_port", s.position_port);
  return s;
}

ImuStream read_imu(const Reader& r, const YAML::Node& n) {
  r.require_map(n, "imu");
  ImuStream s;
  s.model = r.get<std::string>(n, "model", "imu.model");
  s.file = inside_recording(r, r.get_or<std::string>(n, "file", "imu.file", s.file), "imu.file");
  s.rate_hz = r.get_or<double>(n, "rate_hz", "imu.rate_hz", s.rate_hz);
  s.baud = r.get_or<std::uint32_t>(n, "baud", "imu.baud", s.baud);
  return s;
}

CameraStream read_camera(const Reader& r, const YAML::Node& n, const std::string& path) {
  r.require_map(n, path);
  CameraStream s;
  s.name = r.get<std::string>(n, "name", path + ".name");
  if (s.name.empty() || s.name.find('/') != std::string::npos || s.name == "." || s.name == "..") {
    r.fail(path + ".name", "not a plain directory name: '" + s.name + "'");
  }
  s.width = r.get_or<int>(n, "width", path + ".width", 0);
  s.height = r.get_or<int>(n, "height", path + ".height", 0);
  s.rate_hz = r.get_or<double>(n, "rate_hz", path + ".rate_hz", 0.0);
  s.calibration = r.get_or<std::string>(n, "calibration", path + ".calibration", "");
  if (!s.calibration.empty()) s.calibration = inside_recording(r, s.calibration, path + ".calibration");
  return s;
}

}  // namespace

std::string manifest_to_yaml(const Manifest& m) {
  YAML::Node root;
  root["format_version"] = m.format_version;
  root["source"] = m.source;
  root["start_monotonic_ns"] = m.start_monotonic_ns;
  root["monotonic_to_realtime_ns"] = m.monotonic_to_realtime_ns;
  std::int64_t start_realtime_ns = 0;
  if (!__builtin_add_overflow(m.start_monotonic_ns, m.monotonic_to_realtime_ns, &start_realtime_ns)) {
    root["start_utc"] = utc_text(start_realtime_ns);
  }
  if (m.lidar) root["lidar"] = lidar_node(*m.lidar);
  if (m.imu) root["imu"] = imu_node(*m.imu);
  for (const CameraStream& c : m.cameras) root["cameras"].push_back(camera_node(c));
  YAML::Node dropped(YAML::NodeType::Map);
  for (const auto& [name, count] : m.dropped) dropped[name] = count;
  root["dropped"] = dropped;
  if (!m.recorded.empty()) {
    YAML::Node recorded(YAML::NodeType::Map);
    for (const auto& [name, count] : m.recorded) recorded[name] = count;
    root["recorded"] = recorded;
  }
  if (m.closed) root["closed"] = *m.closed;
  if (!m.error.empty()) root["error"] = m.error;
  if (m.configuration && !m.configuration.IsNull()) root["configuration"] = m.configuration;
  for (const auto& [key, value] : m.extra) {
    if (known_keys().count(key) != 0) {
      throw ManifestError("manifest: extra key '" + key + "' collides with a manifest key");
    }
    root[key] = value;
  }
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

Manifest manifest_from_yaml(const std::string& text, const std::string& origin) {
  // A manifest is a few KB (with the configuration it was recorded with); refuse absurd ones
  // unparsed, as configurations are (licd/core/config/map_reader.hpp).
  if (const auto problem = config::yaml_text_problem(text, kMaxManifestBytes)) {
    throw ManifestError(origin + ": " + *problem);
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ManifestError(origin + ": not valid YAML: " + e.what());
  }
  const Reader r(origin);
  if (!root.IsMap()) throw ManifestError(origin + ": expected a mapping at the top level");
  Manifest m;
  m.format_version = r.get<int>(root, "format_version", "format_version");
  if (m.format_version != kFormatVersion) {
    r.fail("format_version", "unsupported version " + std::to_string(m.format_version));
  }
  m.source = r.get_or<std::string>(root, "source", "source", m.source);
  m.start_monotonic_ns = r.get<std::int64_t>(root, "start_monotonic_ns", "start_monotonic_ns");
  m.monotonic_to_realtime_ns =
      r.get<std::int64_t>(root, "monotonic_to_realtime_ns", "monotonic_to_realtime_ns");
  if (root["lidar"]) m.lidar = read_lidar(r, root["lidar"]);
  if (root["imu"]) m.imu = read_imu(r, root["imu"]);
  if (const YAML::Node cams = root["cameras"]) {
    if (!cams.IsSequence()) r.fail("cameras", "expected a sequence");
    for (std::size_t i = 0; i < cams.size(); ++i) {
      m.cameras.push_back(read_camera(r, cams[i], "cameras[" + std::to_string(i) + "]"));
    }
  }
  if (const YAML::Node dropped = root["dropped"]) {
    if (!dropped.IsMap()) r.fail("dropped", "expected a mapping");
    for (const auto& entry : dropped) {
      const std::string name = entry.first.as<std::string>();
      m.dropped[name] = r.as<std::uint64_t>(entry.second, "dropped." + name);
    }
  }
  if (const YAML::Node recorded = root["recorded"]) {
    if (!recorded.IsMap()) r.fail("recorded", "expected a mapping");
    for (const auto& entry : recorded) {
      const std::string name = entry.first.as<std::string>();
      m.recorded[name] = r.as<std::uint64_t>(entry.second, "recorded." + name);
    }
  }
  if (root["closed"]) m.closed = r.as<bool>(root["closed"], "closed");
  m.error = r.get_or<std::string>(root, "error", "error", "");
  if (root["configuration"]) m.configuration = YAML::Clone(root["configuration"]);
  for (const auto& entry : root) {
    const std::string key = entry.first.as<std::string>();
    if (known_keys().count(key) == 0) m.extra[key] = YAML::Clone(entry.second);
  }
  return m;
}

void write_manifest(const std::filesystem::path& path, const Manifest& manifest) {
  const std::filesystem::path file = manifest_path(path);
  const std::string text = manifest_to_yaml(manifest);
  // Write then rename, so that a crash never leaves a half-written manifest.
  // A failed write removes its temporary: no 0-byte recording.yaml.tmp is left behind.
  const std::filesystem::path temporary = file.string() + ".tmp";
  try {
    create_file_with_mode(temporary);  // 0640 whatever the umask; rename keeps it
  } catch (const std::exception& e) {
    throw ManifestError(e.what());
  }
  std::error_code ec;
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) {
      const std::string why = std::strerror(errno);
      std::filesystem::remove(temporary, ec);
      throw ManifestError(temporary.string() + ": cannot write: " + why);
    }
  }
  std::filesystem::rename(temporary, file, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw ManifestError(file.string() + ": cannot rename into place: " + ec.message());
  }
}

Manifest read_manifest(const std::filesystem::path& path) {
  const std::filesystem::path file = manifest_path(path);
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ManifestError(file.string() + ": cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  return manifest_from_yaml(text.str(), file.string());
}

}  // namespace licd::recording
