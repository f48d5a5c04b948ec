#include "licd/daemon/can_encoder.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "licd/daemon/euler.hpp"

namespace licd::daemon {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
constexpr std::uint8_t kCounterModulo = 15;  // E2E profile 1: 0..14, 15 is reserved

std::vector<CanSignalSpec> status_signals(std::uint8_t seq_bits) {
  return {{"State", 12, 4, false, 1},       {"SensorImu", 16, 1, false, 1},
          {"SensorLidar", 17, 1, false, 1}, {"SensorCamera", 18, 1, false, 1},
          {"ResetCounter", 24, 8, false, 1}, {"PoseSeq", 32, seq_bits, false, 1}};
}

// The health cause (HealthCause) and the sensors it names (bits imu, lidar, camera).
std::vector<CanSignalSpec> with_cause(std::vector<CanSignalSpec> signals, std::uint16_t start) {
  signals.push_back({"Cause", start, 8, false, 1});
  signals.push_back({"CauseSensors", static_cast<std::uint16_t>(start + 8), 3, false, 1});
  return signals;
}

std::vector<CanMessageSpec> make_classic() {
  return {
      {"LICD_Status", 0x300, 8, false, 0x300, with_cause(status_signals(16), 48)},
      {"LICD_PositionXY", 0x301, 8, false, 0x301,
       {{"PosX", 16, 24, true, 0.01}, {"PosY", 40, 24, true, 0.01}}},
      {"LICD_PositionZ", 0x302, 8, false, 0x302,
       {{"PosZ", 16, 24, true, 0.01}, {"TimeMs", 40, 24, false, 1}}},
      {"LICD_Orientation", 0x303, 8, false, 0x303,
       {{"Roll", 16, 16, true, 0.01}, {"Pitch", 32, 16, true, 0.01}, {"Yaw", 48, 16, true, 0.01}}},
      {"LICD_Velocity", 0x304, 8, false, 0x304,
       {{"VelX", 16, 16, true, 0.01}, {"VelY", 32, 16, true, 0.01}, {"VelZ", 48, 16, true, 0.01}}},
      {"LICD_Accuracy", 0x305, 8, false, 0x305,
       {{"PosStdX", 16, 12, false, 0.01},
        {"PosStdY", 28, 12, false, 0.01},
        {"PosStdZ", 40, 12, false, 0.01},
        {"YawStd", 52, 12, false, 0.01}}},
  };
}

CanMessageSpec make_fd() {
  CanMessageSpec m{"LICD_PoseFD", 0x310, 48, true, 0x310, status_signals(32)};
  const std::vector<CanSignalSpec> rest = {
      {"TimeMs", 64, 32, false, 1},       {"PosX", 96, 32, true, 0.001},
      {"PosY", 128, 32, true, 0.001},     {"PosZ", 160, 32, true, 0.001},
      {"Roll", 192, 16, true, 0.01},      {"Pitch", 208, 16, true, 0.01},
      {"Yaw", 224, 16, true, 0.01},       {"VelX", 240, 16, true, 0.01},
      {"VelY", 256, 16, true, 0.01},      {"VelZ", 272, 16, true, 0.01},
      {"PosStdX", 288, 16, false, 0.001}, {"PosStdY", 304, 16, false, 0.001},
      {"PosStdZ", 320, 16, false, 0.001}, {"YawStd", 336, 16, false, 0.01},
      {"Cause", 352, 8, false, 1},        {"CauseSensors", 360, 3, false, 1}};
  m.signals.insert(m.signals.end(), rest.begin(), rest.end());
  return m;
}

double std_dev(double variance) {
  return variance >= 0 ? std::sqrt(variance) : std::numeric_limits<double>::quiet_NaN();
}

// Quantizes to the signal's raw range; non-finite and out-of-range values saturate.
std::uint64_t to_raw(const CanSignalSpec& s, double value, bool& saturated) {
  const double max_raw = s.is_signed ? std::ldexp(1.0, s.length - 1) - 1 : std::ldexp(1.0, s.length) - 1;
  const double min_raw = s.is_signed ? -std::ldexp(1.0, s.length - 1) : 0;
  double raw = std::round(value / s.factor);
  saturated = !std::isfinite(raw) || raw > max_raw || raw < min_raw;
  if (!std::isfinite(raw)) raw = max_raw;
  raw = std::clamp(raw, min_raw, max_raw);
  return static_cast<std::uint64_t>(static_cast<std::int64_t>(raw));
}

}  // namespace

const std::vector<CanMessageSpec>& can_classic_messages() {
  static const std::vector<CanMessageSpec> messages = make_classic();
  return messages;
}

const CanMessageSpec& can_fd_message() {
  static const CanMessageSpec message = make_fd();
  return message;
}

