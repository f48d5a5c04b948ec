#pragma once
// The pose the daemon publishes: one plain, trivially copyable record per estimate, filled by
// the estimator loop and read by every output (UDP, MAVLink, CAN) through LatestPose.
// Frames, quaternion convention and covariance ordering follow licd/core/conventions.hpp.
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace licd::daemon {

// The health state machine's states (docs/health.md). The first four keep their wire values
// of pose protocol revision 1; kRecovering is new: the filter re-initialized after a gap, a
// divergence or a reset, and has not yet tracked long enough to be trusted again.
enum class TrackingStatus : std::uint8_t {
  kInitializing = 0,  // no estimate yet (first start)
  kTracking = 1,      // nominal
  kDegraded = 2,      // an estimate, with a named sensor fault or weakness (HealthCause)
  kLost = 3,          // estimate not trustworthy; outputs still flow so consumers see it
  kRecovering = 4,    // re-initialized, converging again (same world frame where possible)
};
inline constexpr std::uint8_t kMaxTrackingStatus = 4;
// What the revision-1 `status` byte carries for a state: recovering reads as degraded there.
inline constexpr std::uint8_t legacy_status_value(TrackingStatus s) {
  return s == TrackingStatus::kRecovering ? static_cast<std::uint8_t>(TrackingStatus::kDegraded)
                                          : static_cast<std::uint8_t>(s);
}

// Why the state is what it is. Wire values are fixed (pose datagram, CAN, JSON names).
enum class HealthCause : std::uint8_t {
  kNone = 0,
  kWaitingForInit = 1,      // initializing: standstill / motion for the initializer
  kSensorSilent = 2,        // an enabled sensor delivers nothing (status.sensor_timeout_s)
  kChi2Rejections = 3,      // most of a sensor's measurements fail the chi-square gate
  kVelocityBound = 4,       // |v| beyond a physical bound (health.max_speed_mps)
  kBiasBound = 5,           // an IMU bias estimate beyond its bound
  kCovarianceGrowth = 6,    // position uncertainty beyond health.max_position_sigma_m
  kFeatureStarvation = 7,   // camera: too few tracked features
  kCameraFrozen = 8,        // camera: the same image again and again
  kCameraDark = 9,          // camera: the image is (nearly) black
  kLidarExcessRate = 10,    // LiDAR: sweeps faster / overlapping (duplicate, replay, 2nd sensor)
  kDegenerate = 11,         // LiDAR planes leave translation directions unmeasured
  kImuOnly = 12,            // only the IMU contributes, beyond health.imu_only_timeout_s
  kNonFinite = 13,          // the filter produced a non-finite estimate
  kReinitialized = 14,      // recovering after a re-initialization
};
inline constexpr std::uint8_t kMaxHealthCause = 14;
std::string_view to_string(HealthCause cause);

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

// The health of one estimate: state, cause, the sensor(s) the cause names (SensorBit mask) and,
// for kDegenerate, the translation directions the LiDAR does not measure.
struct Health {
  TrackingStatus state = TrackingStatus::kInitializing;
  HealthCause cause = HealthCause::kWaitingForInit;
  std::uint8_t cause_sensors = 0;         // SensorBit mask
  std::uint8_t unconstrained_count = 0;   // 0..3 translation directions unmeasured
  std::array<float, 3> unconstrained_inG{};  // the first one, unit, in G (0 when none)
  bool operator==(const Health&) const = default;
};
// "degraded: lidar excess_rate" style text, for logs and `licd status`.
std::string describe(const Health& h);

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
  // Why (health_of / set_health below; docs/health.md): the cause, the sensors it names, and
  // for kDegenerate the unmeasured translation directions (count, the first one unit in G).
  HealthCause cause = HealthCause::kWaitingForInit;
  std::uint8_t cause_sensors = 0;  // SensorBit mask
  std::uint8_t unconstrained_count = 0;
  std::array<float, 3> unconstrained_inG{};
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
inline Health health_of(const PoseRecord& r) {
  return {r.status, r.cause, r.cause_sensors, r.unconstrained_count, r.unconstrained_inG};
}
inline void set_health(PoseRecord& r, const Health& h) {
  r.status = h.state;
  r.cause = h.cause;
  r.cause_sensors = h.cause_sensors;
  r.unconstrained_count = h.unconstrained_count;
  r.unconstrained_inG = h.unconstrained_inG;
}
inline bool has_velocity_covariance(const PoseRecord& r) { return r.cov_v_IinG[0] == r.cov_v_IinG[0]; }

}  // namespace licd::daemon
