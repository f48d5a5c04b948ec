#include "licd/daemon/pose_datagram.hpp"

#include <cmath>
#include <cstdio>

#include <boost/crc.hpp>

#include "licd/daemon/wire.hpp"

namespace licd::daemon {
namespace {

constexpr std::size_t kCrcOffset = kPoseDatagramSize - 4;

// A unit direction's component as a signed byte (x 127), and back.
std::int8_t to_i8(float v) {
  const float c = std::isfinite(v) ? std::fmax(-1.0f, std::fmin(1.0f, v)) : 0.0f;
  return static_cast<std::int8_t>(std::lround(c * 127.0f));
}
float from_i8(std::int8_t v) { return static_cast<float>(v) / 127.0f; }

// Revision 2's health block (offsets 220..227; docs/pose-protocol.md).
void put_health(wire::Writer& w, const PoseRecord& r) {
  w.put(static_cast<std::uint8_t>(r.status));
  w.put(static_cast<std::uint8_t>(r.cause));
  w.put(r.cause_sensors);
  w.put(r.unconstrained_count);
  for (float v : r.unconstrained_inG) w.put(to_i8(v));
  w.put(std::uint8_t{0});  // reserved
}

bool get_health(wire::Reader& r, PoseRecord& rec) {
  const auto state = r.get<std::uint8_t>();
  const auto cause = r.get<std::uint8_t>();
  if (state > kMaxTrackingStatus || cause > kMaxHealthCause) return false;
  rec.status = static_cast<TrackingStatus>(state);
  rec.cause = static_cast<HealthCause>(cause);
  rec.cause_sensors = r.get<std::uint8_t>();
  rec.unconstrained_count = r.get<std::uint8_t>();
  for (float& v : rec.unconstrained_inG) v = from_i8(r.get<std::int8_t>());
  return true;
}

template <std::size_t N>
void put_doubles(wire::Writer& w, const std::array<double, N>& values) {
  for (double v : values) w.put(v);
}

template <std::size_t N>
void get_doubles(wire::Reader& r, std::array<double, N>& values) {
  for (double& v : values) v = r.get<double>();
}

void append_number(std::string& out, double value) {
  if (!std::isfinite(value)) {
    out += "null";
    return;
  }
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9g", value);
  out += buffer;
}

template <typename Range>
void append_array(std::string& out, const char* key, const Range& values) {
  out += ",\"";
  out += key;
  out += "\":[";
  bool first = true;
  for (double v : values) {
    if (!first) out += ',';
    first = false;
    append_number(out, v);
  }
  out += ']';
}

}  // namespace

std::string_view to_string(TrackingStatus status) {
  switch (status) {
    case TrackingStatus::kInitializing: return "initializing";
    case TrackingStatus::kTracking: return "tracking";
    case TrackingStatus::kDegraded: return "degraded";
    case TrackingStatus::kLost: return "lost";
    case TrackingStatus::kRecovering: return "recovering";
  }
  return "invalid";
}

std::string_view to_string(HealthCause cause) {
  switch (cause) {
    case HealthCause::kNone: return "none";
    case HealthCause::kWaitingForInit: return "waiting_for_init";
    case HealthCause::kSensorSilent: return "sensor_silent";
    case HealthCause::kChi2Rejections: return "chi2_rejections";
    case HealthCause::kVelocityBound: return "velocity_bound";
    case HealthCause::kBiasBound: return "bias_bound";
    case HealthCause::kCovarianceGrowth: return "covariance_growth";
    case HealthCause::kFeatureStarvation: return "feature_starvation";
    case HealthCause::kCameraFrozen: return "camera_frozen";
    case HealthCause::kCameraDark: return "camera_dark";
    case HealthCause::kLidarExcessRate: return "lidar_excess_rate";
    case HealthCause::kDegenerate: return "degenerate";
    case HealthCause::kImuOnly: return "imu_only";
    case HealthCause::kNonFinite: return "non_finite";
    case HealthCause::kReinitialized: return "reinitialized";
  }
  return "invalid";
}

std::string sensor_names(std::uint8_t mask) {
  std::string out;
  const char* names[] = {"imu", "lidar", "camera"};
  for (int bit = 0; bit < 3; ++bit) {
    if ((mask & (1u << bit)) == 0) continue;
    if (!out.empty()) out += ',';
    out += names[bit];
  }
  return out;
}

std::string describe(const Health& h) {
  std::string out(to_string(h.state));
  if (h.cause == HealthCause::kNone) return out;
  out += ": ";
  if (h.cause_sensors != 0) out += sensor_names(h.cause_sensors) + " ";
  out += to_string(h.cause);
  if (h.unconstrained_count > 0) {
    char dir[96];
    std::snprintf(dir, sizeof dir, " (%u unmeasured translation direction%s, first [%.2f %.2f %.2f] in G)",
                  static_cast<unsigned>(h.unconstrained_count), h.unconstrained_count > 1 ? "s" : "",
                  static_cast<double>(h.unconstrained_inG[0]), static_cast<double>(h.unconstrained_inG[1]),
                  static_cast<double>(h.unconstrained_inG[2]));
    out += dir;
  }
  return out;
}

std::string_view to_string(PoseDecodeError error) {
  switch (error) {
    case PoseDecodeError::kNone: return "ok";
    case PoseDecodeError::kTooShort: return "datagram too short";
    case PoseDecodeError::kBadMagic: return "bad magic";
    case PoseDecodeError::kUnsupportedVersion: return "unsupported version";
    case PoseDecodeError::kLengthMismatch: return "length field mismatch";
    case PoseDecodeError::kBadCrc: return "CRC32 mismatch";
    case PoseDecodeError::kBadStatus: return "status out of range";
  }
  return "unknown error";
}

std::uint32_t crc32(std::span<const std::uint8_t> bytes) {
  boost::crc_32_type crc;
  crc.process_bytes(bytes.data(), bytes.size());
  return crc.checksum();
}

void encode_pose_datagram(const PoseRecord& r, std::vector<std::uint8_t>& out) {
  const std::size_t start = out.size();
  out.reserve(start + kPoseDatagramSize);
  wire::Writer w(out);
  w.put(kPoseMagic);
  w.put(kPoseVersion);
  w.put(static_cast<std::uint16_t>(kPoseDatagramSize));
  w.put(r.sequence);
  w.put(legacy_status_value(r.status));
  w.put(r.sensors);
  w.put(r.reset_counter);
  w.put(std::uint8_t{0});  // reserved
  w.put(r.monotonic_ns);
  w.put(r.utc_ns);
  put_doubles(w, r.p_IinG);
  // Wire order w, x, y, z (docs/pose-protocol.md).
  w.put(r.q_ItoG_xyzw[3]);
  w.put(r.q_ItoG_xyzw[0]);
  w.put(r.q_ItoG_xyzw[1]);
  w.put(r.q_ItoG_xyzw[2]);
  put_doubles(w, r.v_IinG);
  put_doubles(w, r.w_inI);
  for (std::size_t row = 0; row < 6; ++row) {
    for (std::size_t col = row; col < 6; ++col) w.put(static_cast<float>(r.cov_pose[row * 6 + col]));
  }
  put_health(w, r);
  w.put(crc32(std::span(out).subspan(start, kCrcOffset)));
}

std::vector<std::uint8_t> encode_pose_datagram(const PoseRecord& record) {
  std::vector<std::uint8_t> out;
  encode_pose_datagram(record, out);
  return out;
}

PoseDecodeResult decode_pose_datagram(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < 8) return {std::nullopt, PoseDecodeError::kTooShort};
  wire::Reader r(bytes);
  if (r.get<std::uint32_t>() != kPoseMagic) return {std::nullopt, PoseDecodeError::kBadMagic};
  if (r.get<std::uint16_t>() != kPoseVersion) {
    return {std::nullopt, PoseDecodeError::kUnsupportedVersion};
  }
  const std::size_t length = r.get<std::uint16_t>();
  if (bytes.size() < kPoseDatagramMinSize) return {std::nullopt, PoseDecodeError::kTooShort};
  if (length != bytes.size()) return {std::nullopt, PoseDecodeError::kLengthMismatch};
  wire::Reader crc_reader(bytes.subspan(length - 4));
  if (crc_reader.get<std::uint32_t>() != crc32(bytes.first(length - 4))) {
    return {std::nullopt, PoseDecodeError::kBadCrc};
  }
  PoseRecord rec;
  rec.sequence = r.get<std::uint32_t>();
  const auto status = r.get<std::uint8_t>();
  if (status > kMaxLegacyStatus) return {std::nullopt, PoseDecodeError::kBadStatus};
  rec.status = static_cast<TrackingStatus>(status);
  rec.cause = HealthCause::kNone;  // revision 1: no cause on the wire
  rec.sensors = r.get<std::uint8_t>();
  rec.reset_counter = r.get<std::uint8_t>();
  (void)r.get<std::uint8_t>();  // reserved
  rec.monotonic_ns = r.get<std::int64_t>();
  rec.utc_ns = r.get<std::int64_t>();
  get_doubles(r, rec.p_IinG);
  rec.q_ItoG_xyzw[3] = r.get<double>();
  rec.q_ItoG_xyzw[0] = r.get<double>();
  rec.q_ItoG_xyzw[1] = r.get<double>();
  rec.q_ItoG_xyzw[2] = r.get<double>();
  get_doubles(r, rec.v_IinG);
  get_doubles(r, rec.w_inI);
  for (std::size_t row = 0; row < 6; ++row) {
    for (std::size_t col = row; col < 6; ++col) {
      const double c = r.get<float>();
      rec.cov_pose[row * 6 + col] = c;
      rec.cov_pose[col * 6 + row] = c;
    }
  }
  if (length >= kPoseDatagramSize && !get_health(r, rec)) return {std::nullopt, PoseDecodeError::kBadStatus};
  return {rec, PoseDecodeError::kNone};
}

