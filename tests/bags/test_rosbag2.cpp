// rosbag2 folders: the sqlite3 storage (CDR from @foxglove/rosmsg2-serialization, databases
// written by Python's sqlite3 module with rosbag2's schema, write_rosbag2_db3.py), split over
// two files, and the mcap storage (@mcap/core); lone .db3 files; damaged folders.
#include <gtest/gtest.h>

#include <fstream>

#include "bag_checks.hpp"
#include "licd/drivers/bag/rosbag2.hpp"
#include "temp_dir.hpp"

namespace {

using namespace bag_test;
using licd::bag::SensorKind;

struct Rosbag2Folder {
  TempDir dir;
  std::filesystem::path folder, mcap, json;
  YAML::Node content;
  bool skipped = false;
  explicit Rosbag2Folder(int files) {
    if (!node_writer_available()) {
      skipped = true;
      return;
    }
    mcap = dir.path() / "source.mcap";
    json = dir.path() / "content.json";
    const auto lines = dir.path() / "messages.jsonl";
    folder = dir.path() / "bag";
    EXPECT_EQ(write_mcap(mcap, "zstd", json, "--messages-out=" + lines.string()), 0);
    EXPECT_EQ(run("/usr/bin/python3 " + (kBagTests / "write_rosbag2_db3.py").string() + " " + lines.string() + " " +
                  folder.string() + " " + std::to_string(files)),
              0);
    content = YAML::LoadFile(json.string());
  }
};

constexpr const char* kSkip = "node or tests/bags/js/node_modules missing (scripts/install-deps.sh installs them)";

TEST(Rosbag2, ASqliteFolderSplitOverTwoFilesConverts) {
  Rosbag2Folder b(2);
  if (b.skipped) GTEST_SKIP() << kSkip;
  ASSERT_TRUE(licd::bag::looks_like_bag(b.folder));
  auto reader = licd::bag::open_bag(b.folder);
  EXPECT_EQ(reader->topics().size(), b.content["topics"].size() + 1);
  licd::bag::BagMessage m;
  std::size_t n = 0;
  while (reader->next(m)) ++n;
  EXPECT_EQ(n, 139u);
  EXPECT_EQ(reader->stats().out_of_order, 0u);  // rows stored newest first, read by timestamp
  check_js_content(b.folder, b.content);
}

TEST(Rosbag2, ALoneDb3FileOpens) {
  Rosbag2Folder b(1);
  if (b.skipped) GTEST_SKIP() << kSkip;
  const auto db3 = b.folder / "bag_0.db3";
  ASSERT_TRUE(licd::bag::looks_like_bag(db3));
  check_imu(events_of(db3, topics("imu=/imu/data")), b.content["topics"]["/imu/data"]);
}

// The same content in an mcap-storage folder.
TEST(Rosbag2, AMcapStorageFolderOpens) {
  Rosbag2Folder b(1);
  if (b.skipped) GTEST_SKIP() << kSkip;
  const auto mcap_folder = b.dir.path() / "mcap_bag";
  std::filesystem::create_directories(mcap_folder);
  std::filesystem::copy_file(b.mcap, mcap_folder / "mcap_bag_0.mcap");
  std::ofstream(mcap_folder / "metadata.yaml") << "rosbag2_bagfile_information:\n  version: 5\n"
                                                  "  storage_identifier: mcap\n  relative_file_paths: [mcap_bag_0.mcap]\n";
  check_imu(events_of(mcap_folder, topics("imu=/imu/data")), b.content["topics"]["/imu/data"]);
  check_velodyne(events_of(mcap_folder, topics("lidar=/velodyne_packets")), b.content["topics"]["/velodyne_packets"]);
}

TEST(Rosbag2, AMissingOrDamagedFileIsCountedAndTheRestReplays) {
  Rosbag2Folder b(2);
  if (b.skipped) GTEST_SKIP() << kSkip;
  // The first database cut short (a full disk), the second intact.
  auto bytes = read_file(b.folder / "bag_0.db3");
  bytes.resize(bytes.size() / 3);
  write_file(b.folder / "bag_0.db3", bytes);
  BagSource source(b.folder, topics("imu=/imu/data"));
  const auto events = drain(source);
  EXPECT_GT(events.size(), 0u);
  EXPECT_LT(events.size(), 40u);
  ASSERT_FALSE(source.bag_stats().errors.empty());
  EXPECT_NE(source.bag_stats().errors[0].find("bag_0.db3"), std::string::npos) << source.bag_stats().errors[0];

  std::filesystem::remove(b.folder / "bag_1.db3");
  std::filesystem::remove(b.folder / "bag_0.db3");
  try {
    BagSource none(b.folder, {});
    FAIL() << "a folder without any readable file was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(b.folder.string()), std::string::npos) << e.what();
  }
}

}  // namespace
