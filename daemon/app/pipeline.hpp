#pragma once
// The daemon's data path between the driver threads and the outputs (the threaded form of
// licd::pipeline, the stages lic-replay runs in one thread):
//   SensorQueues   one SPSC queue per producer: IMU samples, LiDAR sweeps, camera images (driver
//                  -> camera thread), feature frames (camera thread -> estimator). Every item
//                  carries an arrival order (one counter over all producers) and the instant it
//                  entered the daemon. Producers bump a wake ticket after each push (a futex
//                  wake; never blocks a driver).
//   EstimatorLoop  the estimator thread: takes the queued items in arrival order (the head
//                  with the smallest order first; an empty queue is not waited for), feeds the
//                  Estimator (which itself holds sweeps and frames until the IMU covers them),
//                  and publishes a FilterSnapshot (seqlock) whenever the filter changed.
//   PoseThread     (pose_thread.hpp) the IMU-rate poses: its own copy of the IMU stream,
//                  propagated from the newest snapshot, so poses keep flowing while an update
//                  runs on the estimator thread.
// Re-initialization: when the IMU stream has a gap longer than status.sensor_timeout_s (the
// IMU was lost: nothing propagates across it) the estimator restarts in motion, seeded by its
// last estimate (same world frame; Estimator::restart, which the estimator also does by itself
// after an IMU gap longer than init.recovery_gap_s, as in lic-replay); a non-finite pose (last
// line of defence) starts a new Estimator from scratch. Each bumps the records' reset_counter;
// the status is initializing until the filter runs again.
#include <atomic>
#include <cstdint>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "licd/core/estimator/estimator.hpp"
#include "licd/core/measurements.hpp"
#include "licd/daemon/daemon_config.hpp"
#include "licd/daemon/health.hpp"
#include "licd/daemon/latency_histogram.hpp"
#include "licd/daemon/latest_pose.hpp"
#include "licd/daemon/log.hpp"
#include "licd/daemon/pose_outputs.hpp"
#include "licd/daemon/sensor_health.hpp"
#include "licd/daemon/sensor_queue.hpp"
#include "licd/daemon/status_board.hpp"
#include "licd/daemon/systemd_notify.hpp"

namespace licd::daemon {

template <typename T>
struct Queued {
  T value{};
  std::uint64_t order = 0;     // arrival order over all producers
  std::int64_t ingest_ns = 0;  // CLOCK_MONOTONIC when it entered the daemon
};

// A futex ticket: producers wake(), the consumer waits for a change.
class WakeTicket {
 public:
  void wake() {
    ticket_.fetch_add(1, std::memory_order_release);
    ticket_.notify_all();
  }
  std::uint32_t ticket() const { return ticket_.load(std::memory_order_acquire); }
  void wait(std::uint32_t seen) const { ticket_.wait(seen, std::memory_order_acquire); }

 private:
  std::atomic<std::uint32_t> ticket_{0};
};

class SensorQueues {
 public:
  explicit SensorQueues(const DaemonConfig& config)
      : imu(config.imu.queue),
        imu_poses(config.imu.queue),
        lidar(config.lidar.queue),
        images(config.camera.queue),
        features(config.camera.queue) {}

  SensorQueue<Queued<ImuSample>> imu;        // -> estimator thread
  SensorQueue<Queued<ImuSample>> imu_poses;  // the same samples -> pose thread
  SensorQueue<Queued<LidarSweep>> lidar;
  SensorQueue<Queued<CameraFrame>> images;                // camera driver -> camera thread
  SensorQueue<Queued<estimator::FeatureFrame>> features;  // camera thread -> estimator
  std::atomic<std::uint64_t> images_done{0};              // images the camera thread finished
  // The camera thread's latest image fault (ImageMonitor: frozen / dark; not fused), for the
  // estimator loop's health monitor: its HealthCause and the image's host time.
  std::atomic<std::uint8_t> camera_fault{0};
  std::atomic<std::int64_t> camera_fault_host_ns{INT64_MIN};
  WakeTicket estimator_wake, camera_wake, pose_wake;

  // Tags a measurement with the next arrival order and the current time.
  template <typename T>
  Queued<T> tag(T value, std::int64_t ingest_ns = monotonic_now_ns()) {
    return {std::move(value), order_.fetch_add(1, std::memory_order_relaxed), ingest_ns};
  }
  void wake() { estimator_wake.wake(); }
  // An IMU sample goes to both the estimator and the pose thread. False if either dropped it.
  bool push_imu(const Queued<ImuSample>& s) {
    const bool to_poses = imu_poses.push(s);
    const bool to_estimator = imu.push(s);
    pose_wake.wake();
    estimator_wake.wake();
    return to_poses && to_estimator;
  }

