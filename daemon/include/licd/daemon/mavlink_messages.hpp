#pragma once
// The MAVLink messages of licd's companion protocol besides ODOMETRY (mavlink_odometry.hpp):
// HEARTBEAT and TIMESYNC both ways, STATUSTEXT received, VISION_POSITION_ESTIMATE and
// VISION_SPEED_ESTIMATE sent. Payloads in wire order (fields sorted by type size, extensions
// last), as in common.xml / minimal.xml.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "licd/daemon/mavlink_wire.hpp"

namespace licd::daemon {

inline constexpr std::uint32_t kMavlinkHeartbeatId = 0;
inline constexpr std::uint32_t kMavlinkVisionPositionEstimateId = 102;
inline constexpr std::uint32_t kMavlinkVisionSpeedEstimateId = 103;
inline constexpr std::uint32_t kMavlinkTimesyncId = 111;
inline constexpr std::uint32_t kMavlinkStatustextId = 253;

inline constexpr std::uint8_t kMavCompIdVisualInertialOdometry = 197;
inline constexpr std::uint8_t kMavTypeGcs = 6;
inline constexpr std::uint8_t kMavTypeOnboardController = 18;
inline constexpr std::uint8_t kMavAutopilotInvalid = 8;
inline constexpr std::uint8_t kMavStateStandby = 3;
inline constexpr std::uint8_t kMavStateActive = 4;
inline constexpr std::uint8_t kMavStateCritical = 5;
inline constexpr std::uint8_t kMavlinkVersion = 3;  // HEARTBEAT.mavlink_version as the C library sends it

struct MavlinkHeartbeat {
  std::uint8_t type = kMavTypeOnboardController;
  std::uint8_t autopilot = kMavAutopilotInvalid;
  std::uint8_t base_mode = 0;
  std::uint32_t custom_mode = 0;
  std::uint8_t system_status = kMavStateStandby;
  std::uint8_t mavlink_version = kMavlinkVersion;
};

struct MavlinkTimesync {
  std::int64_t tc1 = 0;  // ns; 0 in a request, the responder's time in an answer
  std::int64_t ts1 = 0;  // ns; the requester's time, echoed in the answer
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
};

struct MavlinkStatustext {
  std::uint8_t severity = 6;  // MAV_SEVERITY_INFO; 0 emergency .. 7 debug (RFC 5424)
  std::string text;           // up to 50 characters
};

struct MavlinkVisionPosition {
  std::uint64_t usec = 0;
  float x = 0, y = 0, z = 0, roll = 0, pitch = 0, yaw = 0;
  std::array<float, 21> covariance{};
  std::uint8_t reset_counter = 0;
};

struct MavlinkVisionSpeed {
  std::uint64_t usec = 0;
  float x = 0, y = 0, z = 0;
  std::array<float, 9> covariance{};
  std::uint8_t reset_counter = 0;
};

std::vector<std::uint8_t> encode_heartbeat(const MavlinkHeartbeat& m);
std::vector<std::uint8_t> encode_timesync(const MavlinkTimesync& m);
std::vector<std::uint8_t> encode_statustext(const MavlinkStatustext& m);
std::vector<std::uint8_t> encode_vision_position(const MavlinkVisionPosition& m);
std::vector<std::uint8_t> encode_vision_speed(const MavlinkVisionSpeed& m);

// Decoders of received messages (nullopt when the message has another id).
std::optional<MavlinkHeartbeat> decode_heartbeat(const MavlinkMessage& m);
std::optional<MavlinkTimesync> decode_timesync(const MavlinkMessage& m);
std::optional<MavlinkStatustext> decode_statustext(const MavlinkMessage& m);

}  // namespace licd::daemon
