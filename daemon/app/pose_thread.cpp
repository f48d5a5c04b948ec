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
                       SensorHealth& health)
    : config_(config),
      estimator_config_(estimator_config),
      queues_(queues),
      snapshots_(snapshots),
      channel_(channel),
      health_(health),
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
  const std::string rt_error = apply_thread_realtime("poses", config_.realtime.estimator);
  if (!rt_error.empty()) log_line(LogPriority::kWarning, rt_error);
  for (;;) {
    const std::uint32_t seen = queues_.pose_wake.ticket();
    bool progressed = false;
    Queued<ImuSample> s;
    while (queues_.imu_poses.pop(s)) {
      on_sample(s);
      progressed = true;
    }
    if (stop_.load(std::memory_order_acquire) && (!drain_.load(std::memory_order_acquire) || !progressed)) break;
    if (!progressed) queues_.pose_wake.wait(seen);
  }
}

void PoseThread::on_sample(const Queued<ImuSample>& s) {
  const std::uint64_t version = snapshots_.version();
  const std::optional<FilterSnapshot> snap = snapshots_.load();
  const std::int64_t timeout_ns = static_cast<std::int64_t>(config_.sensor_timeout_s * 1e9);
  if (last_ns_ != INT64_MIN && s.value.stamp.host_ns - last_ns_ > timeout_ns) {
    // The estimator thread re-initializes on the same gap: wait for its new filter.
    propagator_ = estimator::ImuPropagator(estimator_config_.imu, estimator_config_.imu_max_gap_s, false);
    resume_t_ = s.value.stamp.seconds();
  }
  last_ns_ = std::max(last_ns_, s.value.stamp.host_ns);
  if (!propagator_.feed({s.value.stamp.seconds(), s.value.w_m, s.value.a_m})) return;
  if (!snap || !snap->initialized) return;
  if (resume_t_) {
    // Not the reset_counter seen at the gap: the estimator thread may have reached the gap (and
    // bumped it) first. The old filter never sees a sample after the gap (it ends more than the
    // timeout before it), the new one only those: its time tells them apart in either order.
    if (snap->t < *resume_t_ - 0.5 * config_.sensor_timeout_s) return;
    resume_t_.reset();
  }
  publish(*snap, version != snapshot_version_, s);
  snapshot_version_ = version;
  propagator_.discard_before(std::min(snap->t, t_last_) - kImuHistoryS);
}

void PoseThread::publish(const FilterSnapshot& snap, bool new_snapshot, const Queued<ImuSample>& s) {
  const estimator::ImuState x0 = imu_state(snap);
  if (new_snapshot || t_last_ < snap.t) {
    x_last_ = x0;
    t_last_ = snap.t;
  }
  const double t_newest = propagator_.newest_time();
  estimator::ImuState x = x_last_;
  if (t_newest > t_last_ && propagator_.predict(x_last_, t_last_, t_newest, x)) {
    x_last_ = x;
    t_last_ = t_newest;
  }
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
  rec.status = health_.status(enabled_mask_, now);
  rec.sensors = static_cast<std::uint8_t>(kSensorImu | (snap.lidar_updates != lidar_seen_ ? kSensorLidar : 0) |
                                          (snap.camera_updates != camera_seen_ ? kSensorCamera : 0));
  lidar_seen_ = snap.lidar_updates;
  camera_seen_ = snap.camera_updates;
  rec.reset_counter = snap.reset_counter;
  rec.ingest_ns = s.ingest_ns;
  channel_.publish(rec);
  imu_to_pose_.add(monotonic_now_ns() - s.ingest_ns);
  poses_published_.fetch_add(1, std::memory_order_relaxed);
}

void PoseThread::register_status(StatusBoard& board) {
  board.add_counter("poses", "published", &poses_published_);
  register_latency_status(board, "latency.imu_to_pose", &imu_to_pose_);
}

}  // namespace licd::daemon
