#include "licd/daemon/mavlink_odometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "licd/daemon/euler.hpp"
#include "licd/daemon/pose_datagram.hpp"
#include "licd/daemon/wire.hpp"

namespace licd::daemon {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
const Eigen::Matrix3d kFluToFrd = Eigen::Vector3d(1, -1, -1).asDiagonal();  // D, its own inverse

template <std::size_t N>
void store_upper(const Eigen::Matrix<double, 6, 6>& C, std::array<float, N>& out) {
  for (std::size_t r = 0; r < 6; ++r)
    for (std::size_t c = r; c < 6; ++c)
      out[upper_triangle_index(r, c)] =
          static_cast<float>(C(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)));
}

std::array<float, 21> pose_covariance_frd(const PoseRecord& pose, const Eigen::Vector3d& rpy) {
  std::array<float, 21> out{};
  const PoseCovariance cov = pose_covariance(pose);
  if (!cov.allFinite()) {
    out.fill(kNaN);
    return out;
  }
  // licd error (dtheta_I, dp_G) -> MAVLink error (dp_W, d(roll, pitch, yaw)).
  Eigen::Matrix<double, 6, 6> J = Eigen::Matrix<double, 6, 6>::Zero();
  J.block<3, 3>(0, 3) = kFluToFrd;
  J.block<3, 3>(3, 0) = euler_rate_jacobian(rpy) * kFluToFrd;
  store_upper(J * cov * J.transpose(), out);
  return out;
}

std::array<float, 21> velocity_covariance_frd(const PoseRecord& pose, const Eigen::Matrix3d& R_ItoG) {
  std::array<float, 21> out{};
  out.fill(kNaN);
  if (!has_velocity_covariance(pose) || !velocity_covariance(pose).allFinite()) return out;
  const Eigen::Matrix3d A = kFluToFrd * R_ItoG.transpose();
  Eigen::Matrix<double, 6, 6> C = Eigen::Matrix<double, 6, 6>::Constant(std::nan(""));
  C.topLeftCorner<3, 3>() = A * velocity_covariance(pose) * A.transpose();
  store_upper(C, out);
  return out;
}

}  // namespace

// MAVLink: -1 failed, 0 unknown, 1 worst .. 100 best. Failed: lost or no finite pose. Unknown:
// no estimate yet, or only the IMU contributing beyond health.imu_only_timeout_s (dead
// reckoning must not be fused as vision). Otherwise from the position uncertainty: 100 at a
// largest 1-sigma of 1 cm or less, 1 at 1 m or more, logarithmic between; a degraded estimate
// at most 50, a recovering one at most 25.
std::int8_t odometry_quality(const PoseRecord& pose) {
  if (pose.status == TrackingStatus::kLost) return -1;
  if (pose.status == TrackingStatus::kInitializing || pose.cause == HealthCause::kImuOnly) return 0;
  const auto P = pose_covariance(pose);
  const double var = P.diagonal().tail<3>().maxCoeff();
  if (!p_IinG(pose).allFinite() || !std::isfinite(var) || var < 0) return -1;
  const double sigma = std::max(std::sqrt(var), 1e-6);
  double q = 100.0 - 99.0 * (std::log10(sigma) + 2.0) / 2.0;
  q = std::clamp(q, 1.0, 100.0);
  if (pose.status == TrackingStatus::kDegraded) q = std::min(q, 50.0);
  if (pose.status == TrackingStatus::kRecovering) q = std::min(q, 25.0);
  return static_cast<std::int8_t>(std::lround(q));
}

