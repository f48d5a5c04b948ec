#include <gtest/gtest.h>

#include "licd/daemon/pose_datagram.hpp"
#include "licd/daemon/pose_stream_checker.hpp"
#include "pose_fixtures.hpp"

namespace licd::daemon {
namespace {

std::uint32_t read_u32(const std::vector<std::uint8_t>& b, std::size_t at) {
  return b[at] | (b[at + 1] << 8) | (b[at + 2] << 16) | (static_cast<std::uint32_t>(b[at + 3]) << 24);
}

TEST(PoseDatagram, Crc32MatchesTheStandardCheckValue) {
  const std::string check = "123456789";
  EXPECT_EQ(crc32({reinterpret_cast<const std::uint8_t*>(check.data()), check.size()}), 0xCBF43926u);
}

TEST(PoseDatagram, LayoutIsLittleEndianAtDocumentedOffsets) {
  const PoseRecord r = test::sample_pose(0x01020304);
  const auto bytes = encode_pose_datagram(r);
  ASSERT_EQ(bytes.size(), kPoseDatagramSize);
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 4), "LICP");
  EXPECT_EQ(bytes[4], 1);  // version, low byte first
  EXPECT_EQ(bytes[5], 0);
  EXPECT_EQ(bytes[6] | (bytes[7] << 8), 232);  // revision 2
  EXPECT_EQ(bytes[8], 0x04);  // sequence, little-endian
  EXPECT_EQ(bytes[11], 0x01);
  EXPECT_EQ(bytes[12], 1);   // tracking
  EXPECT_EQ(bytes[13], 3);   // imu | lidar
  EXPECT_EQ(bytes[14], 3);   // reset counter
  double x = 0;
  std::uint64_t bits = 0;
  for (int i = 7; i >= 0; --i) bits = (bits << 8) | bytes[32 + static_cast<std::size_t>(i)];
  std::memcpy(&x, &bits, sizeof x);
  EXPECT_EQ(x, 12.5);
  EXPECT_EQ(bytes[220], 1);  // health state: tracking
  EXPECT_EQ(bytes[221], 0);  // cause: none
  EXPECT_EQ(read_u32(bytes, 228), crc32(std::span(bytes).first(228)));
}

PoseRecord degenerate_pose() {
  PoseRecord r = test::sample_pose();
  r.status = TrackingStatus::kRecovering;
  r.cause = HealthCause::kDegenerate;
  r.cause_sensors = kSensorLidar;
  r.unconstrained_count = 1;
  r.unconstrained_inG = {0.6f, -0.8f, 0.0f};
  return r;
}

TEST(PoseDatagram, HealthBlockRoundTripsAndOldReadersSeeALegacyStatus) {
  const PoseRecord r = degenerate_pose();
  const auto bytes = encode_pose_datagram(r);
  EXPECT_EQ(bytes[12], 2);  // the revision-1 status byte: recovering reads as degraded
  EXPECT_EQ(bytes[220], 4);
  EXPECT_EQ(bytes[221], static_cast<std::uint8_t>(HealthCause::kDegenerate));
  EXPECT_EQ(bytes[222], kSensorLidar);
  EXPECT_EQ(static_cast<std::int8_t>(bytes[225]), -102);  // -0.8 * 127
  const auto d = decode_pose_datagram(bytes);
  ASSERT_TRUE(d.record) << to_string(d.error);
  EXPECT_EQ(d.record->status, TrackingStatus::kRecovering);
  EXPECT_EQ(d.record->cause, HealthCause::kDegenerate);
  EXPECT_EQ(d.record->cause_sensors, kSensorLidar);
  EXPECT_EQ(d.record->unconstrained_count, 1);
  EXPECT_NEAR(d.record->unconstrained_inG[1], -0.8, 0.01);
}

