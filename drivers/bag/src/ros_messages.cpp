#include "licd/drivers/bag/ros_messages.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <numbers>
#include <optional>
#include <string>

#include "licd/drivers/camera/image_decode.hpp"

namespace licd::bag {
namespace {

Stamp stamp_of(std::int64_t ns) { return Stamp{ns, ns, ns}; }

Eigen::Vector3d vector3(RosCursor& in) {
  const double x = in.f64();
  const double y = in.f64();
  const double z = in.f64();
  return {x, y, z};
}

void skip_covariance(RosCursor& in) {
  for (int i = 0; i < 9; ++i) in.f64();
}

GrayImage packed_gray(int width, int height, std::size_t step, std::span<const std::uint8_t> data,
                      std::size_t bytes_per_pixel, bool big_endian) {
  auto pixels = std::make_shared<std::vector<std::uint8_t>>(static_cast<std::size_t>(width) *
                                                            static_cast<std::size_t>(height));
  const std::size_t high = bytes_per_pixel == 2 && !big_endian ? 1 : 0;  // mono16: the high byte
  for (std::size_t v = 0; v < static_cast<std::size_t>(height); ++v) {
    const std::uint8_t* row = data.data() + v * step;
    std::uint8_t* out = pixels->data() + v * static_cast<std::size_t>(width);
    for (std::size_t u = 0; u < static_cast<std::size_t>(width); ++u) out[u] = row[u * bytes_per_pixel + high];
  }
  GrayImage image;
  image.width = width;
  image.height = height;
  image.stride = width;
  image.pixels = std::move(pixels);
  return image;
}

// PointField datatypes (sensor_msgs/PointField).
enum FieldType : std::uint8_t { Int8 = 1, Uint8, Int16, Uint16, Int32, Uint32, Float32, Float64 };
std::size_t field_size(std::uint8_t type) {
  switch (type) {
    case Int8: case Uint8: return 1;
    case Int16: case Uint16: return 2;
    case Int32: case Uint32: case Float32: return 4;
    case Float64: return 8;
    default: return 0;
  }
}

struct Field {
  std::uint32_t offset = 0;
  std::uint8_t type = 0;
  bool is_float() const { return type == Float32 || type == Float64; }
};

double read_field(const std::uint8_t* point, const Field& f, bool big_endian) {
  std::uint8_t raw[8];
  const std::size_t n = field_size(f.type);
  std::memcpy(raw, point + f.offset, n);
  if (big_endian != (std::endian::native == std::endian::big)) std::reverse(raw, raw + n);
  switch (f.type) {
    case Int8: { std::int8_t v; std::memcpy(&v, raw, 1); return v; }
    case Uint8: return raw[0];
    case Int16: { std::int16_t v; std::memcpy(&v, raw, 2); return v; }
    case Uint16: { std::uint16_t v; std::memcpy(&v, raw, 2); return v; }
    case Int32: { std::int32_t v; std::memcpy(&v, raw, 4); return v; }
    case Uint32: { std::uint32_t v; std::memcpy(&v, raw, 4); return v; }
    case Float32: { float v; std::memcpy(&v, raw, 4); return v; }
    default: { double v; std::memcpy(&v, raw, 8); return v; }
  }
}

struct CloudLayout {
  std::optional<Field> x, y, z, intensity, ring, time;
  enum class TimeKind { RelativeSeconds, RelativeNanoseconds, AbsoluteOrRelativeSeconds } time_kind{};
};

CloudLayout read_fields(RosCursor& in) {
  CloudLayout layout;
  const std::uint32_t count = in.sequence_length(13);
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::size_t at = in.offset();
    const std::string name = in.string();
    Field f;
    f.offset = in.u32();
    f.type = in.u8();
    in.u32();  // count
    if (field_size(f.type) == 0) throw DecodeError("PointField '" + name + "' has unknown datatype", at);
    if (name == "x") layout.x = f;
    else if (name == "y") layout.y = f;
    else if (name == "z") layout.z = f;
    else if (name == "intensity") layout.intensity = f;
    else if (name == "ring") layout.ring = f;
    else if (name == "time" || name == "t" || name == "timestamp") {
      layout.time = f;
      layout.time_kind = name == "time" ? CloudLayout::TimeKind::RelativeSeconds
                         : name == "t"  ? CloudLayout::TimeKind::RelativeNanoseconds
                                        : CloudLayout::TimeKind::AbsoluteOrRelativeSeconds;
    }
  }
  return layout;
}

void check_field(const std::optional<Field>& f, const char* name, std::uint32_t point_step, std::size_t at) {
  if (!f) throw DecodeError(std::string("PointCloud2 without a '") + name + "' field", at);
  if (f->offset + field_size(f->type) > point_step) {
    throw DecodeError(std::string("PointCloud2 field '") + name + "' beyond point_step", at);
  }
}

std::int64_t point_time_ns(double value, const CloudLayout& layout, std::int64_t header_ns) {
  using K = CloudLayout::TimeKind;
  const bool integer = !layout.time->is_float();
  switch (layout.time_kind) {
    case K::RelativeNanoseconds:
      return header_ns + static_cast<std::int64_t>(integer ? value : value * 1e9);
    case K::AbsoluteOrRelativeSeconds:
      if (integer) return header_ns + static_cast<std::int64_t>(value);
      if (value > 1e6) return static_cast<std::int64_t>(std::llround(value * 1e9));
      return header_ns + static_cast<std::int64_t>(std::llround(value * 1e9));
    default:
      return header_ns + static_cast<std::int64_t>(std::llround(value * 1e9));
  }
}

float azimuth_of(float x, float y) {  // clockwise from x seen from above, [0, 2pi)
  float a = std::atan2(-y, x);
  if (a < 0) a += 2 * std::numbers::pi_v<float>;
  return a;
}

}  // namespace