CanPhysicalValues can_physical_values(const PoseRecord& pose, bool fd) {
  CanPhysicalValues v;
  v["State"] = static_cast<double>(pose.status);
  v["SensorImu"] = (pose.sensors & kSensorImu) ? 1 : 0;
  v["SensorLidar"] = (pose.sensors & kSensorLidar) ? 1 : 0;
  v["SensorCamera"] = (pose.sensors & kSensorCamera) ? 1 : 0;
  v["ResetCounter"] = pose.reset_counter;
  v["Cause"] = static_cast<double>(pose.cause);
  v["CauseSensors"] = pose.cause_sensors & kKnownSensorBits;
  v["PoseSeq"] = fd ? pose.sequence : (pose.sequence & 0xFFFFu);
  const auto ms = static_cast<std::uint64_t>(std::max<std::int64_t>(pose.monotonic_ns, 0) / 1'000'000);
  v["TimeMs"] = static_cast<double>(fd ? (ms & 0xFFFFFFFFu) : (ms & 0xFFFFFFu));
  v["PosX"] = pose.p_IinG[0];
  v["PosY"] = pose.p_IinG[1];
  v["PosZ"] = pose.p_IinG[2];
  const Eigen::Matrix3d R_ItoG = q_ItoG(pose).normalized().toRotationMatrix();
  const Eigen::Vector3d rpy = euler_zyx(R_ItoG);
  v["Roll"] = rpy.x() * kRadToDeg;
  v["Pitch"] = rpy.y() * kRadToDeg;
  v["Yaw"] = rpy.z() * kRadToDeg;
  v["VelX"] = pose.v_IinG[0];
  v["VelY"] = pose.v_IinG[1];
  v["VelZ"] = pose.v_IinG[2];
  const auto cov = pose_covariance(pose);
  v["PosStdX"] = std_dev(cov(3, 3));
  v["PosStdY"] = std_dev(cov(4, 4));
  v["PosStdZ"] = std_dev(cov(5, 5));
  // Yaw variance: the body-frame orientation error mapped through the Euler-rate Jacobian.
  const Eigen::RowVector3d dyaw = euler_rate_jacobian(rpy).row(2);
  v["YawStd"] = std_dev((dyaw * cov.topLeftCorner<3, 3>() * dyaw.transpose())(0, 0)) * kRadToDeg;
  return v;
}

std::uint8_t crc8_sae_j1850(std::span<const std::uint8_t> bytes) {
  std::uint8_t crc = 0xFF;
  for (std::uint8_t b : bytes) {
    crc ^= b;
    for (int i = 0; i < 8; ++i) {
      crc = static_cast<std::uint8_t>((crc & 0x80) ? (crc << 1) ^ 0x1D : (crc << 1));
    }
  }
  return static_cast<std::uint8_t>(crc ^ 0xFF);
}

std::uint8_t can_e2e_crc(std::uint16_t data_id, std::span<const std::uint8_t> frame_bytes) {
  std::vector<std::uint8_t> covered;
  covered.reserve(frame_bytes.size() + 1);
  covered.push_back(static_cast<std::uint8_t>(data_id & 0xFF));
  covered.push_back(static_cast<std::uint8_t>(data_id >> 8));
  if (frame_bytes.size() > 1) covered.insert(covered.end(), frame_bytes.begin() + 1, frame_bytes.end());
  return crc8_sae_j1850(covered);
}

void pack_intel(std::span<std::uint8_t> data, std::uint16_t start_bit, std::uint8_t length,
                std::uint64_t raw) {
  for (std::uint8_t i = 0; i < length; ++i) {
    const std::size_t bit = static_cast<std::size_t>(start_bit) + i;
    const auto mask = static_cast<std::uint8_t>(1u << (bit % 8));
    if ((raw >> i) & 1u) {
      data[bit / 8] |= mask;
    } else {
      data[bit / 8] &= static_cast<std::uint8_t>(~mask);
    }
  }
}

std::uint64_t unpack_intel(std::span<const std::uint8_t> data, std::uint16_t start_bit,
                           std::uint8_t length) {
  std::uint64_t raw = 0;
  for (std::uint8_t i = 0; i < length; ++i) {
    const std::size_t bit = static_cast<std::size_t>(start_bit) + i;
    raw |= static_cast<std::uint64_t>((data[bit / 8] >> (bit % 8)) & 1u) << i;
  }
  return raw;
}

CanEncoder::CanEncoder(CanEncoderConfig config)
    : config_(config), counters_(config.fd ? 1 : can_classic_messages().size(), 0) {}

CanFrame CanEncoder::encode_message(const CanMessageSpec& spec, const CanPhysicalValues& values,
                                    std::uint8_t& counter) {
  CanFrame frame;
  frame.id = spec.id;
  frame.length = spec.length;
  frame.fd = spec.fd;
  const std::span<std::uint8_t> data(frame.data.data(), frame.length);
  for (const CanSignalSpec& s : spec.signals) {
    bool saturated = false;
    pack_intel(data, s.start_bit, s.length, to_raw(s, values.find(s.name)->second, saturated));
    if (saturated) ++saturated_;
  }
  pack_intel(data, 8, 4, counter);
  counter = static_cast<std::uint8_t>((counter + 1) % kCounterModulo);
  data[0] = can_e2e_crc(spec.data_id, data);
  return frame;
}

std::vector<CanFrame> CanEncoder::encode(const PoseRecord& pose) {
  const CanPhysicalValues values = can_physical_values(pose, config_.fd);
  std::vector<CanFrame> frames;
  if (config_.fd) {
    frames.push_back(encode_message(can_fd_message(), values, counters_[0]));
    return frames;
  }
  const auto& messages = can_classic_messages();
  for (std::size_t i = 0; i < messages.size(); ++i) {
    frames.push_back(encode_message(messages[i], values, counters_[i]));
  }
  return frames;
}

}  // namespace licd::daemon