 private:
  std::atomic<std::uint64_t> order_{0};
};

// Fill level of a queue from its counters (any thread; approximate while both sides run).
template <typename T>
std::uint64_t queue_fill(const SensorQueue<T>& q) {
  const QueueCounters c = q.counters();
  return c.pushed - c.popped;
}

// What the pose thread propagates from: the filter's IMU state at its time, the pose
// covariance, and what the records report (trivially copyable, for the seqlock).
struct FilterSnapshot {
  double t = 0;  // filter time, s
  std::array<double, 9> R_ItoG{};  // column-major, as Eigen stores it
  std::array<double, 3> p_IinG{}, v_IinG{}, b_g{}, b_a{};
  std::array<double, 36> covariance{};  // (orientation, position), column-major
  double lidar_update_t = -std::numeric_limits<double>::infinity();   // filter time of the latest
  double camera_update_t = -std::numeric_limits<double>::infinity();  // LiDAR / camera update
  std::uint8_t reset_counter = 0;
  HealthCause reset_cause = HealthCause::kReinitialized;  // why the latest re-initialization
  bool initialized = false;
  Finding filter_health;  // FilterHealthMonitor's finding at t
};
using SnapshotChannel = SeqLockSnapshot<FilterSnapshot>;

struct EstimatorLoopCounters {
  std::atomic<std::uint64_t> imu_fed{0}, sweeps_fed{0}, frames_fed{0};
  std::atomic<std::uint64_t> updates{0}, lidar_updates{0}, camera_updates{0};
  std::atomic<std::uint64_t> snapshots{0};
  std::atomic<std::uint64_t> resets{0};          // re-initializations (reset_counter bumps)
  std::atomic<std::uint64_t> sweeps_rejected_order{0};  // overlapping / older sweeps, not fused
  std::atomic<std::uint64_t> last_update_us{0};  // duration of the latest feed with an update
  std::atomic<std::uint64_t> max_update_us{0};
};

class EstimatorLoop {
 public:
  // estimator_config: the estimator's options with the daemon's sensor switches applied.
  // trajectory_out: optional TUM file of the filter updates (same lines as lic-replay).
  EstimatorLoop(const DaemonConfig& config, estimator::EstimatorConfig estimator_config, SensorQueues& queues,
                SnapshotChannel& snapshots, Heartbeat& heartbeat, const std::string& trajectory_out);
  ~EstimatorLoop();  // stops and joins
  EstimatorLoop(const EstimatorLoop&) = delete;
  EstimatorLoop& operator=(const EstimatorLoop&) = delete;

  void start();
  // Stops after the queues are drained (drain = true) or at once.
  void stop(bool drain);
  void register_status(StatusBoard& board);
  const EstimatorLoopCounters& counters() const { return counters_; }
  bool initialized() const { return initialized_.load(std::memory_order_acquire); }

 private:
  void run();
  bool step();  // feeds what the queues hold, in arrival order; false when nothing was there
  bool feed_next();
  void feed_imu(const Queued<ImuSample>& s);
  // A new filter (reset_counter + 1), in motion or from scratch; the pose thread's health
  // machine reports recovering, with `why`, until it has tracked for health.recovery_hold_s.
  void reinitialize(bool from_scratch, HealthCause why);
  void sync_reset_counter();
  void publish_snapshot();
  void record(const estimator::FeedResult& r, std::int64_t t0_ns);
  void feed_sweep(const Queued<LidarSweep>& s);
  void watch_health(const estimator::FeedResult& r);

  const DaemonConfig& config_;
  estimator::EstimatorConfig estimator_config_;
  SensorQueues& queues_;
  SnapshotChannel& snapshots_;
  Heartbeat& heartbeat_;
  std::unique_ptr<estimator::Estimator> estimator_;
  std::ofstream trajectory_;
  // Queue heads taken but not yet fed (the merge by arrival order looks at all three).
  std::optional<Queued<ImuSample>> imu_head_;
  std::optional<Queued<LidarSweep>> sweep_head_;
  std::optional<Queued<estimator::FeatureFrame>> frame_head_;
  std::int64_t last_imu_ns_ = INT64_MIN;  // host stamp of the last IMU sample fed
  double snapshot_t_ = -1e300;            // filter time of the last snapshot
  // Filter time of the current filter's latest LiDAR / camera update (the records' sensor bits).
  double lidar_update_t_ = -std::numeric_limits<double>::infinity();
  double camera_update_t_ = -std::numeric_limits<double>::infinity();
  bool snapshot_initialized_ = false;
  std::uint8_t reset_counter_ = 0;
  std::uint64_t resets_before_ = 0;  // restarts of the Estimators replaced from scratch
  HealthCause reset_cause_ = HealthCause::kSensorSilent;  // the estimator restarts itself after IMU gaps
  FilterHealthMonitor health_monitor_;
  SweepOrderMonitor sweep_order_;
  std::int64_t camera_fault_seen_ns_ = INT64_MIN;
  EstimatorLoopCounters counters_;
  std::atomic<bool> stop_{false}, drain_{true}, initialized_{false};
  std::thread thread_;
};

}  // namespace licd::daemon