MessageType message_type(std::string_view name) {
  std::string n(name);
  if (const auto msg = n.find("/msg/"); msg != std::string::npos) n.erase(msg, 4);
  if (n == "sensor_msgs/Imu") return MessageType::Imu;
  if (n == "sensor_msgs/Image") return MessageType::Image;
  if (n == "sensor_msgs/CompressedImage") return MessageType::CompressedImage;
  if (n == "velodyne_msgs/VelodyneScan") return MessageType::VelodyneScan;
  if (n == "sensor_msgs/PointCloud2") return MessageType::PointCloud2;
  return MessageType::Unknown;
}

SensorKind sensor_kind(MessageType type) {
  switch (type) {
    case MessageType::Imu: return SensorKind::Imu;
    case MessageType::Image: case MessageType::CompressedImage: return SensorKind::Camera;
    case MessageType::VelodyneScan: case MessageType::PointCloud2: return SensorKind::Lidar;
    default: return SensorKind::None;
  }
}

const char* sensor_kind_name(SensorKind kind) {
  switch (kind) {
    case SensorKind::Imu: return "imu";
    case SensorKind::Camera: return "camera";
    case SensorKind::Lidar: return "lidar";
    default: return "none";
  }
}

ImuSample decode_imu(RosCursor& in) {
  ImuSample sample;
  sample.stamp = stamp_of(in.header_stamp_ns());
  for (int i = 0; i < 4; ++i) in.f64();  // orientation
  skip_covariance(in);
  sample.w_m = vector3(in);
  skip_covariance(in);
  sample.a_m = vector3(in);
  skip_covariance(in);
  if (!sample.w_m.allFinite() || !sample.a_m.allFinite()) throw DecodeError("IMU sample not finite", in.offset());
  return sample;
}

CameraFrame decode_image(RosCursor& in) {
  CameraFrame frame;
  frame.stamp = stamp_of(in.header_stamp_ns());
  const std::size_t at = in.offset();
  const std::uint32_t height = in.u32();
  const std::uint32_t width = in.u32();
  const std::string encoding = in.string();
  const bool big_endian = in.u8() != 0;
  const std::uint32_t step = in.u32();
  const auto data = in.bytes(in.sequence_length(1));
  if (width == 0 || height == 0 || width > 1u << 15 || height > 1u << 15) {
    throw DecodeError("image size " + std::to_string(width) + "x" + std::to_string(height) + " out of range", at);
  }
  std::size_t bytes_per_pixel = 0;
  if (encoding == "mono8" || encoding == "8UC1") bytes_per_pixel = 1;
  else if (encoding == "mono16" || encoding == "16UC1") bytes_per_pixel = 2;
  else if (encoding == "rgb8" || encoding == "bgr8") bytes_per_pixel = 3;
  else throw DecodeError("unsupported image encoding '" + encoding + "'", at);
  if (step < width * bytes_per_pixel || data.size() < std::size_t{step} * height) {
    throw DecodeError("image data (" + std::to_string(data.size()) + " bytes, step " + std::to_string(step) +
                          ") too short for " + std::to_string(width) + "x" + std::to_string(height) + " " + encoding,
                      at);
  }
  const int w = static_cast<int>(width);
  const int h = static_cast<int>(height);
  frame.image = bytes_per_pixel == 3 ? camera::gray_from_color(w, h, step, data, encoding == "bgr8")
                                     : packed_gray(w, h, step, data, bytes_per_pixel, big_endian);
  return frame;
}

