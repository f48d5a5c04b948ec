// lic-inspect vlp16 / vlp16-position on the real captures: the exact output formats.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "vlp16_test_util.hpp"

namespace {

std::string run(const std::string& command) {
  std::string out;
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  ::pclose(pipe);
  return out;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

TEST(Vlp16Inspect, CsvOfTheRealPacket) {
  const auto path = licd::vlp16::test::shared_vlp16_dir() / "single.pcap";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data absent: " << path;
  const auto out = lines(run(std::string(LICD_INSPECT_EXE) + " vlp16 " + path.string() + " 2>/dev/null"));
  ASSERT_GT(out.size(), 2U);
  EXPECT_EQ(out[0], "packet,block,channel,laser,time_us,azimuth_deg,distance_m,reflectivity,x,y,z");
  EXPECT_EQ(out[1].rfind("0,0,0,0,2467108343.000,229.700000,6.524,4,", 0), 0U) << out[1];
  bool found = false;
  for (const auto& l : out) {
    if (l.rfind("0,11,28,12,", 0) == 0) {
      found = true;
      EXPECT_NE(l.find(",51.470,9,"), std::string::npos) << l;
    }
  }
  EXPECT_TRUE(found);
  EXPECT_EQ(out.size(), 1U + 260U);  // one row per return with distance > 0

  const std::string summary =
      run(std::string(LICD_INSPECT_EXE) + " vlp16 " + path.string() + " 2>&1 >/dev/null");
  EXPECT_NE(summary.find("packets: 1\n"), std::string::npos) << summary;
  EXPECT_NE(summary.find("returns: 260\n"), std::string::npos);
  EXPECT_NE(summary.find("return mode: strongest\n"), std::string::npos);
  EXPECT_NE(summary.find("product id: 0x22\n"), std::string::npos);
  EXPECT_NE(summary.find("gaps: 0"), std::string::npos);
}

TEST(Vlp16Inspect, JsonOfTheRealPositionPacket) {
  const auto path = licd::vlp16::test::shared_vlp16_dir() / "position.pcap";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data absent: " << path;
  const auto out =
      lines(run(std::string(LICD_INSPECT_EXE) + " vlp16-position " + path.string() + " 2>/dev/null"));
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0],
            "{\"timestamp_us\": 2467110195, \"pps\": \"locked\", \"nmea\": "
            "\"$GPRMC,214106,A,3707.8178,N,12139.2690,W,010.3,188.2,230715,013.8,E,D*05\"}");
}

// `packet` is the index among the capture's data packets, rejected ones included: the
// numbering does not shift after a bad packet. A block with an out-of-range azimuth loses
// its own returns only; 36000 at the wrap is 0 deg.
TEST(Vlp16Inspect, PacketNumbersCountRejectedPacketsAndBlocksAreRejectedAlone) {
  using namespace licd::vlp16;
  std::vector<std::uint8_t> file;
  for (int k = 0; k < 3; ++k) {
    auto bytes = test::encode(test::make_packet(35560, 1000 + 1327 * static_cast<std::uint32_t>(k)));
    if (k == 1) bytes[1204] = 0x00;  // bad return mode: the whole packet is rejected
    if (k == 2) {
      bytes[11 * 100 + 2] = 0xA0;  // 36000 at the wrap
      bytes[11 * 100 + 3] = 0x8C;
      bytes[3 * 100 + 2] = 0xFF;  // 65535: block 3 alone is rejected
      bytes[3 * 100 + 3] = 0xFF;
    }
    file.insert(file.end(), bytes.begin(), bytes.end());
  }
  const auto path = std::filesystem::path(::testing::TempDir()) / "inspect_numbering.bin";
  {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(file.data()), static_cast<std::streamsize>(file.size()));
  }
  const auto rows = lines(run(std::string(LICD_INSPECT_EXE) + " vlp16 " + path.string() + " 2>/dev/null"));
  std::size_t first = 0, third = 0, third_block3 = 0, third_block11 = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (rows[i].rfind("0,", 0) == 0) ++first;
    EXPECT_NE(rows[i].rfind("1,", 0), 0U) << "rejected packet 1 printed: " << rows[i];
    if (rows[i].rfind("2,", 0) == 0) {
      ++third;
      if (rows[i].rfind("2,3,", 0) == 0) ++third_block3;
      if (rows[i].rfind("2,11,", 0) == 0) {
        ++third_block11;
        std::vector<std::string> fields;
        std::istringstream row(rows[i]);
        for (std::string f; std::getline(row, f, ',');) fields.push_back(f);
        ASSERT_GT(fields.size(), 5U);
        EXPECT_LT(std::stod(fields[5]), 0.5) << rows[i];  // azimuth_deg: 0.00 .. 0.36
      }
    }
  }
  EXPECT_EQ(first, 384U);
  EXPECT_EQ(third, 384U - 32U);
  EXPECT_EQ(third_block3, 0U);
  EXPECT_EQ(third_block11, 32U);
  const std::string summary = run(std::string(LICD_INSPECT_EXE) + " vlp16 " + path.string() + " 2>&1 >/dev/null");
  EXPECT_NE(summary.find("packets: 2\n"), std::string::npos) << summary;
  EXPECT_NE(summary.find("rejected blocks (azimuth > 36000): 1"), std::string::npos) << summary;
  std::filesystem::remove(path);
}

}  // namespace
