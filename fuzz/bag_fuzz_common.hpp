#pragma once
// Shared by the bag fuzzers: every message a container reader delivers is decoded as its
// topic's type; invariants of the results are checked (a crash or abort is a finding).
#include <cmath>
#include <cstdlib>

#include "licd/drivers/bag/bag_reader.hpp"
#include "licd/drivers/bag/ros_messages.hpp"

namespace bag_fuzz {

inline void decode_as(licd::bag::MessageType type, licd::bag::Encoding encoding, std::span<const std::uint8_t> data) {
  using licd::bag::MessageType;
  try {
    licd::bag::RosCursor in(encoding, data);
    switch (type) {
      case MessageType::Imu: {
        const auto s = licd::bag::decode_imu(in);
        if (!s.w_m.allFinite() || !s.a_m.allFinite()) std::abort();
        break;
      }
      case MessageType::Image:
      case MessageType::CompressedImage: {
        const auto f = type == MessageType::Image ? licd::bag::decode_image(in) : licd::bag::decode_compressed_image(in);
        if (f.image.empty() || f.image.pixels->size() < static_cast<std::size_t>(f.image.width) * f.image.height) {
          std::abort();
        }
        break;
      }
      case MessageType::VelodyneScan:
        for (const auto& p : licd::bag::decode_velodyne_scan(in)) {
          if (p.data.size() != licd::bag::kVelodynePacketBytes) std::abort();
          if (p.data.data() < data.data() || p.data.data() + p.data.size() > data.data() + data.size()) std::abort();
        }
        break;
      case MessageType::PointCloud2: {
        const auto sweep = licd::bag::decode_point_cloud2(in);
        for (const auto& p : sweep.points) {
          if (!(p.time_offset_s >= 0) || !std::isfinite(p.x)) std::abort();
        }
        break;
      }
      default: break;
    }
  } catch (const licd::bag::DecodeError&) {
  }
}

// Reads the whole bag, decoding each message by its topic's type.
inline void drain(licd::bag::BagReader& reader) {
  licd::bag::BagMessage m;
  while (reader.next(m)) {
    const auto& topics = reader.topics();
    if (m.topic >= topics.size()) std::abort();
    const auto& topic = topics[m.topic];
    if (topic.encoding) decode_as(licd::bag::message_type(topic.type), *topic.encoding, m.data);
  }
}

}  // namespace bag_fuzz
