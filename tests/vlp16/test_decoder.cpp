// Decoder: real captures with known values, geometry, timing, interpolation, dual returns.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <numbers>
#include <vector>

#include "licd/drivers/vlp16/decoder.hpp"
#include "licd/drivers/vlp16/driver.hpp"
#include "licd/drivers/vlp16/source.hpp"
#include "vlp16_test_util.hpp"

namespace licd::vlp16 {
namespace {

using test::encode;
using test::make_packet;

constexpr double kDeg = std::numbers::pi / 180.0;

std::vector<std::vector<std::uint8_t>> pcap_payloads(const std::string& path) {
  std::vector<std::vector<std::uint8_t>> out;
  FileReadStats stats;
  EXPECT_TRUE(read_pcap(path, [&](const Datagram& d) { out.emplace_back(d.payload.begin(), d.payload.end()); }, stats));
  return out;
}

const DecodedReturn* find(const DecodedPacket& p, int block, int channel) {
  for (const auto& r : p.view()) {
    if (r.block == block && r.channel == channel) return &r;
  }
  return nullptr;
}

// The return of (block, channel); throws (a test failure) when it is missing.
const DecodedReturn& at(const DecodedPacket& p, int block, int channel) {
  const DecodedReturn* r = find(p, block, channel);
  if (r == nullptr) throw std::runtime_error("no return at block/channel");
  return *r;
}

TEST(Vlp16Decoder, RealSinglePcapMatchesTheKnownValues) {
  const auto path = test::shared_vlp16_dir() / "single.pcap";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data absent: " << path;
  const auto payloads = pcap_payloads(path);
  ASSERT_EQ(payloads.size(), 1U);
  RawDataPacket raw;
  ASSERT_EQ(parse_data_packet(payloads[0], raw), ParseStatus::Ok);
  EXPECT_EQ(raw.timestamp_us, 2467108343U);
  EXPECT_EQ(raw.blocks[0].azimuth_cdeg, 22970);
  EXPECT_EQ(raw.blocks[11].azimuth_cdeg, 23408);
  EXPECT_EQ(raw.return_mode, ReturnMode::Strongest);
  EXPECT_EQ(raw.product_id, kProductIdVlp16);

  PacketDecoder decoder;
  DecodedPacket decoded;
  decoder.decode(raw, decoded);
  const DecodedReturn& r0 = at(decoded, 0, 0);
  EXPECT_NEAR(r0.distance_m, 6.524, 1e-12);
  EXPECT_EQ(r0.reflectivity, 4);
  EXPECT_NEAR(r0.azimuth_deg, 229.70, 1e-12);  // first firing: the block azimuth itself
  EXPECT_DOUBLE_EQ(r0.time_offset_us(), 0.0);
  // Laser 0 at -15 deg with its +11.2 mm offset.
  const double xy = 6.524 * std::cos(-15 * kDeg);
  EXPECT_NEAR(r0.x, xy * std::cos(229.70 * kDeg), 1e-9);
  EXPECT_NEAR(r0.y, -xy * std::sin(229.70 * kDeg), 1e-9);
  EXPECT_NEAR(r0.z, 6.524 * std::sin(-15 * kDeg) + 0.0112, 1e-9);

  const DecodedReturn& r11 = at(decoded, 11, 28);
  EXPECT_NEAR(r11.distance_m, 51.470, 1e-12);
  EXPECT_EQ(r11.reflectivity, 9);
  EXPECT_EQ(r11.laser, 12);
  EXPECT_EQ(r11.ring, 6);
  // Last block: the previous block's advance is reused.
  const double gap = 23408 - raw.blocks[10].azimuth_cdeg;
  const double offset_in_block = 55.296 + 12 * 2.304;
  EXPECT_NEAR(r11.azimuth_deg, (23408 + gap * offset_in_block / 110.592) / 100.0, 1e-9);
  EXPECT_NEAR(r11.time_offset_us(), 11 * 110.592 + offset_in_block, 1e-9);
  EXPECT_EQ(decoder.stats().product_mismatch_packets, 0U);
}

TEST(Vlp16Decoder, InterpolatesAzimuthAcrossTheWrap) {
  // Blocks at 359.80, 0.20, ...: a block's second sequence lies half-way to the next block.
  RawDataPacket raw = make_packet(35980, 0, ReturnMode::Strongest, 40);
  PacketDecoder decoder;
  DecodedPacket out;
  decoder.decode(raw, out);
  EXPECT_NEAR(at(out, 0, 16).azimuth_deg, 0.0, 1e-9);
  EXPECT_NEAR(at(out, 0, 8).azimuth_deg, 359.80 + 0.40 * (8 * 2.304) / 110.592, 1e-9);
  for (const auto& r : out.view()) {
    EXPECT_GE(r.azimuth_deg, 0.0);
    EXPECT_LT(r.azimuth_deg, 360.0);
    // The point lies along its own interpolated azimuth.
    const double alpha = r.azimuth_deg * kDeg;
    const double xy = std::hypot(r.x, r.y);
    EXPECT_NEAR(r.x, xy * std::cos(alpha), 1e-9);
    EXPECT_NEAR(r.y, -xy * std::sin(alpha), 1e-9);
  }
}

TEST(Vlp16Decoder, DualReturnPairsShareTimingAndHonourTheSelection) {
  RawDataPacket raw = make_packet(1000, 0, ReturnMode::Dual, 40);
  // Pair (0,1) channel 3: last (even) stronger than the other; channel 4: identical returns.
  raw.blocks[0].reflectivity[3] = 200;
  raw.blocks[1].reflectivity[3] = 50;
  raw.blocks[1].distance_2mm[4] = raw.blocks[0].distance_2mm[4];
  raw.blocks[1].reflectivity[4] = raw.blocks[0].reflectivity[4];
  raw.blocks[0].distance_2mm[5] = 0;  // no last return: the other block still counts

  auto decode_with = [&](ReturnSelection selection) {
    DecoderConfig config;
    config.dual_selection = selection;
    PacketDecoder decoder(config);
    DecodedPacket out;
    decoder.decode(raw, out);
    return out;
  };
  const DecodedPacket all = decode_with(ReturnSelection::All);
  EXPECT_EQ(all.count, 12U * 32U - 1U);
  EXPECT_DOUBLE_EQ(at(all, 1, 7).time_offset_us(), at(all, 0, 7).time_offset_us());
  EXPECT_NEAR(at(all, 2, 0).time_offset_us(), 110.592, 1e-9);
  EXPECT_NEAR(at(all, 11, 31).time_offset_us(), 642.816, 1e-9);
  EXPECT_NEAR(at(all, 1, 0).azimuth_deg, 10.0, 1e-9);
  EXPECT_NEAR(at(all, 0, 16).azimuth_deg, 10.20, 1e-9);  // half of the pair's 0.40 deg
  EXPECT_TRUE(at(all, 0, 0).last_return);
  EXPECT_FALSE(at(all, 1, 0).last_return);

  const DecodedPacket last = decode_with(ReturnSelection::Last);
  for (const auto& r : last.view()) EXPECT_EQ(r.block % 2, 0);
  EXPECT_EQ(last.count, 6U * 32U - 1U);

  const DecodedPacket strongest = decode_with(ReturnSelection::Strongest);
  EXPECT_EQ(strongest.count, 6U * 32U);  // one per firing
  EXPECT_NE(find(strongest, 0, 3), nullptr);
  EXPECT_EQ(find(strongest, 1, 3), nullptr);
  EXPECT_NE(find(strongest, 1, 5), nullptr);
  EXPECT_NE(find(strongest, 1, 6), nullptr);  // odd block is the stronger (or equal) one

  const DecodedPacket both = decode_with(ReturnSelection::Both);
  EXPECT_EQ(both.count, all.count - 1U);  // the identical pair is reported once
  EXPECT_EQ(find(both, 1, 4), nullptr);
}

TEST(Vlp16Decoder, PuckHiResGeometryAndConfiguredModelWins) {
  RawDataPacket raw = make_packet(0, 0);
  raw.product_id = 0x21;  // seen from real VLP-16 firmware
  int warnings = 0;
  DecoderConfig config;
  config.model = Model::PuckHiRes;
  config.on_warning = [&](const std::string&) { ++warnings; };
  PacketDecoder decoder(config);
  DecodedPacket out;
  decoder.decode(raw, out);
  decoder.decode(raw, out);
  EXPECT_EQ(out.model, Model::PuckHiRes);
  EXPECT_EQ(warnings, 1);  // reported once
  EXPECT_EQ(decoder.stats().product_mismatch_packets, 2U);
  const DecodedReturn& r = at(out, 0, 13);  // laser 13: +8.67 deg, -6.5 mm
  const double d = r.distance_m;
  EXPECT_NEAR(r.z, d * std::sin(8.67 * kDeg) - 0.0065, 1e-9);

  // Without configuration the product byte decides.
  raw.product_id = kProductIdPuckHiRes;
  PacketDecoder by_byte;
  by_byte.decode(raw, out);
  EXPECT_EQ(out.model, Model::PuckHiRes);
  EXPECT_EQ(by_byte.stats().product_mismatch_packets, 0U);
}

TEST(Vlp16Decoder, ZeroDistancesAreNoReturns) {
  RawDataPacket raw = make_packet(0, 0);
  raw.blocks[3].distance_2mm.fill(0);
  PacketDecoder decoder;
  DecodedPacket out;
  decoder.decode(raw, out);
  EXPECT_EQ(out.count, 11U * 32U);
  EXPECT_EQ(find(out, 3, 0), nullptr);
}

TEST(Vlp16Decoder, ImplausibleAzimuthJumpsAreCountedNotInterpolated) {
  RawDataPacket raw = make_packet(0, 0);
  raw.blocks[4].azimuth_cdeg = 18000;  // half a turn in 110 us
  PacketDecoder decoder;
  DecodedPacket out;
  decoder.decode(raw, out);
  EXPECT_GE(decoder.stats().azimuth_gap_anomalies, 1U);
  EXPECT_NEAR(at(out, 3, 31).azimuth_deg, raw.blocks[3].azimuth_cdeg / 100.0, 1e-12);
}

// A rejected block (azimuth out of range) loses its own returns only; its neighbours
// interpolate over it with the mean advance.
TEST(Vlp16Decoder, ARejectedBlockLosesOnlyItsReturns) {
  auto bytes = encode(make_packet(1000, 0, ReturnMode::Strongest, 40));
  bytes[5 * 100 + 2] = 0xFF;  // block 5: azimuth 65535
  bytes[5 * 100 + 3] = 0xFF;
  RawDataPacket raw;
  ASSERT_EQ(parse_data_packet(bytes, raw), ParseStatus::Ok);
  PacketDecoder decoder;
  DecodedPacket out;
  decoder.decode(raw, out);
  EXPECT_EQ(out.count, static_cast<std::size_t>(11 * kChannelsPerBlock));
  EXPECT_EQ(find(out, 5, 0), nullptr);
  EXPECT_EQ(decoder.stats().rejected_blocks, 1U);
  EXPECT_EQ(decoder.stats().azimuth_gap_anomalies, 0U);
  // Block 4 (11.60 deg): its second sequence lies half-way to where block 5 would be.
  EXPECT_NEAR(at(out, 4, 16).azimuth_deg, 11.80, 1e-9);
  EXPECT_NEAR(at(out, 6, 0).azimuth_deg, 12.40, 1e-9);
}

// The real firmware's 36000 at the wrap decodes as 0 deg and keeps its 32 returns.
TEST(Vlp16Decoder, AzimuthAtTheWrapKeepsItsReturns) {
  auto bytes = encode(make_packet(35560, 0, ReturnMode::Strongest, 40));
  bytes[11 * 100 + 2] = 0xA0;  // 36000 = 0x8CA0
  bytes[11 * 100 + 3] = 0x8C;
  RawDataPacket raw;
  ASSERT_EQ(parse_data_packet(bytes, raw), ParseStatus::Ok);
  PacketDecoder decoder;
  DecodedPacket out;
  decoder.decode(raw, out);
  EXPECT_EQ(out.count, static_cast<std::size_t>(kReturnsPerPacket));
  EXPECT_NEAR(at(out, 11, 0).azimuth_deg, 0.0, 1e-9);
  EXPECT_NEAR(at(out, 10, 16).azimuth_deg, 359.80, 1e-9);
  EXPECT_EQ(decoder.stats().azimuth_gap_anomalies, 0U);
}

}  // namespace
}  // namespace licd::vlp16
