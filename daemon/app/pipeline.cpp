#include "pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "licd/daemon/realtime.hpp"
#include "licd/drivers/recording/trajectory_io.hpp"

namespace licd::daemon {

namespace {

void store_max(std::atomic<std::uint64_t>& a, std::uint64_t v) {
  if (v > a.load(std::memory_order_relaxed)) a.store(v, std::memory_order_relaxed);
}

bool is_finite(const estimator::State& s) {
  return s.imu.p_IinG.allFinite() && s.imu.R_ItoG.allFinite() && s.imu.v_IinG.allFinite() && s.P.allFinite();
}

template <std::size_t N, typename M>
void copy_to(std::array<double, N>& dst, const M& m) {
  static_assert(N == static_cast<std::size_t>(M::SizeAtCompileTime));
  Eigen::Map<Eigen::Matrix<double, M::RowsAtCompileTime, M::ColsAtCompileTime>>(dst.data()) = m;
}

template <typename T>
std::uint64_t order_of(const std::optional<Queued<T>>& head) {
  return head ? head->order : UINT64_MAX;
}

}  // namespace

EstimatorLoop::EstimatorLoop(const DaemonConfig& config, estimator::EstimatorConfig estimator_config,
                             SensorQueues& queues, SnapshotChannel& snapshots, Heartbeat& heartbeat,
                             const std::string& trajectory_out)
    : config_(config),
      estimator_config_(std::move(estimator_config)),
      queues_(queues),
      snapshots_(snapshots),
      heartbeat_(heartbeat),
      estimator_(std::make_unique<estimator::Estimator>(estimator_config_)),
      health_monitor_(config.health) {
  if (!trajectory_out.empty()) {
    trajectory_.open(trajectory_out);
    if (!trajectory_) throw std::runtime_error("cannot write " + trajectory_out);
  }
}

EstimatorLoop::~EstimatorLoop() { stop(false); }

void EstimatorLoop::start() { thread_ = std::thread([this] { run(); }); }

void EstimatorLoop::stop(bool drain) {
  drain_.store(drain, std::memory_order_release);
  stop_.store(true, std::memory_order_release);
  queues_.wake();
  if (thread_.joinable()) thread_.join();
}

void EstimatorLoop::run() {
  apply_thread_realtime_or_warn("estimator", config_.realtime.estimator);
  for (;;) {
    const std::uint32_t seen = queues_.estimator_wake.ticket();
    heartbeat_.beat(monotonic_now_ns());
    const bool progressed = step();
    if (stop_.load(std::memory_order_acquire) && (!drain_.load(std::memory_order_acquire) || !progressed)) break;
    // The producers bump the ticket after each push; the main thread bumps it periodically so
    // the heartbeat keeps beating while every sensor is silent.
    if (!progressed) queues_.estimator_wake.wait(seen);
  }
  if (trajectory_.is_open()) trajectory_.flush();
}

// A bounded batch, so that the heartbeat beats under a flood too.
bool EstimatorLoop::step() {
  bool progressed = false;
  for (int n = 0; n < 512 && feed_next(); ++n) progressed = true;
  return progressed;
}

// The queued item that arrived first goes first: in a --fast replay the same feeding order as
// lic-replay's single thread; live, what the drivers delivered in the order they delivered it.
bool EstimatorLoop::feed_next() {
  if (!imu_head_) {
    Queued<ImuSample> s;
    if (queues_.imu.pop(s)) imu_head_ = std::move(s);
  }
  if (!sweep_head_) {
    Queued<LidarSweep> s;
    if (queues_.lidar.pop(s)) sweep_head_ = std::move(s);
  }
  if (!frame_head_) {
    Queued<estimator::FeatureFrame> f;
    if (queues_.features.pop(f)) frame_head_ = std::move(f);
  }
  const std::uint64_t o_imu = order_of(imu_head_), o_sweep = order_of(sweep_head_), o_frame = order_of(frame_head_);
  if (o_imu == UINT64_MAX && o_sweep == UINT64_MAX && o_frame == UINT64_MAX) return false;
  if (o_imu < o_sweep && o_imu < o_frame) {
    feed_imu(*imu_head_);
    imu_head_.reset();
  } else if (o_sweep < o_frame) {
    feed_sweep(*sweep_head_);
    sweep_head_.reset();
    publish_snapshot();
  } else {
    const std::int64_t t0 = monotonic_now_ns();
    health_monitor_.on_frame(frame_head_->value.t_cam, static_cast<int>(frame_head_->value.features.size()));
    record(estimator_->feed_camera(frame_head_->value), t0);
    counters_.frames_fed.fetch_add(1, std::memory_order_relaxed);
    frame_head_.reset();
    publish_snapshot();
  }
  return true;
}

// A sweep that starts before the previous one has half finished cannot come from one sensor
// (a duplicate, an older copy interleaved, a second sensor): not fused, reported.
void EstimatorLoop::feed_sweep(const Queued<LidarSweep>& s) {
  const double t_start = s.value.stamp.seconds();
  double span = 0;
  for (const LidarPoint& p : s.value.points) span = std::max(span, static_cast<double>(p.time_offset_s));
  if (!sweep_order_.accept(t_start, span)) {
    counters_.sweeps_rejected_order.fetch_add(1, std::memory_order_relaxed);
    health_monitor_.on_sensor_fault(kSensorLidar, HealthCause::kLidarExcessRate, estimator_->state().time);
    return;
  }
  const std::int64_t t0 = monotonic_now_ns();
  record(estimator_->feed_lidar(s.value), t0);
  counters_.sweeps_fed.fetch_add(1, std::memory_order_relaxed);
}

void EstimatorLoop::feed_imu(const Queued<ImuSample>& s) {
  const std::int64_t timeout_ns = static_cast<std::int64_t>(config_.sensor_timeout_s * 1e9);
  if (last_imu_ns_ != INT64_MIN && s.value.stamp.host_ns - last_imu_ns_ > timeout_ns) {
    reinitialize(false, HealthCause::kSensorSilent);
  }
  last_imu_ns_ = std::max(last_imu_ns_, s.value.stamp.host_ns);
  const std::int64_t t0 = monotonic_now_ns();
  const estimator::FeedResult r = estimator_->feed_imu(s.value);
  counters_.imu_fed.fetch_add(1, std::memory_order_relaxed);
  record(r, t0);
  sync_reset_counter();  // the estimator restarts by itself after an IMU gap
  initialized_.store(estimator_->initialized(), std::memory_order_release);
  if (estimator_->initialized() && !is_finite(estimator_->state())) {
    reinitialize(true, HealthCause::kNonFinite);  // last line of defence
  }
  publish_snapshot();
}

// Only when the filter moved (an update, a propagation, an initialization): a few hundred
// bytes through the seqlock.
void EstimatorLoop::publish_snapshot() {
  const estimator::State& st = estimator_->state();
  const bool init = estimator_->initialized();
  if (st.time == snapshot_t_ && init == snapshot_initialized_) return;
  snapshot_t_ = st.time;
  snapshot_initialized_ = init;
  FilterSnapshot snap;
  snap.initialized = init;
  snap.reset_counter = reset_counter_;
  snap.reset_cause = reset_cause_;
  snap.filter_health = health_monitor_.finding(st.time);
  snap.lidar_update_t = lidar_update_t_;
  snap.camera_update_t = camera_update_t_;
  if (init) {
    const std::optional<estimator::PoseEstimate> latest = estimator_->latest();
    snap.t = st.time;
    copy_to(snap.R_ItoG, st.imu.R_ItoG);
    copy_to(snap.p_IinG, st.imu.p_IinG);
    copy_to(snap.v_IinG, st.imu.v_IinG);
    copy_to(snap.b_g, st.imu.b_g);
    copy_to(snap.b_a, st.imu.b_a);
    if (latest) copy_to(snap.covariance, latest->covariance);
  }
  snapshots_.store(snap);
  counters_.snapshots.fetch_add(1, std::memory_order_relaxed);
}

// In motion, continuing the world frame (the estimator seeds the new filter with its last
// estimate); from scratch when that estimate is not finite. `why` is what the health machine
// reports while recovering.
void EstimatorLoop::reinitialize(bool from_scratch, HealthCause why) {
  reset_cause_ = why;
  if (from_scratch) {
    resets_before_ += estimator_->reset_count() + 1;
    estimator_ = std::make_unique<estimator::Estimator>(estimator_config_);
  } else {
    estimator_->restart();
  }
  sync_reset_counter();
}

// The estimator also restarts by itself after an IMU gap: reset_cause_ then stays that of
// the last reinitialize() (kSensorSilent unless a non-finite estimate started it).
void EstimatorLoop::sync_reset_counter() {
  const std::uint64_t resets = resets_before_ + estimator_->reset_count();
  if (resets == counters_.resets.load(std::memory_order_relaxed)) return;
  counters_.resets.store(resets, std::memory_order_relaxed);
  reset_counter_ = static_cast<std::uint8_t>(resets);  // wraps, as the records' field
  health_monitor_ = FilterHealthMonitor(config_.health);
  initialized_.store(false, std::memory_order_release);
  snapshot_t_ = -1e300;
  lidar_update_t_ = camera_update_t_ = -std::numeric_limits<double>::infinity();
  publish_snapshot();  // the pose thread stops until the new filter has initialized
  log_line(LogPriority::kWarning, std::string("estimator: re-initializing in motion (") +
                                      std::string(to_string(reset_cause_)) + ")");
}

// The filter monitors see every update (docs/health.md).
void EstimatorLoop::watch_health(const estimator::FeedResult& r) {
  const double t = estimator_->state().time;
  for (const auto& s : r.lidar) {
    if (!s.processed) continue;
    const int candidates = s.msckf_candidates + s.slam_planes_used + s.slam_rejected_chi2;
    health_monitor_.on_update(kSensorLidar, t, candidates, s.msckf_rejected_chi2 + s.slam_rejected_chi2);
    health_monitor_.on_lidar_degeneracy(t, s.unmeasured_inG);
  }
  for (const auto& v : r.visual) {
    const int candidates = v.msckf.candidates + v.slam.candidates;
    health_monitor_.on_update(kSensorCamera, t, candidates, v.msckf.rejected_chi2 + v.slam.rejected_chi2);
  }
  const std::int64_t fault_ns = queues_.camera_fault_host_ns.load(std::memory_order_relaxed);
  if (fault_ns != camera_fault_seen_ns_) {
    camera_fault_seen_ns_ = fault_ns;
    const auto cause = static_cast<HealthCause>(queues_.camera_fault.load(std::memory_order_acquire));
    health_monitor_.on_sensor_fault(kSensorCamera, cause, nanoseconds_to_seconds(fault_ns));
  }
  if (r.updates.empty() || !estimator_->initialized()) return;
  const estimator::State& st = estimator_->state();
  const estimator::PoseEstimate& e = r.updates.back();
  health_monitor_.on_state(t, st.imu.v_IinG, st.imu.b_a, st.imu.b_g, e.covariance.bottomRightCorner<3, 3>());
}

void EstimatorLoop::record(const estimator::FeedResult& r, std::int64_t t0_ns) {
  watch_health(r);
  // Contributed: a processed sweep, a frame with measurement rows applied; at the filter's
  // time after the feed (that of its last update, the sweep's / frame's clone).
  if (!r.lidar.empty()) {
    counters_.lidar_updates.fetch_add(r.lidar.size(), std::memory_order_relaxed);
    const bool any = std::any_of(r.lidar.begin(), r.lidar.end(), [](const auto& s) { return s.processed; });
    if (any) lidar_update_t_ = estimator_->state().time;
  }
  if (!r.visual.empty()) {
    counters_.camera_updates.fetch_add(r.visual.size(), std::memory_order_relaxed);
    const bool any = std::any_of(r.visual.begin(), r.visual.end(),
                                 [](const auto& s) { return s.msckf.rows + s.slam.rows > 0; });
    if (any) camera_update_t_ = estimator_->state().time;
  }
  if (r.updates.empty()) return;
  const auto us = static_cast<std::uint64_t>((monotonic_now_ns() - t0_ns) / 1000);
  counters_.last_update_us.store(us, std::memory_order_relaxed);
  store_max(counters_.max_update_us, us);
  counters_.updates.fetch_add(r.updates.size(), std::memory_order_relaxed);
  if (!trajectory_.is_open()) return;
  for (const auto& e : r.updates) {
    recording::StampedPose pose;
    pose.t = e.t;
    pose.p_IinG = e.p_IinG;
    pose.q_ItoG = Eigen::Quaterniond(e.R_ItoG).normalized();
    recording::write_tum_line(trajectory_, pose);
  }
}

void EstimatorLoop::register_status(StatusBoard& board) {
  board.add_counter("estimator", "imu_fed", &counters_.imu_fed);
  board.add_counter("estimator", "sweeps_fed", &counters_.sweeps_fed);
  board.add_counter("estimator", "frames_fed", &counters_.frames_fed);
  board.add_counter("estimator", "updates", &counters_.updates);
  board.add_counter("estimator", "lidar_updates", &counters_.lidar_updates);
  board.add_counter("estimator", "camera_updates", &counters_.camera_updates);
  board.add_counter("estimator", "snapshots", &counters_.snapshots);
  board.add_counter("estimator", "resets", &counters_.resets);
  board.add_counter("estimator", "sweeps_rejected_order", &counters_.sweeps_rejected_order);
  board.add_counter("estimator", "last_update_us", &counters_.last_update_us);
  board.add_counter("estimator", "max_update_us", &counters_.max_update_us);
  board.add_text("estimator", "state", [this] { return std::string(initialized() ? "tracking" : "initializing"); });
}

}  // namespace licd::daemon
