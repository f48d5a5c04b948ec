#include "pipeline.hpp"

#include <chrono>
#include <stdexcept>

#include "licd/daemon/realtime.hpp"
#include "licd/tools/trajectory_io.hpp"

namespace licd::daemon {

namespace {

std::uint8_t enabled_sensors(const DaemonConfig& c) {
  return static_cast<std::uint8_t>((c.imu.enabled ? kSensorImu : 0) | (c.lidar.enabled ? kSensorLidar : 0) |
                                   (c.camera.enabled ? kSensorCamera : 0));
}

void store_max(std::atomic<std::uint64_t>& a, std::uint64_t v) {
  if (v > a.load(std::memory_order_relaxed)) a.store(v, std::memory_order_relaxed);
}

bool is_finite(const estimator::PoseEstimate& p) {
  return p.p_IinG.allFinite() && p.R_ItoG.allFinite() && p.v_IinG.allFinite() && p.covariance.allFinite();
}

template <typename T>
std::uint64_t order_of(const std::optional<Queued<T>>& head) {
  return head ? head->order : UINT64_MAX;
}

}  // namespace

EstimatorLoop::EstimatorLoop(const DaemonConfig& config, estimator::EstimatorConfig estimator_config,
                             SensorQueues& queues, PoseChannel& channel, SensorHealth& health, Heartbeat& heartbeat,
                             const std::string& trajectory_out)
    : config_(config),
      estimator_config_(std::move(estimator_config)),
      queues_(queues),
      channel_(channel),
      health_(health),
      heartbeat_(heartbeat),
      estimator_(std::make_unique<estimator::Estimator>(estimator_config_)),
      enabled_mask_(enabled_sensors(config)) {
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
  const std::string rt_error = apply_thread_realtime("estimator", config_.realtime.estimator);
  if (!rt_error.empty()) log_line(LogPriority::kWarning, rt_error);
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
    const std::int64_t t0 = monotonic_now_ns();
    record(estimator_->feed_lidar(sweep_head_->value), t0);
    counters_.sweeps_fed.fetch_add(1, std::memory_order_relaxed);
    sweep_head_.reset();
  } else {
    const std::int64_t t0 = monotonic_now_ns();
    record(estimator_->feed_camera(frame_head_->value), t0);
    counters_.frames_fed.fetch_add(1, std::memory_order_relaxed);
    frame_head_.reset();
  }
  return true;
}

void EstimatorLoop::feed_imu(const Queued<ImuSample>& s) {
  const std::int64_t timeout_ns = static_cast<std::int64_t>(config_.sensor_timeout_s * 1e9);
  if (last_imu_ns_ != INT64_MIN && s.value.stamp.host_ns - last_imu_ns_ > timeout_ns) reinitialize();
  last_imu_ns_ = std::max(last_imu_ns_, s.value.stamp.host_ns);
  const std::int64_t t0 = monotonic_now_ns();
  const estimator::FeedResult r = estimator_->feed_imu(s.value);
  counters_.imu_fed.fetch_add(1, std::memory_order_relaxed);
  record(r, t0);
  initialized_.store(estimator_->initialized(), std::memory_order_release);
  auto pose = estimator_->imu_rate_pose();
  if (pose && !is_finite(*pose)) {
    reinitialize();  // the facade guards its state; this is the last line of defence
    return;
  }
  if (pose) publish(*pose, s);
}

// A new filter from scratch: it initializes again from the IMU (static or moving, per config).
void EstimatorLoop::reinitialize() {
  estimator_ = std::make_unique<estimator::Estimator>(estimator_config_);
  ++reset_counter_;
  counters_.resets.fetch_add(1, std::memory_order_relaxed);
  initialized_.store(false, std::memory_order_release);
  log_line(LogPriority::kWarning, "estimator: re-initializing (IMU gap or non-finite estimate)");
}

