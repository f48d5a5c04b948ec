#pragma once
// The health of the estimate (docs/health.md): monitors that watch the filter and the sensor
// streams, and the state machine that turns their findings, the streams' liveness and the
// re-initializations into one Health (state, cause, named sensors) per published pose. Pure
// logic on plain inputs: no threads, no clocks of its own (times are filter seconds), so every
// transition is unit-tested on synthetic inputs (tests/daemon/test_health.cpp).
//
// Where each part runs in the daemon: FilterHealthMonitor and SweepOrderMonitor on the
// estimator thread (they see every update and sweep), ImageMonitor on the camera thread (it
// sees the pixels), HealthStateMachine on the pose thread (one Health per pose record).
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <string>

#include <Eigen/Core>

#include "licd/daemon/pose_record.hpp"

namespace licd::daemon {

// Thresholds of the monitors and the state machine (daemon config `health:`, config/licd.yaml).
struct HealthLimits {
  double max_speed_mps = 50.0;          // |v_IinG| beyond: lost (no vehicle of ours is faster)
  double max_accel_bias = 2.0;          // m/s^2, |b_a| beyond: lost
  double max_gyro_bias = 0.2;           // rad/s, |b_g| beyond: lost
  double max_position_sigma_m = 1.0;    // largest position 1-sigma beyond: degraded
  double lost_position_sigma_m = 10.0;  // ... beyond: lost
  double rejection_window_s = 2.0;      // chi-square rejection rate over this much filter time
  double max_rejection_rate = 0.6;      // fraction of a sensor's candidates rejected: degraded
  int min_rejection_candidates = 20;    // rate judged only over at least this many candidates
  int min_features = 10;                // camera: fewer tracked features ...
  double starvation_s = 1.0;            // ... for this long: degraded (feature starvation)
  double fault_hold_s = 1.0;            // a sensor fault (excess LiDAR rate, frozen / dark camera,
                                        // degeneracy) is reported this long after its last sign
  double imu_only_timeout_s = 1.0;      // only the IMU contributing this long: degraded(imu_only)
  double recovery_hold_s = 2.0;         // after a re-initialization: recovering this long
  int frozen_frames = 3;                // identical images in a row: frozen camera
  double dark_mean = 8.0;               // mean 8-bit intensity below: dark camera
};

// A monitor's finding: degraded or lost, why, which sensors. No finding: state kTracking.
struct Finding {
  TrackingStatus severity = TrackingStatus::kTracking;
  HealthCause cause = HealthCause::kNone;
  std::uint8_t sensors = 0;
  std::uint8_t unconstrained_count = 0;
  std::array<float, 3> unconstrained_inG{};
  bool any() const { return severity != TrackingStatus::kTracking; }
};

// Fraction of a sensor's measurement candidates the chi-square gate rejected, over a sliding
// window of filter time.
class RejectionRate {
 public:
  explicit RejectionRate(double window_s) : window_s_(window_s) {}
  void add(double t, int candidates, int rejected);
  // Rejected / candidates in (t - window, t]; nullopt with fewer than min_candidates.
  std::optional<double> rate(double t, int min_candidates) const;

 private:
  struct Entry {
    double t;
    int candidates, rejected;
  };
  void expire(double t);
  double window_s_;
  std::deque<Entry> entries_;
  long candidates_ = 0, rejected_ = 0;
};

// Watches the filter on the estimator thread: chi-square rejection per sensor, feature
// starvation, velocity / biases beyond physical bounds, covariance growth, LiDAR degeneracy.
class FilterHealthMonitor {
 public:
  explicit FilterHealthMonitor(const HealthLimits& limits);

  // One update of a sensor (kSensorLidar / kSensorCamera) at filter time t: its candidates
  // and those the chi-square gate rejected.
  void on_update(std::uint8_t sensor, double t, int candidates, int rejected);
  // A camera frame's tracked features.
  void on_frame(double t, int features);
  // A LiDAR scan's unmeasured translation directions (unit, in G).
  void on_lidar_degeneracy(double t, std::span<const Eigen::Vector3d> unmeasured_inG);
  // A sign of a sensor fault seen elsewhere (a rejected sweep, a frozen image): reported for
  // fault_hold_s after t.
  void on_sensor_fault(std::uint8_t sensor, HealthCause cause, double t);
  // The estimate after an update: bounds and covariance. P_pos: 3x3 position covariance.
  void on_state(double t, const Eigen::Vector3d& v_IinG, const Eigen::Vector3d& b_a, const Eigen::Vector3d& b_g,
                const Eigen::Matrix3d& P_pos);

