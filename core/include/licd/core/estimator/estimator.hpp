#pragma once
// The estimator facade: fed IMU samples and camera feature frames in time order (host time),
// returns the pose and covariance after every update and IMU-rate poses propagated from the
// latest estimate. Single-threaded, deterministic, no I/O. Unhappy inputs never stop it: each
// is reported as a Diagnostic (and counted), the filter carries on, and its state is never NaN.
#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "licd/core/estimator/config.hpp"
#include "licd/core/estimator/imu_propagator.hpp"
#include "licd/core/estimator/motion_initializer.hpp"
#include "licd/core/estimator/state.hpp"
#include "licd/core/estimator/static_initializer.hpp"
#include "licd/core/estimator/visual_update.hpp"
#include "licd/core/feature_database.hpp"
#include "licd/core/lidar/lidar_updater.hpp"
#include "licd/core/measurements.hpp"

namespace licd::estimator {

// One camera frame of tracked features: undistorted normalized coordinates per track id.
struct FeatureFrame {
  double t_cam = 0.0;  // s, camera time on the host base (Stamp::seconds())
  int camera_id = 0;
  std::vector<std::pair<TrackId, Eigen::Vector2d>> features;
};

enum class Diagnostic : int {
  kImuRejected = 0,      // out of order, duplicate or non-finite sample (dropped)
  kImuSamplesLost,       // the driver reported lost samples before this one
  kImuGap,               // propagation crossed a gap longer than imu.max_gap_s
  kFrameBeforeInit,      // frame before static initialization (dropped)
  kFrameInPast,          // frame not newer than the filter time (dropped)
  kFrameNoImu,           // IMU data does not reach the frame after waiting (dropped)
  kFrameNoFeatures,      // frame without features (cloned, no update)
  kFrameQueueFull,       // too many frames waiting for IMU (oldest dropped)
  kZeroVelocityUpdate,   // still: zero-velocity update instead of a visual one
  kNumericalFailure,     // an update produced a non-finite state: rolled back
  kSweepBeforeInit,      // LiDAR sweep before static initialization (dropped)
  kSweepInPast,          // sweep not newer than the filter time (dropped)
  kSweepNoImu,           // IMU data does not reach the sweep after waiting (dropped)
  kSweepQueueFull,       // too many sweeps waiting for IMU (oldest dropped)
  kSweepRejected,        // the LiDAR updater did not process the sweep (see LidarUpdateStats)
  kRestarted,            // filter restarted in motion (IMU gap or reset), seeded by the last estimate
  kCount
};
const char* to_string(Diagnostic d);

struct PoseEstimate {
  double t = 0.0;  // IMU time of the estimate, s
  Eigen::Matrix3d R_ItoG = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_IinG = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_IinG = Eigen::Vector3d::Zero();
  // Covariance of (orientation error, position error): right perturbation of R_ItoG (in I),
  // additive position in G (conventions.hpp).
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
};

struct FeedResult {
  std::vector<Diagnostic> diagnostics;   // what went wrong with this input (empty: nothing)
  std::vector<PoseEstimate> updates;     // one per filter update performed
  std::vector<VisualUpdateStats> visual; // stats of the camera updates among them
  std::vector<lidar::LidarUpdateStats> lidar;  // stats of the LiDAR updates among them
  // Thread CPU time of propagations outside any update (IMU-only stretches), ms; the
  // propagation to an update is in its stats (propagation_ms).
  double imu_propagation_ms = 0.0;
};

// LiDAR front-end options (defaults) with the filter-level values of config.lidar.
lidar::LidarOptions lidar_options_from(const EstimatorConfig& config);

class Estimator {
 public:
  explicit Estimator(const EstimatorConfig& config);

  FeedResult feed_imu(const ImuSample& sample);
  FeedResult feed_camera(const FeatureFrame& frame);
  // LiDAR sweep (stamp = sweep start on the host base, points with time offsets). Waits until
  // the IMU data cover the whole sweep, then is processed in time order with camera frames.
  FeedResult feed_lidar(const LidarSweep& sweep);

  bool initialized() const { return initialized_; }
  // Restarts the filter in motion, continuing the world frame: the current estimate seeds the
  // new filter once recovery_window_s of IMU data has come (a divergence, a reset). Also done
  // by feed_imu after an IMU gap longer than init.recovery_gap_s. Counted in reset_count().
  void restart();
  std::uint64_t reset_count() const { return reset_count_; }
  // Latest filter estimate (after the last update).
  std::optional<PoseEstimate> latest() const;
  // Pose at the newest IMU sample, propagated from the latest estimate (filter untouched).
  std::optional<PoseEstimate> imu_rate_pose() const;

  const State& state() const { return state_; }
  const ImuPropagator& propagator() const { return propagator_; }
  std::uint64_t diagnostic_count(Diagnostic d) const {
    return counts_[static_cast<std::size_t>(d)];
  }

 private:
  void try_initialize(FeedResult& out);
  std::optional<InitialState> initial_state() const;
  RecoverySeed recovery_seed();
  void add_calibration_variables();
  void process_ready_frames(FeedResult& out);
  // estimator_lidar.cpp
  void process_sweep(const LidarSweep& sweep, FeedResult& out);
  double sweep_start_imu(const LidarSweep& sweep) const;
  double sweep_end_imu(const LidarSweep& sweep) const;
  void process_frame(const FeatureFrame& frame, FeedResult& out);
  bool zero_velocity_update(FeedResult& out);
  void report(FeedResult& out, Diagnostic d);
  PoseEstimate estimate() const;

  EstimatorConfig config_;
  VisualUpdateOptions visual_options_;
  ImuPropagator propagator_;
  StaticInitializer initializer_;
  MotionInitializer motion_initializer_;
  std::optional<RecoverySeed> recovery_seed_;  // set between a restart and the new filter
  std::uint64_t reset_count_ = 0;
  double init_time_ = -1e300;  // when the running filter started: older inputs are "before init"
  State state_;
  FeatureDatabase features_;
  std::deque<FeatureFrame> pending_frames_;
  lidar::LidarOptions lidar_options_;
  lidar::LidarUpdater lidar_updater_;
  std::deque<LidarSweep> pending_sweeps_;
  bool initialized_ = false;
  std::array<std::uint64_t, static_cast<std::size_t>(Diagnostic::kCount)> counts_{};
};

}  // namespace licd::estimator