void EstimatorLoop::record(const estimator::FeedResult& r, std::int64_t t0_ns) {
  if (!r.lidar.empty()) {
    contributed_ |= kSensorLidar;
    counters_.lidar_updates.fetch_add(r.lidar.size(), std::memory_order_relaxed);
  }
  if (!r.visual.empty()) {
    contributed_ |= kSensorCamera;
    counters_.camera_updates.fetch_add(r.visual.size(), std::memory_order_relaxed);
  }
  if (r.updates.empty()) return;
  const auto us = static_cast<std::uint64_t>((monotonic_now_ns() - t0_ns) / 1000);
  counters_.last_update_us.store(us, std::memory_order_relaxed);
  store_max(counters_.max_update_us, us);
  counters_.updates.fetch_add(r.updates.size(), std::memory_order_relaxed);
  if (!trajectory_.is_open()) return;
  for (const auto& e : r.updates) {
    tools::StampedPose pose;
    pose.t = e.t;
    pose.p_IinG = e.p_IinG;
    pose.q_ItoG = Eigen::Quaterniond(e.R_ItoG).normalized();
    tools::write_tum_line(trajectory_, pose);
  }
}

void EstimatorLoop::publish(const estimator::PoseEstimate& pose, const Queued<ImuSample>& s) {
  const std::int64_t now = monotonic_now_ns();
  PoseRecord rec;
  rec.sequence = sequence_++;
  rec.monotonic_ns = static_cast<std::int64_t>(pose.t * 1e9 + (pose.t >= 0 ? 0.5 : -0.5));
  rec.utc_ns = realtime_now_ns() - (now - rec.monotonic_ns);
  Eigen::Map<Eigen::Vector3d>(rec.p_IinG.data()) = pose.p_IinG;
  set_q_ItoG(rec, Eigen::Quaterniond(pose.R_ItoG).normalized());
  Eigen::Map<Eigen::Vector3d>(rec.v_IinG.data()) = pose.v_IinG;
  Eigen::Map<Eigen::Vector3d>(rec.w_inI.data()) = s.value.w_m - estimator_->state().imu.b_g;
  pose_covariance(rec) = pose.covariance;  // (orientation, position): the record's order too
  rec.status = estimator_->initialized() ? health_.status(enabled_mask_, now) : TrackingStatus::kInitializing;
  rec.sensors = static_cast<std::uint8_t>(kSensorImu | contributed_);
  rec.reset_counter = reset_counter_;
  rec.ingest_ns = s.ingest_ns;
  contributed_ = 0;
  channel_.publish(rec);
  counters_.imu_to_pose.add(monotonic_now_ns() - s.ingest_ns);
  counters_.poses_published.fetch_add(1, std::memory_order_relaxed);
}

void EstimatorLoop::register_status(StatusBoard& board) {
  board.add_counter("estimator", "imu_fed", &counters_.imu_fed);
  board.add_counter("estimator", "sweeps_fed", &counters_.sweeps_fed);
  board.add_counter("estimator", "frames_fed", &counters_.frames_fed);
  board.add_counter("estimator", "updates", &counters_.updates);
  board.add_counter("estimator", "lidar_updates", &counters_.lidar_updates);
  board.add_counter("estimator", "camera_updates", &counters_.camera_updates);
  board.add_counter("estimator", "poses_published", &counters_.poses_published);
  board.add_counter("estimator", "resets", &counters_.resets);
  board.add_counter("estimator", "last_update_us", &counters_.last_update_us);
  board.add_counter("estimator", "max_update_us", &counters_.max_update_us);
  const LatencyHistogram* h = &counters_.imu_to_pose;
  board.add_number("latency.imu_to_pose", "samples", [h] { return static_cast<double>(h->count()); });
  board.add_number("latency.imu_to_pose", "p50_us", [h] { return h->quantile_us(0.5); });
  board.add_number("latency.imu_to_pose", "p99_us", [h] { return h->quantile_us(0.99); });
  board.add_number("latency.imu_to_pose", "max_us", [h] { return h->max_us(); });
  board.add_text("estimator", "state", [this] { return std::string(initialized() ? "tracking" : "initializing"); });
}

}  // namespace licd::daemon
