// MCAP files written by the reference implementation (npm @mcap/core, CDR from
// @foxglove/rosmsg2-serialization and @foxglove/cdr; js/write_mcap.js), read by McapReader and
// converted by BagSource: every chunk compression, with and without summary and chunks,
// little- and big-endian CDR, every message type, unknown encodings, damage.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "bag_checks.hpp"
#include "licd/drivers/bag/mcap.hpp"
#include "temp_dir.hpp"

namespace {

using namespace bag_test;
using licd::bag::SensorKind;

struct McapFile {
  TempDir dir;
  std::filesystem::path file, json;
  YAML::Node content;
  bool skipped = false;
  explicit McapFile(const std::string& compression, const std::string& flags = "") {
    if (!node_writer_available()) {
      skipped = true;
      return;
    }
    file = dir.path() / ("test_" + compression + ".mcap");
    json = dir.path() / "content.json";
    const int rc = write_mcap(file, compression, json, flags);
    skipped = rc == 77;
    if (!skipped) {
      EXPECT_EQ(rc, 0) << "write_mcap.js failed";
      content = YAML::LoadFile(json.string());
    }
  }
  YAML::Node topic(const std::string& name) const { return content["topics"][name]; }
};

constexpr const char* kSkip = "node or tests/bags/js/node_modules missing (scripts/install-deps.sh installs them)";

class McapVariant : public ::testing::TestWithParam<std::pair<const char*, const char*>> {};

TEST_P(McapVariant, EveryMessageTypeConverts) {
  McapFile m(GetParam().first, GetParam().second);
  if (m.skipped) GTEST_SKIP() << kSkip;
  auto reader = licd::bag::McapReader::open(m.file);
  EXPECT_EQ(reader->topics().size(), m.content["topics"].size() + 1);  // and /imu/json
  licd::bag::BagMessage msg;
  std::size_t n = 0;
  while (reader->next(msg)) ++n;
  EXPECT_EQ(n, 3u * 40u + 4u * 3u + 3u + 2u * 2u);
  EXPECT_EQ(reader->stats().damaged_records, 0u);
  EXPECT_EQ(reader->stats().out_of_order, 0u);
  for (const auto& e : reader->stats().errors) ADD_FAILURE() << e;
  check_js_content(m.file, m.content);
}

INSTANTIATE_TEST_SUITE_P(Writers, McapVariant,
                         ::testing::Values(std::pair{"none", ""}, std::pair{"zstd", ""}, std::pair{"lz4", ""},
                                           std::pair{"zstd", "--no-summary"}, std::pair{"none", "--unchunked"}));

TEST(Mcap, AnUnknownMessageEncodingIsRefusedByName) {
  McapFile m("zstd");
  if (m.skipped) GTEST_SKIP() << kSkip;
  BagSource source(m.file, topics("imu=/imu/json"));
  EXPECT_FALSE(source.has(SensorKind::Imu));
  ASSERT_EQ(source.bag_stats().errors.size(), 1u);
  EXPECT_NE(source.bag_stats().errors[0].find("topic /imu/json has the unknown message encoding 'json'"), std::string::npos)
      << source.bag_stats().errors[0];
  EXPECT_EQ(source.bag_stats().topic_errors, 1u);
}

TEST(Mcap, SeveralImuTopicsNeedAName) {
  McapFile m("none");
  if (m.skipped) GTEST_SKIP() << kSkip;
  BagSource source(m.file, licd::recording::parse_topic_choice("camera=none,lidar=none"));
  EXPECT_FALSE(source.has(SensorKind::Imu));
  ASSERT_EQ(source.bag_stats().errors.size(), 1u);
  EXPECT_NE(source.bag_stats().errors[0].find("several imu topics (/imu/data, /imu/data_be, /imu/json)"), std::string::npos)
      << source.bag_stats().errors[0];
}

TEST(Mcap, ATruncatedFileReplaysWhatPrecedesTheCut) {
  McapFile m("lz4");
  if (m.skipped) GTEST_SKIP() << kSkip;
  auto bytes = read_file(m.file);
  bytes.resize(bytes.size() / 2);
  const auto cut = m.dir.path() / "cut.mcap";
  write_file(cut, bytes);
  BagSource source(cut, topics("imu=/imu/data"));  // no summary left: topics from the pre-scan
  EXPECT_TRUE(source.has(SensorKind::Imu));
  const auto events = drain(source);
  EXPECT_GT(events.size(), 5u);
  EXPECT_LT(source.container_stats().messages, 139u);
  EXPECT_EQ(source.container_stats().truncated_files, 1u);
  ASSERT_FALSE(source.bag_stats().errors.empty());
  EXPECT_NE(source.bag_stats().errors[0].find(cut.string() + " at offset "), std::string::npos) << source.bag_stats().errors[0];
}

TEST(Mcap, AChunkWithABadLengthIsSkippedAndTheNextChunksReplay) {
  McapFile m("zstd");
  if (m.skipped) GTEST_SKIP() << kSkip;
  auto bytes = read_file(m.file);
  // Walk the records to the second chunk (opcode 0x06) and break its length.
  std::size_t at = 8, seen = 0, chunk_at = 0;
  while (at + 9 <= bytes.size()) {
    std::uint64_t length = 0;
    std::memcpy(&length, &bytes[at + 1], 8);
    if (bytes[at] == 0x06 && ++seen == 2) {
      chunk_at = at;
      break;
    }
    at += 9 + length;
  }
  ASSERT_GT(chunk_at, 0u);
  const std::uint64_t bad = 1ull << 40;
  std::memcpy(&bytes[chunk_at + 1], &bad, 8);
  const auto damaged = m.dir.path() / "damaged.mcap";
  write_file(damaged, bytes);

  auto intact = licd::bag::McapReader::open(m.file);
  auto hurt = licd::bag::McapReader::open(damaged);
  licd::bag::BagMessage msg;
  while (intact->next(msg)) {}
  while (hurt->next(msg)) {}
  EXPECT_EQ(hurt->stats().chunks + 1, intact->stats().chunks);
  EXPECT_GT(intact->stats().chunks, 2u);
  EXPECT_EQ(hurt->stats().resyncs, 1u);
  ASSERT_FALSE(hurt->stats().errors.empty());
  EXPECT_NE(hurt->stats().errors[0].find("at offset " + std::to_string(chunk_at)), std::string::npos)
      << hurt->stats().errors[0];
}

}  // namespace
