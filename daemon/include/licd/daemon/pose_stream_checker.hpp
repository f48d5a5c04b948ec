#pragma once
// Receiver-side checks of a pose stream (binary datagrams or JSON lines): decodes each datagram,
// validates it and tracks sequence gaps. Used by lic-subscribe and the loopback tests.
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "licd/daemon/pose_auth.hpp"
#include "licd/daemon/pose_datagram.hpp"

namespace licd::daemon {

struct PoseStreamStats {
  std::uint64_t received = 0;   // datagrams seen
  std::uint64_t valid = 0;      // decoded and accepted
  std::uint64_t invalid = 0;    // rejected (bad magic, CRC, length, JSON, ...)
  std::uint64_t crc_errors = 0; // subset of invalid: CRC mismatch
  std::uint64_t lost = 0;       // sequence numbers skipped
  std::uint64_t out_of_order = 0;  // older than the newest seen (duplicate or reordered)
  std::uint64_t health_changes = 0;  // binary: records whose health differs from the previous one
  // With a key (require_key): subsets of invalid.
  std::uint64_t unauthenticated = 0;  // no authentication trailer (JSON lines included)
  std::uint64_t forged = 0;           // a trailer whose HMAC does not match, or another key's
};

struct CheckedPose {
  enum class Format { kBinary, kJson, kInvalid } format = Format::kInvalid;
  std::uint32_t sequence = 0;
  std::optional<PoseRecord> record;  // binary datagrams only
  std::string error;                 // why it was rejected
  std::uint32_t gap = 0;             // sequence numbers lost just before this one
  bool health_changed = false;       // binary: state or cause differs from the previous record
};

class PoseStreamChecker {
 public:
  // From now on only datagrams authenticated with this key are valid (docs/pose-protocol.md).
  // Without a key, a trailer is ignored and the datagram before it decoded.
  void require_key(PoseAuthKey key) { key_ = std::move(key); }
  CheckedPose feed(std::span<const std::uint8_t> received);
  const PoseStreamStats& stats() const { return stats_; }

 private:
  void track_sequence(CheckedPose& pose);
  void track_health(CheckedPose& pose);
  // The datagram's signed part, or nullopt (counted, pose.error set) when the key rejects it.
  std::optional<std::span<const std::uint8_t>> authenticated(std::span<const std::uint8_t> datagram,
                                                             CheckedPose& pose);

  std::optional<PoseAuthKey> key_;
  PoseStreamStats stats_;
  std::optional<Health> last_health_;
  std::optional<std::uint32_t> expected_;
};

// Extracts the "seq" member of a licd JSON pose line; nullopt when it is not one.
std::optional<std::uint32_t> json_pose_sequence(std::string_view line);

}  // namespace licd::daemon
