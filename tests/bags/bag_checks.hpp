#pragma once
// Checks of converted bag events against the writers' JSON description (bag_content.py,
// js/write_mcap.js write the same schema).
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "bag_test_support.hpp"
#include "licd/drivers/recording/bag_source.hpp"

namespace bag_test {

using licd::recording::BagSource;
using licd::recording::Event;
using licd::recording::TopicChoice;

// The named kinds only: the others "none".
inline TopicChoice topics(const std::string& spec) {
  auto choice = licd::recording::parse_topic_choice(spec);
  for (auto* kind : {&choice.imu, &choice.camera, &choice.lidar}) {
    if (kind->empty()) *kind = "none";
  }
  return choice;
}

inline std::vector<Event> events_of(const std::filesystem::path& bag, const TopicChoice& choice) {
  BagSource source(bag, choice);
  auto events = drain(source);
  EXPECT_EQ(source.bag_stats().undecodable_messages, 0u);
  for (const auto& e : source.bag_stats().errors) ADD_FAILURE() << e;
  return events;
}

inline void check_imu(const std::vector<Event>& events, const YAML::Node& samples) {
  ASSERT_EQ(events.size(), samples.size());
  for (std::size_t i = 0; i < events.size(); ++i) {
    const auto& e = events[i];
    ASSERT_EQ(e.kind, Event::ImuDecoded);
    const auto& s = samples[i];
    EXPECT_EQ(e.imu.stamp.sensor_ns, s["stamp_ns"].as<std::int64_t>());
    EXPECT_EQ(e.imu.stamp.host_ns, s["stamp_ns"].as<std::int64_t>());
    EXPECT_EQ(e.imu.stamp.arrival_ns, e.imu.stamp.sensor_ns);  // a bag has no host arrival time
    EXPECT_EQ(e.arrival_ns, e.imu.stamp.sensor_ns);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(e.imu.w_m[k], s["w"][k].as<double>());
      EXPECT_EQ(e.imu.a_m[k], s["a"][k].as<double>());
    }
  }
}

// max_mean_error 0: exact pixels; above: lossy codec (JPEG).
inline void check_gray_images(const std::vector<Event>& events, const YAML::Node& images, double max_mean_error) {
  ASSERT_EQ(events.size(), images.size());
  for (std::size_t i = 0; i < events.size(); ++i) {
    const auto& frame = events[i].frame;
    ASSERT_EQ(events[i].kind, Event::CameraImage);
    EXPECT_EQ(frame.stamp.sensor_ns, images[i]["stamp_ns"].as<std::int64_t>());
    ASSERT_EQ(frame.image.width, images[i]["width"].as<int>());
    ASSERT_EQ(frame.image.height, images[i]["height"].as<int>());
    const auto gray = images[i]["gray"].as<std::vector<int>>();
    double error = 0;
    for (int v = 0; v < frame.image.height; ++v) {
      for (int u = 0; u < frame.image.width; ++u) {
        const int expected = gray[static_cast<std::size_t>(v * frame.image.width + u)];
        const int got = frame.image.at(u, v);
        if (max_mean_error == 0) {
          ASSERT_EQ(got, expected) << "pixel " << u << "," << v;
        }
        error += std::abs(got - expected);
      }
    }
    EXPECT_LE(error / static_cast<double>(gray.size()), max_mean_error);
  }
}

// Interleaved colour against ITU-R BT.601 luma (0.299 R + 0.587 G + 0.114 B), +-1.
inline void check_color_images(const std::vector<Event>& events, const YAML::Node& images, bool bgr) {
  ASSERT_EQ(events.size(), images.size());
  for (std::size_t i = 0; i < events.size(); ++i) {
    const auto& image = events[i].frame.image;
    const auto c = images[i]["interleaved"].as<std::vector<int>>();
    ASSERT_EQ(image.width, images[i]["width"].as<int>());
    for (int v = 0; v < image.height; ++v) {
      for (int u = 0; u < image.width; ++u) {
        const std::size_t at = static_cast<std::size_t>(v * image.width + u) * 3;
        const double r = c[at + (bgr ? 2 : 0)], g = c[at + 1], b = c[at + (bgr ? 0 : 2)];
        ASSERT_NEAR(image.at(u, v), 0.299 * r + 0.587 * g + 0.114 * b, 1.0) << u << "," << v;
      }
    }
  }
}

