// HMAC-SHA256 authentication of pose datagrams: signed datagrams verify, every alteration and
// every forgery without the key is rejected and counted, keys are refused when others can
// read them.
#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "licd/daemon/pose_auth.hpp"
#include "licd/daemon/pose_datagram.hpp"
#include "licd/daemon/pose_stream_checker.hpp"
#include "pose_fixtures.hpp"

namespace licd::daemon {
namespace {

PoseAuthKey key_of(const std::string& secret) {
  std::string error;
  auto key = make_pose_auth_key({reinterpret_cast<const std::uint8_t*>(secret.data()), secret.size()}, error);
  EXPECT_TRUE(key) << error;
  return key.value_or(PoseAuthKey{});
}

std::vector<std::uint8_t> signed_datagram(std::uint32_t sequence, const PoseAuthKey& key) {
  auto bytes = encode_pose_datagram(test::sample_pose(sequence));
  append_pose_auth(bytes, key);
  return bytes;
}

std::filesystem::path key_file(const std::string& name, const std::string& content, mode_t mode) {
  const auto path = std::filesystem::path(::testing::TempDir()) / ("licd-key-" + std::to_string(::getpid()) + name);
  std::filesystem::remove(path);
  std::ofstream(path, std::ios::binary) << content;
  ::chmod(path.c_str(), mode);
  return path;
}

TEST(PoseAuth, ASignedDatagramVerifiesAndDecodes) {
  const PoseAuthKey key = key_of("0123456789abcdef0123456789abcdef");
  const auto bytes = signed_datagram(7, key);
  ASSERT_EQ(bytes.size(), kPoseDatagramSize + kPoseAuthTrailerSize);
  const PoseAuthResult r = verify_pose_auth(bytes, key);
  ASSERT_EQ(r.verdict, PoseAuthVerdict::kAuthentic);
  ASSERT_EQ(r.datagram.size(), kPoseDatagramSize);
  const auto decoded = decode_pose_datagram(r.datagram);
  ASSERT_TRUE(decoded.record);
  EXPECT_EQ(decoded.record->sequence, 7u);
}

TEST(PoseAuth, AlteredForgedAndUnsignedDatagramsAreRejected) {
  const PoseAuthKey key = key_of("0123456789abcdef0123456789abcdef");
  const PoseAuthKey attacker = key_of("not the key, but just as long!!!");
  const auto good = signed_datagram(9, key);

  // Altered in the pose (CRC fixed up by the attacker): the HMAC tells.
  auto altered = good;
  altered[40] ^= 0x01;
  const std::uint32_t crc = crc32({altered.data(), kPoseDatagramSize - 4});
  for (int i = 0; i < 4; ++i) altered[kPoseDatagramSize - 4 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(crc >> (8 * i));
  EXPECT_EQ(verify_pose_auth(altered, key).verdict, PoseAuthVerdict::kForged);
  // The attacker's own key, claiming ours (its id copied): forged.
  auto claimed = signed_datagram(9, attacker);
  std::copy(good.begin() + kPoseDatagramSize + 4, good.begin() + kPoseDatagramSize + 8,
            claimed.begin() + kPoseDatagramSize + 4);
  EXPECT_EQ(verify_pose_auth(claimed, key).verdict, PoseAuthVerdict::kForged);
  EXPECT_EQ(verify_pose_auth(signed_datagram(9, attacker), key).verdict, PoseAuthVerdict::kOtherKey);
  // A flipped tag bit, an unsigned datagram, a cut trailer.
  auto bad_tag = good;
  bad_tag.back() ^= 0x80;
  EXPECT_EQ(verify_pose_auth(bad_tag, key).verdict, PoseAuthVerdict::kForged);
  EXPECT_EQ(verify_pose_auth(encode_pose_datagram(test::sample_pose(9)), key).verdict,
            PoseAuthVerdict::kUnauthenticated);
  EXPECT_EQ(verify_pose_auth({good.data(), good.size() - 1}, key).verdict, PoseAuthVerdict::kUnauthenticated);
  EXPECT_EQ(verify_pose_auth({}, key).verdict, PoseAuthVerdict::kUnauthenticated);
}

TEST(PoseAuth, TheCheckerWithAKeyCountsForgedAndUnauthenticatedDatagrams) {
  const PoseAuthKey key = key_of("0123456789abcdef0123456789abcdef");
  PoseStreamChecker checker;
  checker.require_key(key);
  EXPECT_EQ(checker.feed(signed_datagram(1, key)).format, CheckedPose::Format::kBinary);
  EXPECT_EQ(checker.feed(encode_pose_datagram(test::sample_pose(2))).format, CheckedPose::Format::kInvalid);
  const std::string json = encode_pose_json(test::sample_pose(3));
  EXPECT_EQ(checker.feed({reinterpret_cast<const std::uint8_t*>(json.data()), json.size()}).format,
            CheckedPose::Format::kInvalid);
  auto forged = signed_datagram(4, key);
  forged[20] ^= 0x10;
  const CheckedPose rejected = checker.feed(forged);
  EXPECT_EQ(rejected.format, CheckedPose::Format::kInvalid);
  EXPECT_NE(rejected.error.find("forged"), std::string::npos) << rejected.error;
  EXPECT_EQ(checker.feed(signed_datagram(5, key)).format, CheckedPose::Format::kBinary);
  const PoseStreamStats& s = checker.stats();
  EXPECT_EQ(s.valid, 2u);
  EXPECT_EQ(s.invalid, 3u);
  EXPECT_EQ(s.unauthenticated, 2u);
  EXPECT_EQ(s.forged, 1u);
  // Without a key a signed stream still reads (the trailer is skipped).
  PoseStreamChecker open_checker;
  EXPECT_EQ(open_checker.feed(signed_datagram(6, key)).format, CheckedPose::Format::kBinary);
}

TEST(PoseAuth, KeyFilesReadableByOthersOrTooShortAreRefused) {
  std::string error;
  const auto good = key_file("good", "0123456789abcdef0123456789abcdef\n", 0600);
  const auto key = load_pose_auth_key(good.string(), error);
  ASSERT_TRUE(key) << error;
  EXPECT_EQ(key->secret.size(), 32u);  // the trailing newline is not part of the key
  EXPECT_EQ(key->id, key_of("0123456789abcdef0123456789abcdef").id);

  const auto world = key_file("world", "0123456789abcdef0123456789abcdef", 0644);
  EXPECT_FALSE(load_pose_auth_key(world.string(), error));
  EXPECT_NE(error.find("mode 0644"), std::string::npos) << error;
  const auto group = key_file("group", "0123456789abcdef0123456789abcdef", 0640);
  EXPECT_FALSE(load_pose_auth_key(group.string(), error));
  const auto shorty = key_file("short", "tooshort", 0600);
  EXPECT_FALSE(load_pose_auth_key(shorty.string(), error));
  EXPECT_NE(error.find("8 bytes"), std::string::npos) << error;
  EXPECT_FALSE(load_pose_auth_key(good.string() + ".absent", error));
  const auto link = std::filesystem::path(good.string() + ".link");
  std::filesystem::remove(link);
  std::filesystem::create_symlink(good, link);
  EXPECT_FALSE(load_pose_auth_key(link.string(), error)) << "a symlink is not followed";
  for (const auto& p : {good, world, group, shorty, link}) std::filesystem::remove(p);
}

TEST(PoseAuth, ASystemdCredentialIsReadFromTheCredentialsDirectory) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / ("licd-creds-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "pose-key", std::ios::binary) << "credential-secret-of-32-bytes!!!";
  ::chmod((dir / "pose-key").c_str(), 0400);
  std::string error;
  ::unsetenv("CREDENTIALS_DIRECTORY");
  EXPECT_FALSE(load_pose_auth_key("credential:pose-key", error));
  EXPECT_NE(error.find("CREDENTIALS_DIRECTORY"), std::string::npos) << error;
  ::setenv("CREDENTIALS_DIRECTORY", dir.c_str(), 1);
  const auto key = load_pose_auth_key("credential:pose-key", error);
  EXPECT_TRUE(key) << error;
  EXPECT_FALSE(load_pose_auth_key("credential:../pose-key", error));
  ::unsetenv("CREDENTIALS_DIRECTORY");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace licd::daemon
