#pragma once
// ROS message types licd reads from bags, decoded (either encoding, see ros_cursor.hpp) into
// core's measurement types. Header stamps are the sensor times: every Stamp field is set to
// the header stamp; the caller overwrites arrival_ns with the bag's receive time.
// Malformed messages throw DecodeError (with the byte offset inside the message).
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "licd/core/measurements.hpp"
#include "licd/drivers/bag/ros_cursor.hpp"

namespace licd::bag {

enum class MessageType : std::uint8_t { Unknown, Imu, Image, CompressedImage, VelodyneScan, PointCloud2 };
enum class SensorKind : std::uint8_t { None, Imu, Camera, Lidar };

// "sensor_msgs/Imu" (ROS 1) and "sensor_msgs/msg/Imu" (ROS 2) alike.
MessageType message_type(std::string_view type_name);
SensorKind sensor_kind(MessageType type);
const char* sensor_kind_name(SensorKind kind);  // "imu", "camera", "lidar"

// sensor_msgs/Imu -> angular_velocity, linear_acceleration (orientation ignored).
ImuSample decode_imu(RosCursor& in);

// sensor_msgs/Image (mono8, mono16, rgb8, bgr8) -> 8-bit gray; mono16 keeps the high byte.
CameraFrame decode_image(RosCursor& in);
// sensor_msgs/CompressedImage (jpeg, png) -> 8-bit gray.
CameraFrame decode_compressed_image(RosCursor& in);

// velodyne_msgs/VelodyneScan: its raw 1206-byte packets with their stamps. The spans point
// into the message bytes.
struct VelodynePacket {
  std::int64_t stamp_ns = 0;
  std::span<const std::uint8_t> data;
};
inline constexpr std::size_t kVelodynePacketBytes = 1206;
std::vector<VelodynePacket> decode_velodyne_scan(RosCursor& in);

// sensor_msgs/PointCloud2 with x y z, ring and a per-point time: `time` (float seconds after
// the header stamp, velodyne driver), `t` (uint32 ns after it, Ouster) or `timestamp`
// (float64 seconds: absolute when above 1e6 s, else after the header stamp; Hesai). The
// sweep's stamp is its earliest point; points come in time order; NaN points are dropped.
LidarSweep decode_point_cloud2(RosCursor& in);

}  // namespace licd::bag
