#pragma once
// The pose the daemon publishes: one plain, trivially copyable record per estimate, filled by
// the estimator loop and read by every output (UDP, MAVLink, CAN) through LatestPose.
// Frames, quaternion convention and covariance ordering follow licd/core/conventions.hpp.
#include <array>
#include <cstdint>
#include <limits>
#include <string_view>
#include <type_traits>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace licd::daemon {

enum class TrackingStatus : std::uint8_t {
  kInitializing = 0,  // no estimate yet (or re-initializing after a reset)
  kTracking = 1,      // nominal
  kDegraded = 2,      // running on fewer sensors than configured, or a sensor reported gaps
  kLost = 3,          // estimate not trustworthy; outputs still flow so consumers see it
};
inline constexpr std::uint8_t kMaxTrackingStatus = 3;

// Which sensors contributed to the estimate (bit mask): the IMU always, LiDAR / camera when one
// of their updates entered the filter within status.contribution_window_s (default 1 s) of
// the estimate's time (contributing_sensors, sensor_health.hpp).
enum SensorBit : std::uint8_t {
  kSensorImu = 1u << 0,
  kSensorLidar = 1u << 1,
  kSensorCamera = 1u << 2,
};
inline constexpr std::uint8_t kKnownSensorBits = kSensorImu | kSensorLidar | kSensorCamera;

std::string_view to_string(TrackingStatus status);

struct PoseRecord {
  std::uint32_t sequence = 0;   // incremented by one per published record
  std::int64_t monotonic_ns = 0;  // CLOCK_MONOTONIC instant of the estimate (host_ns base)
  std::int64_t utc_ns = 0;        // the same instant on CLOCK_REALTIME; outputs only
  std::array<double, 3> p_IinG{};                  // m
  std::array<double, 4> q_ItoG_xyzw{0, 0, 0, 1};  // Hamilton, Eigen coefficient order
  std::array<double, 3> v_IinG{};                  // m/s, in G
  std::array<double, 3> w_inI{};                   // rad/s, in I (bias-corrected)
  // 6x6 row-major pose covariance, ordered (orientation, position): the orientation error is
  // the right perturbation R_ItoG = R_hat * Exp(dtheta) with dtheta in I; position is p_IinG.
  std::array<double, 36> cov_pose{};
  // 3x3 row-major covariance of v_IinG; NaN in [0] means unknown.
  std::array<double, 9> cov_v_IinG{std::numeric_limits<double>::quiet_NaN()};
  TrackingStatus status = TrackingStatus::kInitializing;
  std::uint8_t sensors = 0;        // SensorBit mask
  std::uint8_t reset_counter = 0;  // bumped by the estimator loop at every re-initialization
  // Not sent: CLOCK_MONOTONIC instant the IMU sample of this pose entered the daemon (driver
  // read or replay injection), for the daemon's own arrival-to-send latency figure; 0 unknown.
  std::int64_t ingest_ns = 0;
};
static_assert(std::is_trivially_copyable_v<PoseRecord>, "LatestPose copies it word by word");

// Eigen views, so that code using the record needs no index arithmetic.
using PoseCovariance = Eigen::Matrix<double, 6, 6, Eigen::RowMajor>;
using Matrix3Row = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

inline Eigen::Quaterniond q_ItoG(const PoseRecord& r) {
  return Eigen::Quaterniond(r.q_ItoG_xyzw[3], r.q_ItoG_xyzw[0], r.q_ItoG_xyzw[1], r.q_ItoG_xyzw[2]);
}
inline void set_q_ItoG(PoseRecord& r, const Eigen::Quaterniond& q) {
  r.q_ItoG_xyzw = {q.x(), q.y(), q.z(), q.w()};
}
inline Eigen::Map<const Eigen::Vector3d> p_IinG(const PoseRecord& r) {
  return Eigen::Map<const Eigen::Vector3d>(r.p_IinG.data());
}
inline Eigen::Map<const Eigen::Vector3d> v_IinG(const PoseRecord& r) {
  return Eigen::Map<const Eigen::Vector3d>(r.v_IinG.data());
}
inline Eigen::Map<const Eigen::Vector3d> w_inI(const PoseRecord& r) {
  return Eigen::Map<const Eigen::Vector3d>(r.w_inI.data());
}
inline Eigen::Map<const PoseCovariance> pose_covariance(const PoseRecord& r) {
  return Eigen::Map<const PoseCovariance>(r.cov_pose.data());
}
inline Eigen::Map<PoseCovariance> pose_covariance(PoseRecord& r) {
  return Eigen::Map<PoseCovariance>(r.cov_pose.data());
}
inline Eigen::Map<const Matrix3Row> velocity_covariance(const PoseRecord& r) {
  return Eigen::Map<const Matrix3Row>(r.cov_v_IinG.data());
}
inline bool has_velocity_covariance(const PoseRecord& r) { return r.cov_v_IinG[0] == r.cov_v_IinG[0]; }

}  // namespace licd::daemon
