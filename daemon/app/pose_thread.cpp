#include "pose_thread.hpp"

#include "licd/daemon/log.hpp"
#include "licd/daemon/realtime.hpp"

namespace licd::daemon {

namespace {

constexpr double kImuHistoryS = 2.0;  // kept behind the snapshot (the filter lags <= ~1 s)

std::uint8_t enabled_sensors(const DaemonConfig& c) {
  return static_cast<std::uint8_t>((c.imu.enabled ? kSensorImu : 0) | (c.lidar.enabled ? kSensorLidar : 0) |
                                   (c.camera.enabled ? kSensorCamera : 0));
}

estimator::ImuState imu_state(const FilterSnapshot& s) {
  estimator::ImuState x;
  x.R_ItoG = Eigen::Map<const Eigen::Matrix3d>(s.R_ItoG.data());
  x.p_IinG = Eigen::Map<const Eigen::Vector3d>(s.p_IinG.data());
  x.v_IinG = Eigen::Map<const Eigen::Vector3d>(s.v_IinG.data());
  x.b_g = Eigen::Map<const Eigen::Vector3d>(s.b_g.data());
  x.b_a = Eigen::Map<const Eigen::Vector3d>(s.b_a.data());
  return x;
}

}  // namespace

PoseThread::PoseThread(const DaemonConfig& config, const estimator::EstimatorConfig& estimator_config,
                       SensorQueues& queues, const SnapshotChannel& snapshots, PoseChannel& channel,
                       PoseOutputs& outputs, SensorHealth& health)
    : config_(config),
      estimator_config_(estimator_config),
      queues_(queues),
      snapshots_(snapshots),
      channel_(channel),
      outputs_(outputs),
      health_(health),
      health_machine_(config.health),
      propagator_(estimator_config_.imu, estimator_config_.imu_max_gap_s, false),
      enabled_mask_(enabled_sensors(config)) {}

PoseThread::~PoseThread() { stop(false); }

void PoseThread::start() { thread_ = std::thread([this] { run(); }); }

void PoseThread::stop(bool drain) {
  drain_.store(drain, std::memory_order_release);
  stop_.store(true, std::memory_order_release);
  queues_.pose_wake.wake();
  if (thread_.joinable()) thread_.join();
}

void PoseThread::run() {
  apply_thread_realtime_or_warn("poses", config_.realtime.poses);
  for (;;) {
    const std::uint32_t seen = queues_.pose_wake.ticket();
    const bool progressed = drain_batch();
    if (stop_.load(std::memory_order_acquire) && (!drain_.load(std::memory_order_acquire) || !progressed)) break;
    if (!progressed) queues_.pose_wake.wait(seen);
  }
}

// Up to kMaxBatch queued samples, a record for each; only the newest record is sent. Normally
// the batch is one sample (this thread wakes on every push).
bool PoseThread::drain_batch() {
  std::size_t taken = 0, records = 0;
  std::optional<PoseRecord> newest;
  Queued<ImuSample> s;
  while (taken < kMaxBatch && queues_.imu_poses.pop(s)) {
    ++taken;
    if (auto rec = on_sample(s)) {
      newest = *rec;
      batch_ingest_ns_[records++] = s.ingest_ns;
    }
  }
  if (newest) send(*newest, records);
  return taken > 0;
}

// Latency of every sample of the batch: its ingest to the datagram that carries it.
void PoseThread::send(const PoseRecord& rec, std::size_t samples) {
  channel_.publish(rec);
  const std::int64_t published_ns = monotonic_now_ns();
  outputs_.publish(rec, published_ns);
  const std::int64_t sent_ns = monotonic_now_ns();
  for (std::size_t i = 0; i < samples; ++i) {
    imu_to_pose_.add(published_ns - batch_ingest_ns_[i]);
    imu_to_send_.add(sent_ns - batch_ingest_ns_[i]);
  }
  coalesced_.fetch_add(samples - 1, std::memory_order_relaxed);
}

// The newest complete snapshot; the previous one while the estimator thread is writing.
const std::optional<FilterSnapshot>& PoseThread::snapshot() {
  const std::uint64_t version = snapshots_.version();  // floor: a write in progress is not counted
  if (version != snap_version_ || !snap_) {
    if (auto fresh = snapshots_.try_load()) {
      snap_ = *fresh;
      snap_version_ = version;
    }
  }
  return snap_;
}

std::optional<PoseRecord> PoseThread::on_sample(const Queued<ImuSample>& s) {
  const std::optional<FilterSnapshot>& snap = snapshot();
  const std::int64_t timeout_ns = static_cast<std::int64_t>(config_.sensor_timeout_s * 1e9);
  if (last_ns_ != INT64_MIN && s.value.stamp.host_ns - last_ns_ > timeout_ns) {
    // The estimator thread re-initializes on the same gap: wait for its new filter.
    propagator_ = estimator::ImuPropagator(estimator_config_.imu, estimator_config_.imu_max_gap_s, false);
    resume_t_ = s.value.stamp.seconds();
  }
  last_ns_ = std::max(last_ns_, s.value.stamp.host_ns);
  if (!propagator_.feed({s.value.stamp.seconds(), s.value.w_m, s.value.a_m})) return std::nullopt;
  if (!snap || !snap->initialized) return std::nullopt;
  if (resume_t_) {
    // Not the reset_counter seen at the gap: the estimator thread may have reached the gap (and
    // bumped it) first. The old filter never sees a sample after the gap (it ends more than the
    // timeout before it), the new one only those: its time tells them apart in either order.
    if (snap->t < *resume_t_ - 0.5 * config_.sensor_timeout_s) return std::nullopt;
    resume_t_.reset();
  }
  const PoseRecord rec = make_record(*snap, snap_version_ != snapshot_version_, s);
  snapshot_version_ = snap_version_;
  propagator_.discard_before(std::min(snap->t, t_last_) - kImuHistoryS);
  return rec;
}

// The last prediction moved to the newest sample (normally one IMU interval; ImuPropagator's
// prediction allocates nothing).
void PoseThread::advance_to_newest() {
  const auto& samples = propagator_.samples();
  if (samples.empty() || samples.back().t <= t_last_) return;
  estimator::ImuState x;
  if (propagator_.predict(x_last_, t_last_, samples.back().t, x)) {
    x_last_ = x;
    t_last_ = samples.back().t;
  }
}

PoseRecord PoseThread::make_record(const FilterSnapshot& snap, bool new_snapshot, const Queued<ImuSample>& s) {
  const estimator::ImuState x0 = imu_state(snap);
  if (new_snapshot || t_last_ < snap.t) {
    x_last_ = x0;
    t_last_ = snap.t;
  }
  advance_to_newest();
  const estimator::ImuState& x = x_last_;
  const double t = t_last_;  // the filter's own time when it is ahead of this sample
  const std::int64_t now = monotonic_now_ns();
  PoseRecord rec;
  rec.sequence = sequence_++;
  rec.monotonic_ns = static_cast<std::int64_t>(t * 1e9 + (t >= 0 ? 0.5 : -0.5));
  rec.utc_ns = realtime_now_ns() - (now - rec.monotonic_ns);
  Eigen::Map<Eigen::Vector3d>(rec.p_IinG.data()) = x.p_IinG;
  set_q_ItoG(rec, Eigen::Quaterniond(x.R_ItoG).normalized());
  Eigen::Map<Eigen::Vector3d>(rec.v_IinG.data()) = x.v_IinG;
  Eigen::Map<Eigen::Vector3d>(rec.w_inI.data()) = s.value.w_m - x0.b_g;
  // The latest filter covariance, not propagated (as Estimator::imu_rate_pose).
  pose_covariance(rec) = Eigen::Map<const Eigen::Matrix<double, 6, 6>>(snap.covariance.data());
  rec.sensors = contributing_sensors(t, snap.lidar_update_t, snap.camera_update_t, config_.contribution_window_s);
  HealthInputs in;
  in.t = t;
  in.initialized = snap.initialized;
  in.reset_counter = snap.reset_counter;
  in.reset_cause = snap.reset_cause;
  in.enabled = enabled_mask_;
  in.alive = health_.alive_mask(now);
  in.contributing = rec.sensors;
  in.filter = snap.filter_health;
  in.finite = x.p_IinG.allFinite() && x.v_IinG.allFinite() && x.R_ItoG.allFinite();
  set_health(rec, health_machine_.update(in));
  rec = to_body_frame(rec, config_.output_frame);  // identity: unchanged
  rec.reset_counter = snap.reset_counter;
  rec.ingest_ns = s.ingest_ns;
  poses_published_.fetch_add(1, std::memory_order_relaxed);
  return rec;
}

void PoseThread::register_status(StatusBoard& board) {
  board.add_counter("poses", "published", &poses_published_);
  board.add_counter("poses", "coalesced", &coalesced_);
  register_latency_status(board, "latency.imu_to_pose", &imu_to_pose_);
  register_latency_status(board, "latency.imu_to_send", &imu_to_send_);
}

}  // namespace licd::daemon
