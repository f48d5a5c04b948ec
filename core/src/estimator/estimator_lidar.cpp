// The LiDAR part of the Estimator facade: queueing sweeps until the IMU covers them, then the
// calling sequence of docs/lidar.md (propagate, clone, predict the sweep poses, LidarUpdater).
#include <algorithm>
#include <cmath>

#include "licd/core/cpu_timer.hpp"
#include "licd/core/estimator/clone_ops.hpp"
#include "licd/core/estimator/estimator.hpp"
#include "licd/core/lidar/sweep_poses.hpp"

namespace licd::estimator {

namespace {
constexpr std::size_t kMaxPendingSweeps = 5;
constexpr double kSweepPoseMarginS = 0.005;  // pose buffer beyond the last point

// Last firing after the stamp; non-finite or negative offsets are left to the updater to reject.
double sweep_duration(const LidarSweep& sweep) {
  float duration = 0.f;
  for (const LidarPoint& p : sweep.points) {
    if (std::isfinite(p.time_offset_s)) duration = std::max(duration, p.time_offset_s);
  }
  return static_cast<double>(std::min(duration, 1.0f));  // a sweep spans 0.1 s, never > 1 s
}
}  // namespace

lidar::LidarOptions lidar_options_from(const EstimatorConfig& config) {
  lidar::LidarOptions opt = config.lidar.frontend;
  opt.update.point_noise_m = config.lidar.point_noise_m;
  opt.update.max_clones = config.lidar.max_clones;
  opt.update.max_slam_planes = config.lidar.max_slam_planes;
  opt.update.use_fej = config.use_fej;
  opt.tracking.point_sigma_m = config.lidar.point_noise_m;
  return opt;
}

double Estimator::sweep_start_imu(const LidarSweep& sweep) const {
  return sweep.stamp.seconds() + state_.lidar_calib.dt_StoI;
}

double Estimator::sweep_end_imu(const LidarSweep& sweep) const {
  return sweep_start_imu(sweep) + sweep_duration(sweep);
}

FeedResult Estimator::feed_lidar(const LidarSweep& sweep) {
  FeedResult out;
  if (!config_.lidar.enabled) return out;
  // A sweep that began before the filter started (the start falls into it) is before init too.
  if (!initialized_ || sweep_start_imu(sweep) <= init_time_) {
    report(out, Diagnostic::kSweepBeforeInit);
    return out;
  }
  const double t_lidar = sweep.stamp.seconds();
  if (!std::isfinite(t_lidar) || sweep_start_imu(sweep) <= state_.time ||
      (!pending_sweeps_.empty() && t_lidar <= pending_sweeps_.back().stamp.seconds())) {
    report(out, Diagnostic::kSweepInPast);
    return out;
  }
  pending_sweeps_.push_back(sweep);
  if (pending_sweeps_.size() > kMaxPendingSweeps) {
    pending_sweeps_.pop_front();
    report(out, Diagnostic::kSweepQueueFull);
  }
  process_ready_frames(out);
  return out;
}

void Estimator::process_sweep(const LidarSweep& sweep, FeedResult& out) {
  const State backup = state_;
  const double t_lidar = sweep.stamp.seconds();  // clone key, LiDAR clock
  StageTimer timer;
  const PropagationStatus status = propagator_.propagate(state_, sweep_start_imu(sweep));
  const double propagation_ms = timer.lap_ms();
  if (status == PropagationStatus::kNoData) {
    report(out, Diagnostic::kSweepNoImu);
    return;
  }
  if (status == PropagationStatus::kTargetInPast) {
    report(out, Diagnostic::kSweepInPast);
    return;
  }
  if (status == PropagationStatus::kGap) report(out, Diagnostic::kImuGap);

  const Eigen::Vector3d w_inI = propagator_.angular_rate(state_.time, state_.imu.b_g);
  augment_clone(state_, state_.lidar_clones, state_.lidar_calib, t_lidar, w_inI,
                lidar_options_.update.time_offset_model);  // same model as the updater
  const PoseBuffer poses =
      lidar::predict_sweep_poses(propagator_, state_, sweep_duration(sweep) + kSweepPoseMarginS);
  const double pose_prediction_ms = timer.lap_ms();
  lidar::LidarUpdateStats stats = lidar_updater_.process(sweep, t_lidar, state_, poses);
  stats.propagation_ms = propagation_ms;
  stats.t_sensor = t_lidar;
  stats.deskew_ms += pose_prediction_ms;  // the IMU poses the deskew interpolates
  if (!state_.is_finite()) {
    state_ = backup;
    lidar_updater_.reset();  // the tracked points refer to clones that may be gone
    report(out, Diagnostic::kNumericalFailure);
    return;
  }
  if (!stats.processed) report(out, Diagnostic::kSweepRejected);
  out.updates.push_back(estimate());
  out.lidar.push_back(stats);
}

}  // namespace licd::estimator
