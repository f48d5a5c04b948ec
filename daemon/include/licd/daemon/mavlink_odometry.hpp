#pragma once
// MAVLink 2 ODOMETRY (message 331) for PX4 external vision and ground stations, and
// VISION_POSITION_ESTIMATE / VISION_SPEED_ESTIMATE (102 / 103) for autopilots that want those
// instead. Framing: mavlink_wire.hpp.
//
// Frames (PX4 external vision): frame_id MAV_FRAME_LOCAL_FRD, child_frame_id MAV_FRAME_BODY_FRD.
// licd's G is z-up with x along the initial heading (x forward, y left, z up) and I is a
// forward-left-up body. Both map to their FRD counterparts by the same 180-degree rotation about
// x, D = diag(1, -1, -1):
//   p_W = D p_IinG,   R_BtoW = D R_ItoG D   (q -> (w, x, -y, -z)),
//   v_inB = D R_ItoG^T v_IinG,   w_inB = D w_inI,
// with W = LOCAL_FRD (x along the initial heading, y right, z down) and B = BODY_FRD.
// The body axes must be mounted forward-left-up for BODY_FRD to mean forward-right-down.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "licd/daemon/euler.hpp"
#include "licd/daemon/mavlink_messages.hpp"
#include "licd/daemon/mavlink_wire.hpp"
#include "licd/daemon/pose_record.hpp"

namespace licd::daemon {

inline constexpr std::uint32_t kMavlinkOdometryId = 331;
inline constexpr std::uint8_t kMavlinkOdometryCrcExtra = 91;
inline constexpr std::size_t kMavlinkOdometryPayload = 233;  // with extensions
inline constexpr std::uint8_t kMavFrameLocalFrd = 20;
inline constexpr std::uint8_t kMavFrameBodyFrd = 12;
inline constexpr std::uint8_t kMavEstimatorTypeVio = 3;

// ODOMETRY's fields, in the units and frames of the message.
struct MavlinkOdometry {
  std::uint64_t time_usec = 0;  // CLOCK_MONOTONIC (time since boot) in us, as PX4 timesync expects
  float x = 0, y = 0, z = 0;    // m, LOCAL_FRD
  std::array<float, 4> q{1, 0, 0, 0};  // w, x, y, z: BODY_FRD to LOCAL_FRD
  float vx = 0, vy = 0, vz = 0;        // m/s, BODY_FRD
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;  // rad/s, BODY_FRD
  std::array<float, 21> pose_covariance{};      // (x y z roll pitch yaw), upper triangle
  std::array<float, 21> velocity_covariance{};  // (vx vy vz rollspeed pitchspeed yawspeed)
  std::uint8_t frame_id = kMavFrameLocalFrd;
  std::uint8_t child_frame_id = kMavFrameBodyFrd;
  std::uint8_t reset_counter = 0;
  std::uint8_t estimator_type = kMavEstimatorTypeVio;
  std::int8_t quality = 0;  // -1 failed, 0 unknown, 1..100
};

// Converts a licd pose to ODOMETRY fields (see the frame mapping above). The orientation
// covariance is mapped to roll/pitch/yaw (ZYX Euler of R_BtoW) through the Euler-rate Jacobian;
// velocity variance is rotated into BODY_FRD (the orientation's contribution is neglected);
// angular-rate variances are unknown (NaN); pose_covariance[0] / velocity_covariance[0] are NaN
// when unknown, as MAVLink specifies.
MavlinkOdometry odometry_from_pose(const PoseRecord& pose);

// ODOMETRY.quality from the health and the covariance (see the .cpp): lost / invalid -1,
// initializing or IMU-only beyond the timeout 0, else 1..100 from the position 1-sigma
// (1 cm 100, 1 m 1), capped at 50 degraded, 25 recovering.
std::int8_t odometry_quality(const PoseRecord& pose);

// The 233-byte payload in MAVLink wire order (fields sorted by type size, extensions last).
std::array<std::uint8_t, kMavlinkOdometryPayload> encode_odometry_payload(const MavlinkOdometry& m);

// The same pose as VISION_POSITION_ESTIMATE (position in LOCAL_FRD, roll/pitch/yaw of R_BtoW,
// pose covariance as ODOMETRY's) and VISION_SPEED_ESTIMATE (velocity in LOCAL_FRD: both PX4 and
// ArduPilot read it as a local-frame velocity, 3x3 covariance row-major).
MavlinkVisionPosition vision_position_from_pose(const PoseRecord& pose);
MavlinkVisionSpeed vision_speed_from_pose(const PoseRecord& pose);

// Framed messages (the framer's ids, sequence and signing).
std::vector<std::uint8_t> frame_odometry(MavlinkFramer& framer, const PoseRecord& pose);
std::vector<std::uint8_t> frame_vision_position(MavlinkFramer& framer, const PoseRecord& pose);
std::vector<std::uint8_t> frame_vision_speed(MavlinkFramer& framer, const PoseRecord& pose);

}  // namespace licd::daemon
