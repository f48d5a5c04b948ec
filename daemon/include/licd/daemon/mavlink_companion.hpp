#pragma once
// licd as a MAVLink component on one link (docs/autopilots.md):
//   - the pose thread calls send_pose() at every pose: ODOMETRY (and/or VISION_POSITION_ESTIMATE
//     + VISION_SPEED_ESTIMATE) at most at rate_hz, framed and handed to the link without
//     blocking: nothing on this path waits for the receive side;
//   - a link thread of its own receives and parses (MAVLink 1 and 2, CRC and signature checked),
//     follows the autopilot's HEARTBEAT (its system id, and the UDP peer in discovery), answers
//     every TIMESYNC request at once with licd's CLOCK_MONOTONIC, runs licd's own TIMESYNC
//     requests into a TimesyncEstimator, logs STATUSTEXT, and sends HEARTBEAT at 1 Hz
//     (MAV_TYPE_ONBOARD_CONTROLLER; system status from the newest pose's tracking status).
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "licd/daemon/daemon_config.hpp"
#include "licd/daemon/mavlink_link.hpp"
#include "licd/daemon/mavlink_messages.hpp"
#include "licd/daemon/mavlink_timesync.hpp"
#include "licd/daemon/mavlink_wire.hpp"
#include "licd/daemon/log.hpp"
#include "licd/daemon/pose_record.hpp"
#include "licd/daemon/status_board.hpp"

namespace licd::daemon {

// HEARTBEAT.system_status for licd's tracking status; no pose for a second counts as lost.
std::uint8_t mav_state_for(std::optional<TrackingStatus> status);

// The signing key a link's configuration names (file or systemd credential); nullopt when
// unsigned. Throws std::runtime_error when it names one that cannot be used.
std::optional<MavlinkSecretKey> load_mavlink_signing_key(const MavlinkOutputConfig& config);

class MavlinkCompanion {
 public:
  // Opens the link (throws std::runtime_error as open_mavlink_link) and starts the link thread.
  MavlinkCompanion(const MavlinkOutputConfig& config, std::optional<MavlinkSecretKey> key);
  ~MavlinkCompanion();
  MavlinkCompanion(const MavlinkCompanion&) = delete;
  MavlinkCompanion& operator=(const MavlinkCompanion&) = delete;

  // Pose thread: a new pose at now_ns (CLOCK_MONOTONIC). Never blocks.
  void send_pose(const PoseRecord& pose, std::int64_t now_ns);

  void register_status(StatusBoard& board, const std::string& group);
  std::uint64_t pose_frames() const { return pose_frames_.load(std::memory_order_relaxed); }
  TimesyncEstimate timesync() const;
  const MavlinkLink& link() const { return *link_; }

 private:
  void run(std::stop_token stop);
  void on_bytes(std::span<const std::uint8_t> bytes, std::int64_t rx_ns);
  void on_message(const MavlinkMessage& m, std::int64_t rx_ns);
  void on_heartbeat(const MavlinkMessage& m, const MavlinkHeartbeat& h);
  void on_timesync(const MavlinkMessage& m, const MavlinkTimesync& t, std::int64_t rx_ns);
  void on_statustext(const MavlinkMessage& m, const MavlinkStatustext& s);
  void send_due(std::int64_t now_ns);
  void send_heartbeat(std::int64_t now_ns);
  void send_timesync_request(std::int64_t now_ns);

  MavlinkOutputConfig config_;
  std::unique_ptr<MavlinkLink> link_;
  MavlinkFramer framer_;
  MavlinkParser parser_;  // link thread only
  std::int64_t period_ns_;
  std::int64_t last_pose_sent_ns_ = INT64_MIN;  // pose thread only
  std::atomic<std::uint64_t> pose_frames_{0};
  std::atomic<int> last_status_{-1};       // TrackingStatus of the newest pose, -1 before the first
  std::atomic<std::int64_t> last_pose_ns_{0};

  // Link thread state (status reads go through the atomics and the mutex).
  std::int64_t next_heartbeat_ns_ = 0;
  std::int64_t next_timesync_ns_ = 0;
  std::array<std::int64_t, 8> pending_ts1_{};  // licd's recent TIMESYNC requests
  std::size_t pending_next_ = 0;
  TimesyncEstimator timesync_;
  RateLimiter statustext_log_{20, 10'000'000'000};
  mutable std::mutex status_mutex_;
  TimesyncEstimate timesync_published_;
  TimesyncCounters timesync_counters_;
  MavlinkParserCounters parser_published_;
  std::atomic<int> autopilot_system_{0}, autopilot_component_{0};
  std::int64_t last_autopilot_heartbeat_ns_ = 0;
  std::atomic<std::uint64_t> heartbeats_received_{0}, heartbeats_sent_{0}, other_autopilots_{0};
  std::atomic<std::uint64_t> timesync_answered_{0}, statustexts_{0};
  std::jthread thread_;
};

}  // namespace licd::daemon