// A revision-1 datagram (224 bytes, as licd sent before the health block): still accepted.
TEST(PoseDatagram, AcceptsRevisionOneDatagrams) {
  auto bytes = encode_pose_datagram(degenerate_pose());
  bytes.resize(224);
  bytes[6] = 224;
  bytes[7] = 0;
  const std::uint32_t crc = crc32(std::span(bytes).first(220));
  for (int i = 0; i < 4; ++i) bytes[220 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(crc >> (8 * i));
  const auto d = decode_pose_datagram(bytes);
  ASSERT_TRUE(d.record) << to_string(d.error);
  EXPECT_EQ(d.record->status, TrackingStatus::kDegraded);
  EXPECT_EQ(d.record->cause, HealthCause::kNone);
}

TEST(PoseDatagram, RejectsOutOfRangeCause) {
  auto bytes = encode_pose_datagram(test::sample_pose());
  bytes[221] = kMaxHealthCause + 1;
  const std::uint32_t crc = crc32(std::span(bytes).first(228));
  for (int i = 0; i < 4; ++i) bytes[228 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(crc >> (8 * i));
  EXPECT_EQ(decode_pose_datagram(bytes).error, PoseDecodeError::kBadStatus);
}

TEST(PoseDatagram, RoundTripsEveryField) {
  const PoseRecord r = test::sample_pose();
  const auto decoded = decode_pose_datagram(encode_pose_datagram(r));
  ASSERT_TRUE(decoded.record) << to_string(decoded.error);
  const PoseRecord& d = *decoded.record;
  EXPECT_EQ(d.sequence, r.sequence);
  EXPECT_EQ(d.monotonic_ns, r.monotonic_ns);
  EXPECT_EQ(d.utc_ns, r.utc_ns);
  EXPECT_EQ(d.p_IinG, r.p_IinG);
  EXPECT_EQ(d.q_ItoG_xyzw, r.q_ItoG_xyzw);
  EXPECT_EQ(d.v_IinG, r.v_IinG);
  EXPECT_EQ(d.w_inI, r.w_inI);
  EXPECT_EQ(d.status, r.status);
  EXPECT_EQ(d.sensors, r.sensors);
  EXPECT_EQ(d.reset_counter, r.reset_counter);
  EXPECT_EQ(d.cause, r.cause);
  // Covariance travels as float: relative precision ~6e-8, and comes back symmetric.
  for (int i = 0; i < 36; ++i) {
    EXPECT_NEAR(d.cov_pose[i], r.cov_pose[i], 1e-7 * std::abs(r.cov_pose[i]) + 1e-12) << i;
  }
  EXPECT_TRUE(pose_covariance(d).isApprox(pose_covariance(d).transpose(), 0.0));
}

TEST(PoseDatagram, RejectsCorruptionWithTheRightReason) {
  const auto good = encode_pose_datagram(test::sample_pose());
  auto flipped = good;
  flipped[100] ^= 0x10;
  EXPECT_EQ(decode_pose_datagram(flipped).error, PoseDecodeError::kBadCrc);
  EXPECT_EQ(decode_pose_datagram(std::span(good).first(100)).error, PoseDecodeError::kTooShort);
  EXPECT_EQ(decode_pose_datagram(std::span(good).first(3)).error, PoseDecodeError::kTooShort);
  auto magic = good;
  magic[0] = 'X';
  EXPECT_EQ(decode_pose_datagram(magic).error, PoseDecodeError::kBadMagic);
  auto version = good;
  version[4] = 2;
  EXPECT_EQ(decode_pose_datagram(version).error, PoseDecodeError::kUnsupportedVersion);
  auto longer = good;
  longer.push_back(0);
  EXPECT_EQ(decode_pose_datagram(longer).error, PoseDecodeError::kLengthMismatch);
}

TEST(PoseDatagram, RejectsOutOfRangeStatusEvenWithValidCrc) {
  auto bytes = encode_pose_datagram(test::sample_pose());
  bytes[12] = 7;
  const std::uint32_t crc = crc32(std::span(bytes).first(228));
  for (int i = 0; i < 4; ++i) bytes[228 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(crc >> (8 * i));
  EXPECT_EQ(decode_pose_datagram(bytes).error, PoseDecodeError::kBadStatus);
}

TEST(PoseDatagram, UpperTriangleIndexCoversAllTwentyOneSlots) {
  std::vector<int> hits(21, 0);
  for (std::size_t r = 0; r < 6; ++r)
    for (std::size_t c = r; c < 6; ++c) ++hits.at(upper_triangle_index(r, c));
  for (int h : hits) EXPECT_EQ(h, 1);
  EXPECT_EQ(upper_triangle_index(0, 5), 5u);
  EXPECT_EQ(upper_triangle_index(1, 1), 6u);
  EXPECT_EQ(upper_triangle_index(5, 5), 20u);
}

TEST(PoseJson, IsOneLineWithTheFields) {
  PoseRecord r = test::sample_pose(7);
  r.sensors = kSensorImu | kSensorCamera;
  r.p_IinG[1] = std::numeric_limits<double>::quiet_NaN();
  const std::string line = encode_pose_json(r);
  ASSERT_FALSE(line.empty());
  EXPECT_EQ(line.back(), '\n');
  EXPECT_EQ(line.find('\n'), line.size() - 1);
  EXPECT_NE(line.find("\"seq\":7,"), std::string::npos);
  EXPECT_NE(line.find("\"status\":\"tracking\""), std::string::npos);
  EXPECT_NE(line.find("\"sensors\":[\"imu\",\"camera\"]"), std::string::npos);
  EXPECT_NE(line.find("\"p_IinG\":[12.5,null,1.75]"), std::string::npos);
  EXPECT_NE(line.find("\"q_ItoG_wxyz\":["), std::string::npos);
  EXPECT_EQ(json_pose_sequence(line), 7u);
}

TEST(PoseStreamChecker, CountsGapsReordersAndCorruption) {
  PoseStreamChecker checker;
  for (std::uint32_t seq : {10u, 11u, 14u, 12u, 15u}) {
    const auto bytes = encode_pose_datagram(test::sample_pose(seq));
    EXPECT_EQ(checker.feed(bytes).format, CheckedPose::Format::kBinary);
  }
  auto bad = encode_pose_datagram(test::sample_pose(16));
  bad[50] ^= 1;
  EXPECT_EQ(checker.feed(bad).format, CheckedPose::Format::kInvalid);
  const std::string json = encode_pose_json(test::sample_pose(17));
  const auto pose = checker.feed({reinterpret_cast<const std::uint8_t*>(json.data()), json.size()});
  EXPECT_EQ(pose.format, CheckedPose::Format::kJson);
  EXPECT_EQ(pose.gap, 1u);  // 16 was corrupted, so it counts as lost
  const auto& s = checker.stats();
  EXPECT_EQ(s.received, 7u);
  EXPECT_EQ(s.valid, 6u);
  EXPECT_EQ(s.crc_errors, 1u);
  EXPECT_EQ(s.lost, 3u);  // 12 and 13 skipped at 14, 16 skipped at 17
  EXPECT_EQ(s.out_of_order, 1u);  // 12 after 14
}

TEST(PoseStreamChecker, SequenceWrapAroundIsNotAGap) {
  PoseStreamChecker checker;
  checker.feed(encode_pose_datagram(test::sample_pose(0xFFFFFFFFu)));
  const auto pose = checker.feed(encode_pose_datagram(test::sample_pose(0)));
  EXPECT_EQ(pose.gap, 0u);
  EXPECT_EQ(checker.stats().lost, 0u);
}

TEST(PoseStreamChecker, RejectsJsonThatIsNotAPose) {
  PoseStreamChecker checker;
  const std::string junk = "{\"type\":\"other\",\"seq\":3}";
  EXPECT_EQ(checker.feed({reinterpret_cast<const std::uint8_t*>(junk.data()), junk.size()}).format,
            CheckedPose::Format::kInvalid);
  EXPECT_FALSE(json_pose_sequence("{\"type\":\"licd.pose\",\"seq\":x}"));
}

}  // namespace
}  // namespace licd::daemon