  // The worst finding at filter time t (lost before degraded; among equals the first found).
  Finding finding(double t) const;

 private:
  struct Held {
    Finding finding;
    double until = -1e300;
  };
  HealthLimits limits_;
  RejectionRate lidar_rejections_, camera_rejections_;
  double starved_since_ = -1e300;  // filter time the features dropped below the minimum
  bool starved_ = false;
  double last_frame_t_ = -1e300;
  Finding state_finding_;          // from the latest on_state
  Held lidar_fault_, camera_fault_, degeneracy_;
};

// LiDAR sweeps arriving faster or denser than one sensor can produce them: a sweep that starts
// before the previous accepted one has half finished is a duplicate, an interleaved older copy
// (a replay on the same port) or a second sensor. Such sweeps are not fused (accept() false).
class SweepOrderMonitor {
 public:
  // Sweep start and its span (first to last point), s. True: fuse it.
  bool accept(double t_start, double span_s);
  std::uint64_t rejected() const { return rejected_; }

 private:
  std::optional<double> last_start_, last_span_;
  std::uint64_t rejected_ = 0;
};

// A camera whose images stop changing (the same frame again and again) or go black.
enum class ImageVerdict { kOk, kFrozen, kDark };
class ImageMonitor {
 public:
  explicit ImageMonitor(const HealthLimits& limits) : limits_(limits) {}
  // An 8-bit grey image (row-major, `stride` bytes per row).
  ImageVerdict observe(std::span<const std::uint8_t> pixels, int width, int height, std::size_t stride);
  static HealthCause cause_of(ImageVerdict v) {
    return v == ImageVerdict::kFrozen ? HealthCause::kCameraFrozen
                                      : (v == ImageVerdict::kDark ? HealthCause::kCameraDark : HealthCause::kNone);
  }

 private:
  HealthLimits limits_;
  std::optional<std::uint64_t> last_hash_;
  int repeats_ = 0;
};

// What the pose thread knows at one pose.
struct HealthInputs {
  double t = 0;                  // filter time of the pose, s
  bool initialized = false;      // the filter has an estimate
  std::uint8_t reset_counter = 0;
  HealthCause reset_cause = HealthCause::kReinitialized;  // why the latest reset happened
  std::uint8_t enabled = 0;      // SensorBit: configured sensors
  std::uint8_t alive = 0;        // SensorBit: streams delivering (SensorHealth)
  std::uint8_t contributing = 0; // SensorBit: sensors whose updates entered recently
  Finding filter;                // FilterHealthMonitor::finding
  bool finite = true;            // the estimate is finite
};

// initializing -> tracking <-> degraded(sensor, cause) -> lost; any reset -> recovering ->
// tracking after recovery_hold_s (docs/health.md has the table).
class HealthStateMachine {
 public:
  explicit HealthStateMachine(const HealthLimits& limits) : limits_(limits) {}
  Health update(const HealthInputs& in);
  // The re-initialization logic calls this (through reset_counter in the daemon) when it
  // starts the filter again: recovering until it has been initialized for recovery_hold_s.
  void begin_recovery(HealthCause why);

 private:
  Health decide(const HealthInputs& in);
  HealthLimits limits_;
  std::optional<std::uint8_t> reset_counter_;
  bool recovering_ = false;
  HealthCause recovery_cause_ = HealthCause::kReinitialized;
  std::optional<double> initialized_since_;  // filter time the current filter first had an estimate
  std::optional<double> imu_only_since_;
};

// The journal's view: one line per change of state, cause or named sensors (not per pose), e.g.
// "health: tracking -> degraded: lidar lidar_excess_rate".
class HealthJournal {
 public:
  std::optional<std::string> observe(const Health& h);
  static bool is_warning(const Health& h) { return h.state != TrackingStatus::kTracking; }

 private:
  std::optional<Health> last_;
};

}  // namespace licd::daemon
