// ROS 1 bags written by Debian's python3-rosbag (write_ros1_bag.py), read by Ros1BagReader and
// converted by BagSource: every compression, every message type, topic choice, damage.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "bag_checks.hpp"
#include "licd/drivers/bag/ros1_bag.hpp"
#include "licd/drivers/vlp16/driver.hpp"
#include "temp_dir.hpp"

namespace {

using namespace bag_test;
using licd::bag::SensorKind;

struct Ros1Bag {
  TempDir dir;
  std::filesystem::path bag, json;
  YAML::Node content;
  bool skipped = false;
  explicit Ros1Bag(const std::string& compression) {
    bag = dir.path() / ("test_" + compression + ".bag");
    json = dir.path() / "content.json";
    const int rc = write_ros1_bag(bag, compression, json);
    skipped = rc == 77;
    if (!skipped) {
      EXPECT_EQ(rc, 0) << "write_ros1_bag.py failed";
      content = YAML::LoadFile(json.string());
    }
  }
  YAML::Node topic(const std::string& name) const { return content["topics"][name]; }
};

class Ros1BagCompression : public ::testing::TestWithParam<const char*> {};

TEST_P(Ros1BagCompression, EveryMessageTypeConverts) {
  Ros1Bag b(GetParam());
  if (b.skipped) GTEST_SKIP() << "python3-rosbag missing (scripts/install-deps.sh installs it)";
  auto reader = licd::bag::Ros1BagReader::open(b.bag);
  EXPECT_EQ(reader->topics().size(), b.content["topics"].size());
  licd::bag::BagMessage m;
  std::size_t n = 0;
  while (reader->next(m)) ++n;
  EXPECT_EQ(n, 63u);
  EXPECT_GT(reader->stats().chunks, 2u);
  EXPECT_EQ(reader->stats().damaged_records, 0u);
  EXPECT_EQ(reader->stats().out_of_order, 0u);

  check_imu(events_of(b.bag, topics("imu=/imu/data")), b.topic("/imu/data"));
  check_gray_images(events_of(b.bag, topics("camera=/cam0/image_raw")), b.topic("/cam0/image_raw"), 0);
  check_gray_images(events_of(b.bag, topics("camera=/cam0/image_mono16")), b.topic("/cam0/image_mono16"), 0);
  check_gray_images(events_of(b.bag, topics("camera=/cam0/image_raw/compressed_png")),
                    b.topic("/cam0/image_raw/compressed_png"), 0);
  check_gray_images(events_of(b.bag, topics("camera=/cam0/image_raw/compressed_jpeg")),
                    b.topic("/cam0/image_raw/compressed_jpeg"), 4.0);
  check_color_images(events_of(b.bag, topics("camera=/cam0/image_rgb8")), b.topic("/cam0/image_rgb8"), false);
  check_color_images(events_of(b.bag, topics("camera=/cam0/image_bgr8")), b.topic("/cam0/image_bgr8"), true);
  check_velodyne(events_of(b.bag, topics("lidar=/velodyne_packets")), b.topic("/velodyne_packets"));
  check_clouds(events_of(b.bag, topics("lidar=/velodyne_points")), b.topic("/velodyne_points"), "time");
}

INSTANTIATE_TEST_SUITE_P(Compressions, Ros1BagCompression, ::testing::Values("none", "bz2", "lz4"));

TEST(Ros1Bag, VelodyneScanPacketsGoThroughTheVlp16Decoder) {
  Ros1Bag b("lz4");
  if (b.skipped) GTEST_SKIP() << "python3-rosbag missing";
  std::vector<licd::LidarSweep> sweeps;
  licd::vlp16::Vlp16Driver driver({}, [&](licd::LidarSweep&& s) { sweeps.push_back(std::move(s)); });
  for (const auto& e : events_of(b.bag, topics("lidar=/velodyne_packets"))) {
    licd::vlp16::Datagram d;
    d.payload = e.bytes;
    d.arrival_ns = e.arrival_ns;
    d.dst_port = e.dst_port;
    driver.on_datagram(d);
  }
  driver.finish();
  EXPECT_EQ(driver.stats().data_packets, 3u * 76u);
  EXPECT_EQ(driver.stats().data_rejected_total(), 0u);
  ASSERT_GE(sweeps.size(), 3u);  // 228 packets of 4.8 deg: three full turns
  EXPECT_GT(sweeps[1].points.size(), 70u * 12u * 32u);
}

TEST(Ros1Bag, TheOnlyTopicOfAKindIsPickedAndAmbiguityIsReported) {
  Ros1Bag b("none");
  if (b.skipped) GTEST_SKIP() << "python3-rosbag missing";
  BagSource source(b.bag, {});
  EXPECT_EQ(source.topic(SensorKind::Imu), "/imu/data");
  EXPECT_FALSE(source.has(SensorKind::Camera));  // six camera topics
  EXPECT_FALSE(source.has(SensorKind::Lidar));   // packets and points
  EXPECT_EQ(source.bag_stats().topic_errors, 2u);
  ASSERT_FALSE(source.bag_stats().errors.empty());
  EXPECT_NE(source.bag_stats().errors[0].find("several camera topics"), std::string::npos) << source.bag_stats().errors[0];
  const auto events = drain(source);
  EXPECT_EQ(events.size(), 40u);
  EXPECT_EQ(source.bag_stats().other_messages, 23u);
}

TEST(Ros1Bag, ATopicOfTheWrongTypeIsRefusedAndTheRestReplays) {
  Ros1Bag b("none");
  if (b.skipped) GTEST_SKIP() << "python3-rosbag missing";
  BagSource source(b.bag, licd::recording::parse_topic_choice("imu=/cam0/image_raw,camera=/cam0/image_raw,lidar=/nope"));
  EXPECT_FALSE(source.has(SensorKind::Imu));
  EXPECT_EQ(source.topic(SensorKind::Camera), "/cam0/image_raw");
  EXPECT_EQ(source.bag_stats().topic_errors, 2u);
  const auto& errors = source.bag_stats().errors;
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_NE(errors[0].find("topic /cam0/image_raw is sensor_msgs/Image, not sensor_msgs/Imu"), std::string::npos)
      << errors[0];
  EXPECT_NE(errors[0].find(b.bag.string()), std::string::npos);
  EXPECT_NE(errors[1].find("no topic /nope"), std::string::npos) << errors[1];
  EXPECT_EQ(drain(source).size(), 3u);
}

TEST(Ros1Bag, ATruncatedBagReplaysWhatPrecedesTheCut) {
  Ros1Bag b("none");
  if (b.skipped) GTEST_SKIP() << "python3-rosbag missing";
  auto bytes = read_file(b.bag);
  const auto full = events_of(b.bag, topics("imu=/imu/data")).size();
  bytes.resize(bytes.size() * 6 / 10);  // a recorder killed mid-chunk: no index either
  const auto cut = b.dir.path() / "cut.bag";
  write_file(cut, bytes);
  BagSource source(cut, licd::recording::parse_topic_choice("camera=none,lidar=none"));
  EXPECT_EQ(source.topic(SensorKind::Imu), "/imu/data");  // found by the pre-scan
  const auto events = drain(source);
  EXPECT_GT(events.size(), 10u);
  EXPECT_LE(events.size(), full);
  EXPECT_EQ(source.container_stats().truncated_files, 1u);
  EXPECT_GT(source.container_stats().messages, 10u);
  EXPECT_LT(source.container_stats().messages, 63u);
  ASSERT_FALSE(source.bag_stats().errors.empty());
  EXPECT_NE(source.bag_stats().errors[0].find(cut.string() + " at offset "), std::string::npos) << source.bag_stats().errors[0];
}

TEST(Ros1Bag, AChunkWithABadLengthIsSkippedAndTheNextChunksReplay) {
  Ros1Bag b("bz2");
  if (b.skipped) GTEST_SKIP() << "python3-rosbag missing";
  auto bytes = read_file(b.bag);
  // rosbag writes the op field first: [header_len][4]["op=\x05"]...; find the second chunk.
  const std::string pattern("\x04\x00\x00\x00op=\x05", 8);
  auto it = std::search(bytes.begin(), bytes.end(), pattern.begin(), pattern.end());
  it = std::search(it + 1, bytes.end(), pattern.begin(), pattern.end());
  ASSERT_NE(it, bytes.end());
  const std::size_t start = static_cast<std::size_t>(it - bytes.begin()) - 4;
  std::uint32_t header_length = 0;
  std::memcpy(&header_length, &bytes[start], 4);
  const std::uint32_t bad = 0x7FFFFFF0u;
  std::memcpy(&bytes[start + 4 + header_length], &bad, 4);
  const auto damaged = b.dir.path() / "damaged.bag";
  write_file(damaged, bytes);

  const auto full = events_of(b.bag, topics("imu=/imu/data")).size();
  BagSource source(damaged, topics("imu=/imu/data"));
  const auto events = drain(source);
  EXPECT_GT(events.size(), 0u);
  EXPECT_LT(events.size(), full);  // the second chunk's samples are lost
  EXPECT_GE(source.container_stats().resyncs, 1u);
  const auto& errors = source.bag_stats().errors;
  ASSERT_FALSE(errors.empty());
  EXPECT_NE(errors[0].find("at offset " + std::to_string(start)), std::string::npos) << errors[0];
  // Only that chunk is lost: every later one is found again and decompressed.
  auto intact = licd::bag::Ros1BagReader::open(b.bag);
  auto hurt = licd::bag::Ros1BagReader::open(damaged);
  licd::bag::BagMessage m;
  while (intact->next(m)) {}
  while (hurt->next(m)) {}
  EXPECT_EQ(hurt->stats().chunks + 1, intact->stats().chunks);
  EXPECT_GT(intact->stats().chunks, 2u);
}

TEST(Ros1Bag, NotABagIsAClearError) {
  TempDir dir;
  write_file(dir.path() / "x.bag", {'#', 'R', 'O', 'S', 'B', 'A', 'G', ' ', 'V', '1', '.', '2', '\n'});
  try {
    BagSource source(dir.path() / "x.bag", {});
    FAIL() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("x.bag"), std::string::npos) << e.what();
  }
}

}  // namespace

