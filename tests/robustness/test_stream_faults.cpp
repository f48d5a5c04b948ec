// Robustness: bytes from the wire that are not what they should be (issue 15, classes that
// already passed the probe, kept so that none comes back). Each is counted, none crashes.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "licd/daemon/pose_stream_checker.hpp"
#include "licd/drivers/vlp16/wire.hpp"
#include "licd/drivers/xsens/mtdata2.hpp"
#include "licd/drivers/xsens/stream_decoder.hpp"

namespace {

std::vector<std::uint8_t> random_bytes(std::mt19937& rng, std::size_t n) {
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<std::uint8_t> out(n);
  for (auto& b : out) b = static_cast<std::uint8_t>(byte(rng));
  return out;
}

TEST(StreamFaults, RandomDatagramsAreCountedInvalidByThePoseStreamChecker) {
  std::mt19937 rng(15);
  std::uniform_int_distribution<std::size_t> length(0, 1500);
  licd::daemon::PoseStreamChecker checker;
  constexpr int kDatagrams = 20000;
  for (int k = 0; k < kDatagrams; ++k) {
    const auto bytes = random_bytes(rng, length(rng));
    EXPECT_FALSE(checker.feed(bytes).record);
  }
  EXPECT_EQ(checker.stats().received, static_cast<std::uint64_t>(kDatagrams));
  EXPECT_EQ(checker.stats().invalid, static_cast<std::uint64_t>(kDatagrams));
}

TEST(StreamFaults, TruncatedAndOversizedVlp16PacketsAreRejectedBySize) {
  licd::vlp16::RawDataPacket out;
  std::mt19937 rng(16);
  for (const std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{100}, std::size_t{1205},
                              std::size_t{1207}, std::size_t{1248}, std::size_t{9000}, std::size_t{65507}}) {
    EXPECT_EQ(licd::vlp16::parse_data_packet(random_bytes(rng, n), out), licd::vlp16::ParseStatus::WrongSize) << n;
  }
}

TEST(StreamFaults, AFloodOfRandomVlp16SizedPacketsIsRejected) {
  std::mt19937 rng(17);
  licd::vlp16::RawDataPacket out;
  int accepted = 0;
  for (int k = 0; k < 20000; ++k) {
    accepted += licd::vlp16::parse_data_packet(random_bytes(rng, licd::vlp16::kDataPacketSize), out) ==
                licd::vlp16::ParseStatus::Ok;
  }
  EXPECT_EQ(accepted, 0);  // twelve FF EE flags at random: 2^-192
}

// Valid MTData2 frames with garbage between them and some checksums broken: every intact frame
// is decoded, the broken ones are counted, the garbage skipped.
TEST(StreamFaults, GarbageAndBadChecksumsOnTheSerialLineAreSkippedAndCounted) {
  std::mt19937 rng(18);
  std::vector<std::uint8_t> stream;
  int intact = 0, broken = 0;
  for (int k = 0; k < 400; ++k) {
    licd::xsens::MtData2Packet p;
    p.packet_counter = static_cast<std::uint16_t>(k);
    p.sample_time_fine = static_cast<std::uint32_t>(k * 25);
    p.acceleration = std::array<double, 3>{0.0, 0.0, 9.81};
    p.rate_of_turn = std::array<double, 3>{0.0, 0.0, 0.0};
    auto frame = licd::xsens::encode_mtdata2_frame(p);
    if (k % 10 == 3) {
      frame.back() ^= 0x5A;  // checksum byte
      ++broken;
    } else {
      ++intact;
    }
    stream.insert(stream.end(), frame.begin(), frame.end());
    if (k % 7 == 0) {
      auto garbage = random_bytes(rng, 1 + k % 50);
      for (auto& b : garbage) b = b == 0xFA ? 0x00 : b;  // no false preamble: the count stays exact
      stream.insert(stream.end(), garbage.begin(), garbage.end());
    }
  }
  licd::xsens::XsensStreamDecoder decoder;
  int decoded = 0;
  for (std::size_t at = 0; at < stream.size(); at += 97) {  // arbitrary read boundaries
    const std::size_t n = std::min<std::size_t>(97, stream.size() - at);
    decoder.push(std::span<const std::uint8_t>(stream.data() + at, n), 0,
                 [&decoded](const licd::xsens::MtData2Packet&, const std::optional<licd::ImuSample>&) { ++decoded; });
  }
  EXPECT_EQ(decoded, intact);
  EXPECT_GE(decoder.stats().framer.bad_checksums, static_cast<std::uint64_t>(broken));
  EXPECT_GT(decoder.stats().framer.bytes_skipped, 0u);
}

}  // namespace
