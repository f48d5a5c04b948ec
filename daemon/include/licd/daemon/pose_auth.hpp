#pragma once
// Optional authentication of the binary pose datagram (docs/pose-protocol.md, "Authentication"):
// a 40-byte trailer after the datagram's `length` bytes,
//   u32 magic "LICA", u32 key id, HMAC-SHA256 (32 bytes) over everything before the HMAC,
// keyed with a shared secret. The datagram itself is unchanged (its CRC still covers it), so a
// receiver without the key can still read it, and one with the key refuses datagrams without a
// valid trailer: forged, altered, unauthenticated or signed with another key. HMAC and SHA-256
// come from OpenSSL's libcrypto.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace licd::daemon {

inline constexpr std::uint32_t kPoseAuthMagic = 0x4143494Cu;  // bytes "LICA" on the wire
inline constexpr std::size_t kPoseAuthTagSize = 32;            // HMAC-SHA256
inline constexpr std::size_t kPoseAuthTrailerSize = 4 + 4 + kPoseAuthTagSize;
inline constexpr std::size_t kPoseAuthMinKeyBytes = 16;
inline constexpr std::size_t kPoseAuthMaxKeyBytes = 4096;

struct PoseAuthKey {
  std::vector<std::uint8_t> secret;
  std::uint32_t id = 0;  // first 4 bytes of SHA-256(secret), little-endian: names the key, not it
};

// A key from its secret bytes (>= kPoseAuthMinKeyBytes). nullopt, error set, when too short.
std::optional<PoseAuthKey> make_pose_auth_key(std::span<const std::uint8_t> secret, std::string& error);

// Loads a key: `credential:NAME` is $CREDENTIALS_DIRECTORY/NAME (systemd LoadCredential= /
// SetCredentialEncrypted=), anything else a file path. The secret is the file's bytes without
// one trailing newline. Refused (nullopt, error set): not a regular file, readable or writable
// by group or others (must be 0600 or 0400, as ssh requires of private keys), shorter than
// kPoseAuthMinKeyBytes or longer than kPoseAuthMaxKeyBytes, no $CREDENTIALS_DIRECTORY.
std::optional<PoseAuthKey> load_pose_auth_key(const std::string& source, std::string& error);

// Appends the trailer to a datagram of `length` bytes (encode_pose_datagram's output).
void append_pose_auth(std::vector<std::uint8_t>& datagram, const PoseAuthKey& key);

enum class PoseAuthVerdict {
  kAuthentic,        // the trailer's HMAC matches: `datagram` is the signed part
  kUnauthenticated,  // no trailer (or not where `length` says it ends)
  kOtherKey,         // a trailer with another key id
  kForged,           // a trailer with this key's id whose HMAC does not match
};
std::string_view to_string(PoseAuthVerdict verdict);

struct PoseAuthResult {
  PoseAuthVerdict verdict = PoseAuthVerdict::kUnauthenticated;
  std::span<const std::uint8_t> datagram;  // kAuthentic: the bytes before the trailer
};

// Checks a received datagram (binary pose layout: the u16 length at offset 6).
PoseAuthResult verify_pose_auth(std::span<const std::uint8_t> bytes, const PoseAuthKey& key);

}  // namespace licd::daemon