CameraFrame decode_compressed_image(RosCursor& in) {
  CameraFrame frame;
  frame.stamp = stamp_of(in.header_stamp_ns());
  const std::size_t at = in.offset();
  const std::string format = in.string();
  const auto data = in.bytes(in.sequence_length(1));
  // image_transport writes "jpeg", "png" or "<encoding>; jpeg compressed <type>".
  const bool known = format.find("jpeg") != std::string::npos || format.find("jpg") != std::string::npos ||
                     format.find("png") != std::string::npos;
  if (!known) throw DecodeError("unsupported compressed image format '" + format + "'", at);
  frame.image = camera::decode_gray_image(data);
  if (frame.image.empty()) throw DecodeError("compressed image (" + format + ") not decodable", at);
  return frame;
}

std::vector<VelodynePacket> decode_velodyne_scan(RosCursor& in) {
  in.header_stamp_ns();
  const std::uint32_t count = in.sequence_length(kVelodynePacketBytes + 8);
  std::vector<VelodynePacket> packets(count);
  for (auto& packet : packets) {
    packet.stamp_ns = in.time_ns();
    packet.data = in.bytes(kVelodynePacketBytes);
  }
  return packets;
}

LidarSweep decode_point_cloud2(RosCursor& in) {
  const std::int64_t header_ns = in.header_stamp_ns();
  const std::size_t at = in.offset();
  const std::uint32_t height = in.u32();
  const std::uint32_t width = in.u32();
  CloudLayout layout = read_fields(in);
  const bool big_endian = in.boolean();
  const std::uint32_t point_step = in.u32();
  const std::uint32_t row_step = in.u32();
  const auto data = in.bytes(in.sequence_length(1));
  in.boolean();  // is_dense
  check_field(layout.x, "x", point_step, at);
  check_field(layout.y, "y", point_step, at);
  check_field(layout.z, "z", point_step, at);
  check_field(layout.ring, "ring", point_step, at);
  check_field(layout.time, "time' / 't' / 'timestamp", point_step, at);
  if (layout.intensity) check_field(layout.intensity, "intensity", point_step, at);
  if (point_step == 0 || row_step < std::uint64_t{width} * point_step ||
      data.size() < std::uint64_t{row_step} * height) {
    throw DecodeError("PointCloud2 data (" + std::to_string(data.size()) + " bytes) too short for " +
                          std::to_string(width) + "x" + std::to_string(height) + " points",
                      at);
  }
  struct Timed {
    std::int64_t t_ns;
    LidarPoint p;
  };
  std::vector<Timed> points;
  points.reserve(std::size_t{width} * height);
  for (std::size_t r = 0; r < height; ++r) {
    for (std::size_t c = 0; c < width; ++c) {
      const std::uint8_t* point = data.data() + r * row_step + c * point_step;
      LidarPoint p;
      p.x = static_cast<float>(read_field(point, *layout.x, big_endian));
      p.y = static_cast<float>(read_field(point, *layout.y, big_endian));
      p.z = static_cast<float>(read_field(point, *layout.z, big_endian));
      const double time = read_field(point, *layout.time, big_endian);
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !std::isfinite(time)) continue;
      p.range_m = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
      if (p.range_m <= 0) continue;
      p.azimuth_rad = azimuth_of(p.x, p.y);
      const double ring = read_field(point, *layout.ring, big_endian);
      p.ring = static_cast<std::uint8_t>(std::clamp(ring, 0.0, 255.0));
      if (layout.intensity) {
        p.intensity = static_cast<std::uint8_t>(std::clamp(read_field(point, *layout.intensity, big_endian), 0.0, 255.0));
      }
      points.push_back({point_time_ns(time, layout, header_ns), p});
    }
  }
  LidarSweep sweep;
  std::stable_sort(points.begin(), points.end(), [](const Timed& a, const Timed& b) { return a.t_ns < b.t_ns; });
  const std::int64_t start_ns = points.empty() ? header_ns : points.front().t_ns;
  sweep.stamp = stamp_of(start_ns);
  sweep.points.reserve(points.size());
  for (auto& timed : points) {
    timed.p.time_offset_s = static_cast<float>(nanoseconds_to_seconds(timed.t_ns - start_ns));
    sweep.points.push_back(timed.p);
  }
  sweep.packets = 1;
  return sweep;
}

}  // namespace licd::bag