namespace {

TEST(Ros1Bag, EventsComeInStampOrderThoughTheBagStoresReceiveOrder) {
  Ros1Bag b("lz4");
  if (b.skipped) GTEST_SKIP() << "python3-rosbag missing";
  // The writer receives each cloud 100 ms after its stamp, images 1 ms, IMU samples 0.3 ms.
  BagSource source(b.bag, topics("imu=/imu/data,camera=/cam0/image_raw,lidar=/velodyne_points"));
  const auto events = drain(source);
  ASSERT_EQ(events.size(), 40u + 3u + 2u);
  for (std::size_t i = 1; i < events.size(); ++i) ASSERT_LE(events[i - 1].arrival_ns, events[i].arrival_ns) << i;
  EXPECT_EQ(source.bag_stats().late_events, 0u);
  // The first cloud is received after IMU sample 20 but delivered before the samples stamped
  // after its first point.
  const auto receive = b.content["receive_ns"]["/velodyne_points"][0].as<std::int64_t>();
  ASSERT_GT(receive, b.topic("/imu/data")[19]["stamp_ns"].as<std::int64_t>());
  const auto sweep = std::find_if(events.begin(), events.end(), [](const Event& e) { return e.kind == Event::LidarSweepDecoded; });
  ASSERT_NE(sweep, events.end());
  EXPECT_LT(sweep - events.begin(), 19);
}

}  // namespace

