#pragma once
// Fan-out of estimated poses to the configured outputs, on threads of their own so that no
// output ever delays the estimator:
//   PoseChannel    the estimator's side: publish() stores the pose in a lock-free snapshot and
//                  wakes the output thread (a futex wake; never blocks).
//   PoseOutputs    encoders + transports: UDP at every pose (binary or JSON lines), MAVLink
//                  ODOMETRY at most at its rate_hz, CAN frames every cycle_ms.
//   OutputThreads  one thread waiting for new poses (UDP, MAVLink) and one cyclic CAN thread;
//                  licd's pose thread sends UDP / MAVLink itself (PoseSending::kByPublisher:
//                  one thread hop less between an IMU sample and its datagram), leaving CAN.
// When poses arrive faster than the output thread runs, only the newest is sent; the skipped
// ones are counted (coalesced).
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "licd/daemon/daemon_config.hpp"
#include "licd/daemon/latency_histogram.hpp"
#include "licd/daemon/latest_pose.hpp"
#include "licd/daemon/mavlink_odometry.hpp"
#include "licd/daemon/status_board.hpp"

namespace licd::daemon {

class PoseChannel {
 public:
  void publish(const PoseRecord& pose) {
    latest_.store(pose);
    ticket_.fetch_add(1, std::memory_order_release);
    ticket_.notify_all();
  }
  std::uint32_t ticket() const { return ticket_.load(std::memory_order_acquire); }
  // Blocks until the ticket differs from seen (a new pose, or wake()).
  void wait(std::uint32_t seen) const { ticket_.wait(seen, std::memory_order_acquire); }
  void wake() {
    ticket_.fetch_add(1, std::memory_order_release);
    ticket_.notify_all();
  }
  std::optional<PoseRecord> latest() const { return latest_.load(); }

 private:
  LatestPose latest_;
  std::atomic<std::uint32_t> ticket_{0};
};

class UdpSender;
class SocketCanWriter;
class CanEncoder;

class PoseOutputs {
 public:
  // Throws std::runtime_error when a UDP or MAVLink destination cannot be set up (a
  // configuration error). A CAN interface that cannot be opened is not fatal: it is reported
  // in can_error() and retried by the CAN cycle.
  explicit PoseOutputs(const DaemonConfig& config);
  ~PoseOutputs();

  // Output thread: a new pose at now_ns (CLOCK_MONOTONIC).
  void publish(const PoseRecord& pose, std::int64_t now_ns);
  // CAN thread: one cycle of every CAN output due at now_ns; returns the next due time.
  std::int64_t can_cycle(const std::optional<PoseRecord>& pose, std::int64_t now_ns);

  void register_status(StatusBoard& board);
  bool has_can() const { return !can_.empty(); }
  std::string can_error() const;

 private:
  struct Udp;
  struct Mavlink;
  struct Can;
  std::vector<std::unique_ptr<Udp>> udp_;
  std::vector<std::unique_ptr<Mavlink>> mavlink_;
  std::vector<std::unique_ptr<Can>> can_;
};

// Who calls PoseOutputs::publish: an output thread of its own, or the publisher of the channel.
enum class PoseSending { kOutputThread, kByPublisher };

class OutputThreads {
 public:
  OutputThreads(PoseChannel& channel, PoseOutputs& outputs, ThreadRealtime realtime = {},
                PoseSending sending = PoseSending::kOutputThread);
  ~OutputThreads();  // stops and joins
  OutputThreads(const OutputThreads&) = delete;
  OutputThreads& operator=(const OutputThreads&) = delete;

  std::uint64_t published() const { return published_.load(std::memory_order_relaxed); }
  std::uint64_t coalesced() const { return coalesced_.load(std::memory_order_relaxed); }
  std::string realtime_error() const;
  void register_status(StatusBoard& board);
  // From an IMU sample entering the daemon to its pose's datagrams having left (UDP, MAVLink).
  const LatencyHistogram& ingest_to_send() const { return ingest_to_send_; }

 private:
  void pose_loop();
  void can_loop();

  PoseChannel& channel_;
  PoseOutputs& outputs_;
  ThreadRealtime realtime_;
  PoseSending sending_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> published_{0}, coalesced_{0};
  LatencyHistogram ingest_to_send_;
  std::string realtime_error_;  // written by the pose thread before its first pose
  std::atomic<bool> realtime_done_{false};
  std::thread pose_thread_, can_thread_;
};

}  // namespace licd::daemon
