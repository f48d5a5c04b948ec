#include "licd/core/estimator/estimator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "licd/core/cpu_timer.hpp"
#include "licd/core/estimator/clone_ops.hpp"
#include "licd/core/estimator/covariance_ops.hpp"
#include "licd/core/estimator/ekf_update.hpp"
#include "licd/core/estimator/zero_velocity.hpp"

namespace licd::estimator {

namespace {
constexpr std::size_t kMaxPendingFrames = 20;
constexpr double kImuHistoryS = 1.0;  // kept behind the filter time (ZUPT window, cloning)
// Without camera frames (camera off or silent) the filter is propagated on IMU alone so that it
// stays current and the IMU buffer bounded; frames older than kFrameLatencyS then count as in
// the past.
constexpr double kFrameLatencyS = 0.5;
// A sweep reaches the facade only after its last firing (~0.1 s after its stamp). With the LiDAR
// on, a camera frame therefore waits until the IMU is this far past it, so that a sweep starting
// before the frame is not found in the past when it arrives.
constexpr double kSweepDeliveryLatencyS = 0.2;
}  // namespace

const char* to_string(Diagnostic d) {
  switch (d) {
    case Diagnostic::kImuRejected: return "imu sample rejected (out of order or not finite)";
    case Diagnostic::kImuSamplesLost: return "imu samples lost by the driver";
    case Diagnostic::kImuGap: return "gap in imu data";
    case Diagnostic::kFrameBeforeInit: return "camera frame before initialization";
    case Diagnostic::kFrameInPast: return "camera frame in the past";
    case Diagnostic::kFrameNoImu: return "no imu data for camera frame";
    case Diagnostic::kFrameNoFeatures: return "camera frame without features";
    case Diagnostic::kFrameQueueFull: return "camera frame queue full";
    case Diagnostic::kZeroVelocityUpdate: return "zero-velocity update";
    case Diagnostic::kNumericalFailure: return "numerical failure, update rolled back";
    case Diagnostic::kSweepBeforeInit: return "lidar sweep before initialization";
    case Diagnostic::kSweepInPast: return "lidar sweep in the past";
    case Diagnostic::kSweepNoImu: return "no imu data for lidar sweep";
    case Diagnostic::kSweepQueueFull: return "lidar sweep queue full";
    case Diagnostic::kSweepRejected: return "lidar sweep rejected by the lidar updater";
    case Diagnostic::kRestarted: return "filter restarted in motion (imu gap or reset)";
    case Diagnostic::kCount: break;
  }
  return "unknown";
}

Estimator::Estimator(const EstimatorConfig& config)
    : config_(config),
      propagator_(config.imu, config.imu_max_gap_s, config.use_fej),
      initializer_(config.init),
      motion_initializer_(config.init, config.motion_init),
      lidar_options_(lidar_options_from(config)),
      lidar_updater_(lidar_options_) {
  const CameraConfig& cam = config.camera;
  visual_options_.max_clones = cam.max_clones;
  visual_options_.max_slam_points = cam.max_slam_points;
  visual_options_.max_slam_updates = cam.max_slam_updates;
  visual_options_.points.chi2_multiplier = cam.chi2_multiplier;
  visual_options_.points.max_msckf_features = cam.max_msckf_features;
  visual_options_.points.max_iterations = cam.max_update_iterations;
  visual_options_.points.iterate_above_m = cam.iterate_above_m;
  visual_options_.points.iterate_above_rad = cam.iterate_above_rad;
  visual_options_.points.measurement.sigma_normalized = cam.pixel_noise_px / cam.focal_length_px;
  visual_options_.points.measurement.time_offset_model = cam.time_offset_model;
  visual_options_.points.measurement.use_fej = config.use_fej;
}

void Estimator::report(FeedResult& out, Diagnostic d) {
  out.diagnostics.push_back(d);
  ++counts_[static_cast<std::size_t>(d)];
}

FeedResult Estimator::feed_imu(const ImuSample& sample) {
  FeedResult out;
  if (sample.lost_before > 0) report(out, Diagnostic::kImuSamplesLost);
  const double gap = sample.stamp.seconds() - propagator_.newest_time();
  if (initialized_ && config_.motion_init.recovery_gap_s > 0.0 && gap > config_.motion_init.recovery_gap_s) {
    restart();
    report(out, Diagnostic::kRestarted);
  }
  if (!propagator_.feed({sample.stamp.seconds(), sample.w_m, sample.a_m})) {
    report(out, Diagnostic::kImuRejected);
    return out;
  }
  if (!initialized_) {
    try_initialize(out);
    const double keep_s = std::max(3.0 * config_.init.window_s, config_.motion_init.window_s + 0.1);
    if (!initialized_) propagator_.discard_before(propagator_.newest_time() - keep_s);
  } else {
    process_ready_frames(out);
    const double t_newest = propagator_.newest_time();
    if (pending_frames_.empty() && pending_sweeps_.empty() && t_newest - state_.time > 2.0 * kFrameLatencyS) {
      StageTimer timer;
      const PropagationStatus status = propagator_.propagate(state_, t_newest - kFrameLatencyS);
      out.imu_propagation_ms += timer.lap_ms();
      if (status == PropagationStatus::kGap) report(out, Diagnostic::kImuGap);
    }
    propagator_.discard_before(state_.time - kImuHistoryS);
  }
  return out;
}

FeedResult Estimator::feed_camera(const FeatureFrame& frame) {
  FeedResult out;
  if (!config_.camera.enabled) return out;
  if (!initialized_) {
    report(out, Diagnostic::kFrameBeforeInit);
    return out;
  }
  if (!std::isfinite(frame.t_cam) || frame.t_cam + state_.camera_calib.dt_StoI <= state_.time ||
      (!pending_frames_.empty() && frame.t_cam <= pending_frames_.back().t_cam)) {
    report(out, Diagnostic::kFrameInPast);
    return out;
  }
  pending_frames_.push_back(frame);
  if (pending_frames_.size() > kMaxPendingFrames) {
    pending_frames_.pop_front();
    report(out, Diagnostic::kFrameQueueFull);
  }
  process_ready_frames(out);
  return out;
}

// A seeded restart first; else a still window (the fast path); else, when the IMU says the
// vehicle moves, a start in motion.
std::optional<InitialState> Estimator::initial_state() const {
  const std::deque<ImuMeasurement>& samples = propagator_.samples();
  if (recovery_seed_) return motion_initializer_.try_recover(samples, *recovery_seed_);
  if (std::optional<InitialState> still = initializer_.try_initialize(samples)) return still;
  if (samples.empty()) return std::nullopt;
  const double t_end = samples.back().t;
  const ImuWindowStats recent = window_stats(samples, t_end - config_.motion_init.window_s, t_end);
  if (is_still(recent, config_.init)) return std::nullopt;  // still: the static initializer's turn
  return motion_initializer_.try_initialize(samples);
}

void Estimator::try_initialize(FeedResult& out) {
  const std::optional<InitialState> init = initial_state();
  if (!init) return;
  state_ = State();
  state_.time = init->time;
  state_.imu = init->imu;
  state_.imu_fej = init->imu;
  state_.P = init->P;
  add_calibration_variables();
  initialized_ = true;
  init_time_ = init->time;
  recovery_seed_.reset();
  out.updates.push_back(estimate());
  process_ready_frames(out);
}

// The last good estimate, brought to the newest IMU sample before the restart.
RecoverySeed Estimator::recovery_seed() {
  if (propagator_.newest_time() > state_.time) {
    State s = state_;
    if (propagator_.propagate(s, propagator_.newest_time()) != PropagationStatus::kNoData && s.is_finite()) state_ = s;
  }
  RecoverySeed seed;
  seed.time = state_.time;
  seed.imu = state_.imu;
  seed.P = state_.P.topLeftCorner<kImuErrorSize, kImuErrorSize>();
  seed.w_IinI = propagator_.angular_rate(state_.time, state_.imu.b_g);
  if (!seed.w_IinI.allFinite()) seed.w_IinI.setZero();
  return seed;
}

void Estimator::restart() {
  if (initialized_) recovery_seed_ = recovery_seed();  // else: keep the pending seed, if any
  ++reset_count_;
  initialized_ = false;
  state_ = State();
  propagator_ = ImuPropagator(config_.imu, config_.imu_max_gap_s, config_.use_fej);
  features_ = FeatureDatabase();
  lidar_updater_.reset();
  pending_frames_.clear();
  pending_sweeps_.clear();
}

void Estimator::add_calibration_variables() {
  auto add = [&](SensorCalibration& calib, const CalibrationConfig& c) {
    calib.R_StoI = c.R_StoI;
    calib.p_IinS = c.p_IinS;
    calib.dt_StoI = c.dt_StoI;
    auto prior = [&](int size, double sigma) {
      return augment_variable(state_, Eigen::MatrixXd::Zero(size, state_.dimension()),
                              Eigen::MatrixXd::Identity(size, size) * sigma * sigma);
    };
    if (c.estimate_extrinsics) {
      calib.rotation = prior(3, c.sigma_rotation_rad);
      calib.translation = prior(3, c.sigma_translation_m);
    }
    if (c.estimate_time_offset) calib.time_offset = prior(1, c.sigma_time_offset_s);
  };
  if (config_.camera.enabled) add(state_.camera_calib, config_.camera.calibration);
  if (config_.lidar.enabled) add(state_.lidar_calib, config_.lidar.calibration);
}

// Camera frames and LiDAR sweeps in time order (IMU clock): the earliest waiting input is
// processed once the IMU data reach it (a sweep: its last point), later ones wait behind it.
void Estimator::process_ready_frames(FeedResult& out) {
  while (!pending_frames_.empty() || !pending_sweeps_.empty()) {
    const double t_frame = pending_frames_.empty()
                               ? std::numeric_limits<double>::infinity()
                               : pending_frames_.front().t_cam + state_.camera_calib.dt_StoI;
    const double t_sweep = pending_sweeps_.empty() ? std::numeric_limits<double>::infinity()
                                                   : sweep_start_imu(pending_sweeps_.front());
    if (t_frame <= t_sweep) {
      if (t_frame <= state_.time) {
        report(out, Diagnostic::kFrameInPast);
      } else if (propagator_.newest_time() >=
                 t_frame + (config_.lidar.enabled ? kSweepDeliveryLatencyS : 0.0)) {
        process_frame(pending_frames_.front(), out);
      } else {
        return;  // wait for IMU data past the frame
      }
      pending_frames_.pop_front();
    } else {
      if (t_sweep <= state_.time) {
        report(out, Diagnostic::kSweepInPast);
      } else if (propagator_.newest_time() >= sweep_end_imu(pending_sweeps_.front())) {
        process_sweep(pending_sweeps_.front(), out);
      } else {
        return;  // wait for IMU data past the sweep's last point
      }
      pending_sweeps_.pop_front();
    }
  }
}

bool Estimator::zero_velocity_update(FeedResult& out) {
  const ZeroVelocityConfig& z = config_.zero_velocity;
  if (!z.enabled) return false;
  const ImuWindowStats stats = window_stats(propagator_.samples(), state_.time - z.window_s, state_.time);
  if (!is_still(stats, config_.init)) return false;
  const double sigma_rate =
      std::sqrt(config_.imu.gyro_noise_density * config_.imu.gyro_noise_density / z.window_s + 1e-8);
  const LinearizedMeasurement m = zero_velocity_measurement(state_, stats, z.sigma_velocity, sigma_rate);
  if (!passes_chi2(state_, m)) return false;
  ekf_update(state_, m);
  report(out, Diagnostic::kZeroVelocityUpdate);
  return true;
}

void Estimator::process_frame(const FeatureFrame& frame, FeedResult& out) {
  const State backup = state_;
  const double t_imu = frame.t_cam + state_.camera_calib.dt_StoI;
  StageTimer timer;
  const PropagationStatus status = propagator_.propagate(state_, t_imu);
  const double propagation_ms = timer.lap_ms();
  if (status == PropagationStatus::kNoData) {
    report(out, Diagnostic::kFrameNoImu);
    return;
  }
  if (status == PropagationStatus::kTargetInPast) {
    report(out, Diagnostic::kFrameInPast);
    return;
  }
  if (status == PropagationStatus::kGap) report(out, Diagnostic::kImuGap);

  VisualUpdateStats stats;
  if (!zero_velocity_update(out)) {
    const Eigen::Vector3d w_inI = propagator_.angular_rate(state_.time, state_.imu.b_g);
    augment_clone(state_, state_.camera_clones, state_.camera_calib, frame.t_cam, w_inI,
                  config_.camera.time_offset_model);
    for (const auto& [id, uv] : frame.features) {
      FeatureObservation obs;
      obs.t = frame.t_cam;
      obs.camera_id = frame.camera_id;
      obs.uv_norm = uv;
      features_.add(id, obs);
    }
    if (frame.features.empty()) report(out, Diagnostic::kFrameNoFeatures);
    stats = visual_update(state_, features_, frame.t_cam, visual_options_);
  }
  if (!state_.is_finite()) {
    state_ = backup;
    report(out, Diagnostic::kNumericalFailure);
    return;
  }
  stats.propagation_ms = propagation_ms;
  stats.t_cam = frame.t_cam;
  out.updates.push_back(estimate());
  out.visual.push_back(stats);
}

PoseEstimate Estimator::estimate() const {
  PoseEstimate e;
  e.t = state_.time;
  e.R_ItoG = state_.imu.R_ItoG;
  e.p_IinG = state_.imu.p_IinG;
  e.v_IinG = state_.imu.v_IinG;
  e.covariance = state_.imu_pose_covariance();
  return e;
}

std::optional<PoseEstimate> Estimator::latest() const {
  if (!initialized_) return std::nullopt;
  return estimate();
}

std::optional<PoseEstimate> Estimator::imu_rate_pose() const {
  if (!initialized_) return std::nullopt;
  ImuState x;
  const double t1 = propagator_.newest_time();
  if (!propagator_.predict(state_.imu, state_.time, t1, x)) return estimate();
  PoseEstimate e = estimate();
  e.t = std::max(t1, state_.time);
  e.R_ItoG = x.R_ItoG;
  e.p_IinG = x.p_IinG;
  e.v_IinG = x.v_IinG;
  return e;  // covariance: the latest filter covariance (not propagated)
}

}  // namespace licd::estimator
