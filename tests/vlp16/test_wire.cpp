// Wire format: byte-exact encoders, validating parsers, geometry and timing tables.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "vlp16_test_util.hpp"

namespace licd::vlp16 {
namespace {

using test::encode;
using test::make_packet;

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(Vlp16Wire, DataPacketRoundTripsByteExact) {
  RawDataPacket packet = make_packet(35990, 1234567, ReturnMode::Dual, 41);
  packet.product_id = kProductIdPuckHiRes;
  const auto bytes = encode(packet);
  EXPECT_EQ(bytes[0], 0xFF);
  EXPECT_EQ(bytes[1], 0xEE);
  EXPECT_EQ(bytes[1204], 0x39);
  EXPECT_EQ(bytes[1205], 0x24);

  RawDataPacket parsed;
  ASSERT_EQ(parse_data_packet(bytes, parsed), ParseStatus::Ok);
  EXPECT_EQ(parsed.timestamp_us, 1234567U);
  EXPECT_EQ(parsed.return_mode, ReturnMode::Dual);
  EXPECT_EQ(parsed.blocks[0].azimuth_cdeg, 35990);
  EXPECT_EQ(parsed.blocks[2].azimuth_cdeg, (35990 + 41) % 36000);
  EXPECT_EQ(parsed.blocks[7].distance_2mm[31], 1000 + 700 + 31);
  EXPECT_EQ(encode(parsed), bytes);
}

TEST(Vlp16Wire, RealPacketBinRoundTripsByteExact) {
  const auto path = test::shared_vlp16_dir() / "packet.bin";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data absent: " << path;
  const auto bytes = test::read_bytes(path);
  ASSERT_EQ(bytes.size(), kDataPacketSize);
  RawDataPacket parsed;
  ASSERT_EQ(parse_data_packet(bytes, parsed), ParseStatus::Ok);
  EXPECT_EQ(parsed.return_mode, ReturnMode::Strongest);
  EXPECT_EQ(parsed.product_id, kProductIdVlp16);
  const auto again = encode(parsed);
  EXPECT_TRUE(std::equal(again.begin(), again.end(), bytes.begin()));
}

TEST(Vlp16Wire, MalformedDataPacketsAreRejectedWithTheirReason) {
  const auto good = encode(make_packet(100, 5000));
  RawDataPacket out;
  out.timestamp_us = 77;

  std::vector<std::uint8_t> shorter(good.begin(), good.end() - 1);
  EXPECT_EQ(parse_data_packet(shorter, out), ParseStatus::WrongSize);
  std::vector<std::uint8_t> longer(good.begin(), good.end());
  longer.push_back(0);
  EXPECT_EQ(parse_data_packet(longer, out), ParseStatus::WrongSize);
  EXPECT_EQ(parse_data_packet({}, out), ParseStatus::WrongSize);

  auto bad_flag = good;
  bad_flag[5 * 100 + 1] = 0xDD;  // block 5 flag FF DD (upper bank of an HDL-32/64)
  EXPECT_EQ(parse_data_packet(bad_flag, out), ParseStatus::BadBlockFlag);

  auto bad_azimuth = good;
  for (int b = 0; b < kBlocksPerPacket; ++b) {
    bad_azimuth[static_cast<std::size_t>(b) * 100 + 2] = 0xA1;  // 36001 = 0x8CA1 everywhere
    bad_azimuth[static_cast<std::size_t>(b) * 100 + 3] = 0x8C;
  }
  EXPECT_EQ(parse_data_packet(bad_azimuth, out), ParseStatus::BadAzimuth);
  EXPECT_EQ(out.timestamp_us, 77U);  // untouched
  auto wrap = good;
  wrap[11 * 100 + 2] = 0xA0;  // 36000 = 0x8CA0: the firmware's 0 deg, not a bad packet
  wrap[11 * 100 + 3] = 0x8C;
  EXPECT_EQ(parse_data_packet(wrap, out), ParseStatus::Ok);

  auto bad_mode = good;
  bad_mode[1204] = 0x00;
  EXPECT_EQ(parse_data_packet(bad_mode, out), ParseStatus::BadReturnMode);

  auto bad_time = good;
  bad_time[1200] = 0x00;  // 3.6e9 = 0xD693A400
  bad_time[1201] = 0xA4;
  bad_time[1202] = 0x93;
  bad_time[1203] = 0xD6;
  EXPECT_EQ(parse_data_packet(bad_time, out), ParseStatus::BadTimestamp);
  // Rejections leave the output untouched.
  EXPECT_EQ(out.timestamp_us, 5000U);
}

void set_azimuth(std::array<std::uint8_t, kDataPacketSize>& bytes, int block, std::uint16_t cdeg) {
  bytes[static_cast<std::size_t>(block) * 100 + 2] = static_cast<std::uint8_t>(cdeg & 0xFF);
  bytes[static_cast<std::size_t>(block) * 100 + 3] = static_cast<std::uint8_t>(cdeg >> 8);
}

// Real VLP-16 firmware writes 36000 in the block at the wrap: 0 degrees, not a bad packet.
TEST(Vlp16Wire, AzimuthAtTheWrapIsZeroDegrees) {
  auto bytes = encode(make_packet(35560, 5000));  // block 11 would be at 36000
  set_azimuth(bytes, 11, 36000);
  RawDataPacket out;
  ASSERT_EQ(parse_data_packet(bytes, out), ParseStatus::Ok);
  EXPECT_EQ(out.blocks[11].azimuth_cdeg, 0);
  EXPECT_EQ(out.rejected_blocks, 0);
  EXPECT_EQ(out.blocks[11].distance_2mm[3], 1000 + 1100 + 3);
}

TEST(Vlp16Wire, AnOutOfRangeAzimuthRejectsOnlyItsBlock) {
  auto bytes = encode(make_packet(100, 5000));
  set_azimuth(bytes, 5, 36001);
  set_azimuth(bytes, 0, 65535);
  RawDataPacket out;
  ASSERT_EQ(parse_data_packet(bytes, out), ParseStatus::Ok);
  EXPECT_EQ(out.rejected_blocks, (1u << 5) | 1u);
  EXPECT_TRUE(block_rejected(out, 5));
  EXPECT_FALSE(block_rejected(out, 4));
  // Rejected blocks carry no returns and a neighbour's azimuth (the next one for block 0).
  EXPECT_EQ(out.blocks[5].distance_2mm[0], 0);
  EXPECT_EQ(out.blocks[5].azimuth_cdeg, out.blocks[4].azimuth_cdeg);
  EXPECT_EQ(out.blocks[0].azimuth_cdeg, out.blocks[1].azimuth_cdeg);
  EXPECT_EQ(out.blocks[6].azimuth_cdeg, 100 + 6 * 40);
  EXPECT_EQ(out.blocks[6].distance_2mm[2], 1000 + 600 + 2);
}

TEST(Vlp16Wire, PositionPacketRoundTripsByteExact) {
  RawPositionPacket packet;
  packet.timestamp_us = 2467110195U;
  packet.pps = PpsStatus::Locked;
  packet.nmea = "$GPRMC,214106,A,3707.8178,N,12139.2690,W,010.3,188.2,230715,013.8,E,D*05\r\n";
  std::array<std::uint8_t, kPositionPacketSize> bytes{};
  encode_position_packet(packet, bytes);
  EXPECT_EQ(bytes[202], 2);
  EXPECT_EQ(bytes[206], '$');
  EXPECT_EQ(bytes[205], 0);

  RawPositionPacket parsed;
  ASSERT_EQ(parse_position_packet(bytes, parsed), ParseStatus::Ok);
  EXPECT_EQ(parsed.timestamp_us, packet.timestamp_us);
  EXPECT_EQ(parsed.pps, PpsStatus::Locked);
  EXPECT_EQ(parsed.nmea, packet.nmea);
  std::array<std::uint8_t, kPositionPacketSize> again{};
  encode_position_packet(parsed, again);
  EXPECT_EQ(again, bytes);
}

TEST(Vlp16Wire, MalformedPositionPacketsAreRejected) {
  RawPositionPacket packet;
  packet.nmea = "$GPGGA";
  std::array<std::uint8_t, kPositionPacketSize> bytes{};
  encode_position_packet(packet, bytes);
  RawPositionPacket out;
  EXPECT_EQ(parse_position_packet(std::span(bytes).first(511), out), ParseStatus::WrongSize);
  auto bad_pps = bytes;
  bad_pps[202] = 4;
  EXPECT_EQ(parse_position_packet(bad_pps, out), ParseStatus::BadPpsStatus);
  auto bad_nmea = bytes;
  bad_nmea[208] = 0x01;
  EXPECT_EQ(parse_position_packet(bad_nmea, out), ParseStatus::BadNmea);
  auto bad_time = bytes;
  bad_time[201] = 0xFF;
  EXPECT_EQ(parse_position_packet(bad_time, out), ParseStatus::BadTimestamp);
  // An NMEA field running to the end of the packet is still bounded by the packet.
  auto unterminated = bytes;
  std::fill(unterminated.begin() + 206, unterminated.end(), std::uint8_t{'A'});
  ASSERT_EQ(parse_position_packet(unterminated, out), ParseStatus::Ok);
  EXPECT_EQ(out.nmea.size(), kPositionPacketSize - 206);
}

TEST(Vlp16Wire, LaserTablesFollowTheManuals) {
  const auto& vlp16 = laser_table(Model::Vlp16);
  EXPECT_NEAR(vlp16[0].elevation_rad, -15 * kDeg, 1e-12);
  EXPECT_NEAR(vlp16[1].elevation_rad, 1 * kDeg, 1e-12);
  EXPECT_NEAR(vlp16[15].elevation_rad, 15 * kDeg, 1e-12);
  EXPECT_DOUBLE_EQ(vlp16[0].vertical_offset_m, 0.0112);
  EXPECT_DOUBLE_EQ(vlp16[15].vertical_offset_m, -0.0112);
  const auto& hires = laser_table(Model::PuckHiRes);
  EXPECT_NEAR(hires[0].elevation_rad, -10 * kDeg, 1e-12);
  EXPECT_NEAR(hires[13].elevation_rad, 8.67 * kDeg, 1e-12);
  EXPECT_DOUBLE_EQ(hires[0].vertical_offset_m, 0.0074);
  // Rings sort lasers by elevation, and the offsets mirror around the middle.
  for (const auto* table : {&vlp16, &hires}) {
    std::array<int, kLasers> laser_of_ring{};
    for (int l = 0; l < kLasers; ++l) laser_of_ring[static_cast<std::size_t>(ring_of_laser(l))] = l;
    for (int r = 1; r < kLasers; ++r) {
      EXPECT_LT((*table)[static_cast<std::size_t>(laser_of_ring[static_cast<std::size_t>(r - 1)])]
                    .elevation_rad,
                (*table)[static_cast<std::size_t>(laser_of_ring[static_cast<std::size_t>(r)])]
                    .elevation_rad);
    }
    for (std::size_t l = 0; l < kLasers; ++l) {
      EXPECT_DOUBLE_EQ((*table)[l].vertical_offset_m, -(*table)[15 - l].vertical_offset_m);
    }
  }
}

TEST(Vlp16Wire, FiringTimingMatchesTheManualTables) {
  // Single return: block 0 channel 0 at 0, channel 15 at 34.56, channel 16 at 55.296,
  // block 1 at 110.592, block 11 channel 31 at 1306.368 (manual, Figure 9-9).
  EXPECT_DOUBLE_EQ(firing_offset_us(ReturnMode::Strongest, 0, 0), 0.0);
  EXPECT_NEAR(firing_offset_us(ReturnMode::Strongest, 0, 15), 34.56, 1e-9);
  EXPECT_NEAR(firing_offset_us(ReturnMode::Last, 0, 16), 55.296, 1e-9);
  EXPECT_NEAR(firing_offset_us(ReturnMode::Strongest, 1, 0), 110.592, 1e-9);
  EXPECT_NEAR(firing_offset_us(ReturnMode::Strongest, 11, 31), 1306.368, 1e-9);
  // Dual return: blocks 2k and 2k+1 share their firing times (Figure 9-10).
  EXPECT_NEAR(firing_offset_us(ReturnMode::Dual, 1, 0), 0.0, 1e-9);
  EXPECT_NEAR(firing_offset_us(ReturnMode::Dual, 2, 0), 110.592, 1e-9);
  EXPECT_NEAR(firing_offset_us(ReturnMode::Dual, 11, 31), 642.816, 1e-9);
  EXPECT_NEAR(packet_period_us(ReturnMode::Strongest), 1327.104, 1e-9);
  EXPECT_NEAR(packet_period_us(ReturnMode::Dual), 663.552, 1e-9);
}

TEST(Vlp16Wire, ProductIdsNameTheModels) {
  Model model = Model::PuckHiRes;
  EXPECT_TRUE(model_from_product_id(0x22, model));
  EXPECT_EQ(model, Model::Vlp16);
  EXPECT_TRUE(model_from_product_id(0x24, model));
  EXPECT_EQ(model, Model::PuckHiRes);
  EXPECT_FALSE(model_from_product_id(0x21, model));
  EXPECT_EQ(product_id_of(Model::Vlp16), 0x22);
}

}  // namespace
}  // namespace licd::vlp16