inline void check_velodyne(const std::vector<Event>& events, const YAML::Node& scans) {
  std::size_t k = 0;
  for (const auto& scan : scans) {
    for (const auto& packet : scan["packets"]) {
      ASSERT_LT(k, events.size());
      const auto& e = events[k++];
      ASSERT_EQ(e.kind, Event::LidarUdp);
      EXPECT_EQ(e.dst_port, 2368);
      EXPECT_EQ(e.arrival_ns, packet["stamp_ns"].as<std::int64_t>());
      ASSERT_EQ(e.bytes, hex(packet["data"].as<std::string>()));
    }
  }
  EXPECT_EQ(k, events.size());
}

inline void check_clouds(const std::vector<Event>& events, const YAML::Node& clouds, const char* time_field) {
  ASSERT_EQ(events.size(), clouds.size());
  for (std::size_t i = 0; i < events.size(); ++i) {
    ASSERT_EQ(events[i].kind, Event::LidarSweepDecoded);
    const auto& sweep = events[i].sweep;
    const auto header_ns = clouds[i]["stamp_ns"].as<std::int64_t>();
    struct P { double t, x, y, z; int ring; };
    std::vector<P> expected;
    for (const auto& p : clouds[i]["points"]) {
      expected.push_back({p[time_field].as<double>(), p["x"].as<double>(), p["y"].as<double>(), p["z"].as<double>(),
                          p["ring"].as<int>()});
    }
    std::stable_sort(expected.begin(), expected.end(), [](const P& a, const P& b) { return a.t < b.t; });
    ASSERT_EQ(sweep.points.size(), expected.size());
    const bool nanoseconds = std::string(time_field) == "t";
    const double t0_s = nanoseconds ? expected.front().t * 1e-9 : expected.front().t;
    EXPECT_NEAR(static_cast<double>(sweep.stamp.sensor_ns - header_ns) * 1e-9, t0_s, 1e-6);
    for (std::size_t j = 0; j < expected.size(); ++j) {
      const auto& p = sweep.points[j];
      EXPECT_NEAR(p.x, expected[j].x, 1e-5);
      EXPECT_NEAR(p.y, expected[j].y, 1e-5);
      EXPECT_NEAR(p.z, expected[j].z, 1e-5);
      EXPECT_EQ(p.ring, expected[j].ring);
      const double t_s = nanoseconds ? expected[j].t * 1e-9 : expected[j].t;
      EXPECT_NEAR(p.time_offset_s, t_s - t0_s, 1e-6);
      EXPECT_GE(p.time_offset_s, 0.0f);
    }
  }
}

// Everything js/write_mcap.js writes, read back from `bag` (MCAP or a rosbag2 folder).
inline void check_js_content(const std::filesystem::path& bag, const YAML::Node& content) {
  const auto topic = [&](const char* name) { return content["topics"][name]; };
  check_imu(events_of(bag, topics("imu=/imu/data")), topic("/imu/data"));
  check_imu(events_of(bag, topics("imu=/imu/data_be")), topic("/imu/data_be"));
  check_gray_images(events_of(bag, topics("camera=/cam0/image_raw")), topic("/cam0/image_raw"), 0);
  check_gray_images(events_of(bag, topics("camera=/cam0/image_mono16")), topic("/cam0/image_mono16"), 0);
  check_gray_images(events_of(bag, topics("camera=/cam0/image_raw/compressed_png")),
                    topic("/cam0/image_raw/compressed_png"), 0);
  check_color_images(events_of(bag, topics("camera=/cam0/image_rgb8")), topic("/cam0/image_rgb8"), false);
  check_velodyne(events_of(bag, topics("lidar=/velodyne_packets")), topic("/velodyne_packets"));
  check_clouds(events_of(bag, topics("lidar=/os_cloud_node/points")), topic("/os_cloud_node/points"), "t");
  check_clouds(events_of(bag, topics("lidar=/hesai/pandar")), topic("/hesai/pandar"), "timestamp");
}

}  // namespace bag_test