std::string encode_pose_json(const PoseRecord& r) {
  std::string out = "{\"type\":\"licd.pose\",\"version\":1";
  out += ",\"seq\":" + std::to_string(r.sequence);
  out += ",\"t_mono_ns\":" + std::to_string(r.monotonic_ns);
  out += ",\"t_utc_ns\":" + std::to_string(r.utc_ns);
  out += ",\"status\":\"";
  out += to_string(r.status);
  out += "\",\"sensors\":[";
  const char* names[] = {"imu", "lidar", "camera"};
  bool first = true;
  for (int bit = 0; bit < 3; ++bit) {
    if ((r.sensors & (1u << bit)) == 0) continue;
    if (!first) out += ',';
    first = false;
    out += '"';
    out += names[bit];
    out += '"';
  }
  out += "],\"cause\":\"";
  out += to_string(r.cause);
  out += "\",\"cause_sensors\":\"" + sensor_names(r.cause_sensors) + "\"";
  out += ",\"unconstrained_count\":" + std::to_string(r.unconstrained_count);
  append_array(out, "unconstrained_inG", r.unconstrained_inG);
  out += ",\"reset_counter\":" + std::to_string(r.reset_counter);
  append_array(out, "p_IinG", r.p_IinG);
  const std::array<double, 4> q_wxyz{r.q_ItoG_xyzw[3], r.q_ItoG_xyzw[0], r.q_ItoG_xyzw[1],
                                     r.q_ItoG_xyzw[2]};
  append_array(out, "q_ItoG_wxyz", q_wxyz);
  append_array(out, "v_IinG", r.v_IinG);
  append_array(out, "w_inI", r.w_inI);
  std::array<double, kPoseCovarianceUpper> upper{};
  for (std::size_t row = 0; row < 6; ++row) {
    for (std::size_t col = row; col < 6; ++col) {
      upper[upper_triangle_index(row, col)] = r.cov_pose[row * 6 + col];
    }
  }
  append_array(out, "cov_pose_upper", upper);
  out += "}\n";
  return out;
}

}  // namespace licd::daemon
