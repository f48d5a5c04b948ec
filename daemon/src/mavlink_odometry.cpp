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

MavlinkVisionPosition vision_position_from_pose(const PoseRecord& pose) {
  const MavlinkOdometry o = odometry_from_pose(pose);
  const Eigen::Matrix3d R_ItoG = q_ItoG(pose).normalized().toRotationMatrix();
  const Eigen::Vector3d rpy = euler_zyx(kFluToFrd * R_ItoG * kFluToFrd);
  MavlinkVisionPosition m;
  m.usec = o.time_usec;
  m.x = o.x;
  m.y = o.y;
  m.z = o.z;
  m.roll = static_cast<float>(rpy.x());
  m.pitch = static_cast<float>(rpy.y());
  m.yaw = static_cast<float>(rpy.z());
  m.covariance = o.pose_covariance;
  m.reset_counter = o.reset_counter;
  return m;
}

MavlinkVisionSpeed vision_speed_from_pose(const PoseRecord& pose) {
  MavlinkVisionSpeed m;
  m.usec = static_cast<std::uint64_t>(std::max<std::int64_t>(pose.monotonic_ns, 0) / 1000);
  const Eigen::Vector3d v_W = kFluToFrd * v_IinG(pose);
  m.x = static_cast<float>(v_W.x());
  m.y = static_cast<float>(v_W.y());
  m.z = static_cast<float>(v_W.z());
  m.covariance.fill(kNaN);
  if (has_velocity_covariance(pose) && velocity_covariance(pose).allFinite()) {
    const Eigen::Matrix3d C = kFluToFrd * velocity_covariance(pose) * kFluToFrd;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m.covariance[static_cast<std::size_t>(3 * r + c)] = static_cast<float>(C(r, c));
  }
  m.reset_counter = pose.reset_counter;
  return m;
}

std::vector<std::uint8_t> frame_odometry(MavlinkFramer& framer, const PoseRecord& pose) {
  const auto payload = encode_odometry_payload(odometry_from_pose(pose));
  return framer.frame(kMavlinkOdometryId, kMavlinkOdometryCrcExtra, payload);
}

std::vector<std::uint8_t> frame_vision_position(MavlinkFramer& framer, const PoseRecord& pose) {
  return framer.frame(*find_mavlink_message(kMavlinkVisionPositionEstimateId),
                      encode_vision_position(vision_position_from_pose(pose)));
}

std::vector<std::uint8_t> frame_vision_speed(MavlinkFramer& framer, const PoseRecord& pose) {
  return framer.frame(*find_mavlink_message(kMavlinkVisionSpeedEstimateId),
                      encode_vision_speed(vision_speed_from_pose(pose)));
}

}  // namespace licd::daemon