MavlinkOdometry odometry_from_pose(const PoseRecord& pose) {
  MavlinkOdometry m;
  m.time_usec = static_cast<std::uint64_t>(std::max<std::int64_t>(pose.monotonic_ns, 0) / 1000);
  const Eigen::Vector3d p_W = kFluToFrd * p_IinG(pose);
  m.x = static_cast<float>(p_W.x());
  m.y = static_cast<float>(p_W.y());
  m.z = static_cast<float>(p_W.z());
  const Eigen::Quaterniond q = q_ItoG(pose).normalized();
  m.q = {static_cast<float>(q.w()), static_cast<float>(q.x()), static_cast<float>(-q.y()),
         static_cast<float>(-q.z())};  // D R D: conjugation by a 180-degree turn about x
  const Eigen::Matrix3d R_ItoG = q.toRotationMatrix();
  const Eigen::Vector3d v_B = kFluToFrd * R_ItoG.transpose() * v_IinG(pose);
  const Eigen::Vector3d w_B = kFluToFrd * w_inI(pose);
  m.vx = static_cast<float>(v_B.x());
  m.vy = static_cast<float>(v_B.y());
  m.vz = static_cast<float>(v_B.z());
  m.rollspeed = static_cast<float>(w_B.x());
  m.pitchspeed = static_cast<float>(w_B.y());
  m.yawspeed = static_cast<float>(w_B.z());
  const Eigen::Vector3d rpy = euler_zyx(kFluToFrd * R_ItoG * kFluToFrd);
  m.pose_covariance = pose_covariance_frd(pose, rpy);
  m.velocity_covariance = velocity_covariance_frd(pose, R_ItoG);
  m.reset_counter = pose.reset_counter;
  m.quality = odometry_quality(pose);
  return m;
}

std::array<std::uint8_t, kMavlinkOdometryPayload> encode_odometry_payload(const MavlinkOdometry& m) {
  std::vector<std::uint8_t> bytes;
  bytes.reserve(kMavlinkOdometryPayload);
  wire::Writer w(bytes);
  w.put(m.time_usec);
  for (float f : {m.x, m.y, m.z}) w.put(f);
  for (float f : m.q) w.put(f);
  for (float f : {m.vx, m.vy, m.vz, m.rollspeed, m.pitchspeed, m.yawspeed}) w.put(f);
  for (float f : m.pose_covariance) w.put(f);
  for (float f : m.velocity_covariance) w.put(f);
  w.put(m.frame_id);
  w.put(m.child_frame_id);
  w.put(m.reset_counter);  // extensions from here on
  w.put(m.estimator_type);
  w.put(m.quality);
  std::array<std::uint8_t, kMavlinkOdometryPayload> out{};
  std::copy(bytes.begin(), bytes.end(), out.begin());
  return out;
}

std::uint16_t mavlink_crc(std::span<const std::uint8_t> bytes, std::uint16_t crc) {
  for (std::uint8_t b : bytes) {
    std::uint8_t tmp = static_cast<std::uint8_t>(b ^ (crc & 0xFF));
    tmp = static_cast<std::uint8_t>(tmp ^ (tmp << 4));
    crc = static_cast<std::uint16_t>((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4));
  }
  return crc;
}

std::vector<std::uint8_t> MavlinkFramer::frame(std::uint32_t message_id, std::uint8_t crc_extra,
                                               std::span<const std::uint8_t> payload) {
  std::size_t length = payload.size();
  while (length > 1 && payload[length - 1] == 0) --length;
  std::vector<std::uint8_t> out;
  out.reserve(12 + length);
  out.push_back(kMavlinkV2Magic);
  out.push_back(static_cast<std::uint8_t>(length));
  out.push_back(0);  // incompat_flags: unsigned
  out.push_back(0);  // compat_flags
  out.push_back(sequence_++);
  out.push_back(system_id_);
  out.push_back(component_id_);
  for (int i = 0; i < 3; ++i) out.push_back(static_cast<std::uint8_t>(message_id >> (8 * i)));
  out.insert(out.end(), payload.begin(), payload.begin() + static_cast<std::ptrdiff_t>(length));
  std::uint16_t crc = mavlink_crc(std::span(out).subspan(1));
  crc = mavlink_crc(std::span(&crc_extra, 1), crc);
  out.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  out.push_back(static_cast<std::uint8_t>(crc >> 8));
  return out;
}

std::vector<std::uint8_t> MavlinkFramer::odometry(const PoseRecord& pose) {
  const auto payload = encode_odometry_payload(odometry_from_pose(pose));
  return frame(kMavlinkOdometryId, kMavlinkOdometryCrcExtra, payload);
}

}  // namespace licd::daemon
