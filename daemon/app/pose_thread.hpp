#pragma once
// The IMU-rate pose thread: its own copy of the IMU stream (queues.imu_poses) and an
// ImuPropagator, predicting the newest FilterSnapshot forward to every sample (mean only, as
// Estimator::imu_rate_pose does), then sending the PoseRecord's UDP / MAVLink datagrams itself
// (no second thread hop on the latency path) and publishing it through the PoseChannel (CAN
// thread, status). It never waits for the estimator thread, so an update running there (ms)
// does not hold the poses back; it reads the snapshot without spinning (SeqLock try_load), so
// under SCHED_FIFO it cannot live-lock on the estimator it preempted. When it wakes to several
// queued samples (it was held up) it makes a record for each but sends only the newest one
// (the others counted as coalesced). After an IMU gap longer than the sensor timeout it
// publishes nothing until the estimator thread's re-initialized filter (its time past the
// gap) has initialized.
#include <array>
#include <atomic>
#include <cstdint>
#include <optional>
#include <thread>

#include "licd/core/estimator/config.hpp"
#include "licd/core/estimator/imu_propagator.hpp"
#include "licd/daemon/health.hpp"
#include "licd/daemon/latency_histogram.hpp"
#include "licd/daemon/pose_outputs.hpp"
#include "licd/daemon/sensor_health.hpp"
#include "licd/daemon/status_board.hpp"
#include "pipeline.hpp"

namespace licd::daemon {

class PoseThread {
 public:
  PoseThread(const DaemonConfig& config, const estimator::EstimatorConfig& estimator_config, SensorQueues& queues,
             const SnapshotChannel& snapshots, PoseChannel& channel, PoseOutputs& outputs, SensorHealth& health);
  ~PoseThread();  // stops and joins
  PoseThread(const PoseThread&) = delete;
  PoseThread& operator=(const PoseThread&) = delete;

  void start();
  void stop(bool drain);  // drain: after the queued samples
  void register_status(StatusBoard& board);
  std::uint64_t poses_published() const { return poses_published_.load(std::memory_order_relaxed); }
  std::uint64_t coalesced() const { return coalesced_.load(std::memory_order_relaxed); }
  // From an IMU sample entering the daemon to the first datagram carrying it having left.
  const LatencyHistogram& ingest_to_send() const { return imu_to_send_; }

 private:
  static constexpr std::size_t kMaxBatch = 64;  // samples taken per wake-up before a send

  void run();
  bool drain_batch();
  void send(const PoseRecord& rec, std::size_t samples);
  std::optional<PoseRecord> on_sample(const Queued<ImuSample>& s);
  const std::optional<FilterSnapshot>& snapshot();
  PoseRecord make_record(const FilterSnapshot& snap, bool new_snapshot, const Queued<ImuSample>& s);
  void advance_to_newest();

  const DaemonConfig& config_;
  const estimator::EstimatorConfig estimator_config_;
  SensorQueues& queues_;
  const SnapshotChannel& snapshots_;
  PoseChannel& channel_;
  PoseOutputs& outputs_;
  SensorHealth& health_;
  HealthStateMachine health_machine_;  // one Health per record (docs/health.md)
  estimator::ImuPropagator propagator_;
  std::uint8_t enabled_mask_ = 0;
  std::int64_t last_ns_ = INT64_MIN;            // host stamp of the previous sample
  std::optional<double> resume_t_;  // after a gap: its end (s); publish from a filter at or past it
  // The last prediction: from a new snapshot once, then one IMU interval per sample (the
  // filter may lag the IMU by a second under load: never re-integrate all of it per sample).
  std::uint64_t snapshot_version_ = 0;  // of the snapshot x_last_ started from
  std::optional<FilterSnapshot> snap_;  // the newest snapshot read, and its version
  std::uint64_t snap_version_ = 0;
  std::array<std::int64_t, kMaxBatch> batch_ingest_ns_{};  // the batch's samples with a record
  estimator::ImuState x_last_;
  double t_last_ = -1e300;
  std::uint32_t sequence_ = 0;
  std::atomic<std::uint64_t> poses_published_{0}, coalesced_{0};
  LatencyHistogram imu_to_pose_;  // IMU sample entering the daemon -> its pose in the channel
  LatencyHistogram imu_to_send_;  // ... -> the datagrams carrying it sent
  std::atomic<bool> stop_{false}, drain_{true};
  std::thread thread_;
};

}  // namespace licd::daemon