namespace {

TEST(Ros1Bag, OpenReplaySourceDetectsTheBagAndPassesTheTopics) {
  Ros1Bag b("bz2");
  if (b.skipped) GTEST_SKIP() << "python3-rosbag missing";
  EXPECT_EQ(licd::recording::detect_replay_format(b.bag), "rosbag1");
  licd::recording::ReplaySourceOptions options;
  options.topics["camera"] = "/cam0/image_raw/compressed_png";
  options.topics["lidar"] = "/velodyne_packets";
  const auto source = licd::recording::open_replay_source(b.bag, options);
  const auto& contents = source->contents();
  EXPECT_EQ(contents.format, "rosbag1");
  EXPECT_TRUE(contents.imu);
  EXPECT_TRUE(contents.lidar);
  ASSERT_EQ(contents.cameras.size(), 1u);
  EXPECT_EQ(contents.cameras[0].name, "/cam0/image_raw/compressed_png");
  EXPECT_FALSE(contents.has_arrival_times);
  std::size_t n = 0;
  while (source->next()) ++n;
  EXPECT_EQ(n, 40u + 3u + 3u * 76u);
  EXPECT_EQ(source->stats().imu_records, 40u);
  EXPECT_EQ(source->stats().camera_frames, 3u);
  EXPECT_EQ(source->stats().lidar_records, 3u * 76u);
}

}  // namespace
