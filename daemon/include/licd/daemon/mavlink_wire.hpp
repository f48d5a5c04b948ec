#pragma once
// MAVLink framing for licd's companion links. Debian ships no C/C++ MAVLink library, so the
// parts licd needs are written here:
//   - the message table: CRC_EXTRA and payload lengths of the messages licd sends or reads
//     (checked against a copy of the mavlink/mavlink XML definitions in tests/daemon/data);
//   - MavlinkFramer: MAVLink 2 frames (trailing-zero truncation, CRC-16/MCRF4XX + CRC_EXTRA),
//     optionally signed (SHA-256, the first 48 bits, over key + frame + link id + timestamp);
//   - MavlinkParser: MAVLink 1 and 2 frames from a byte stream or datagrams, CRC and signature
//     checked, resynchronizing on garbage; messages outside the table are skipped by length.
#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace licd::daemon {

inline constexpr std::uint8_t kMavlinkV1Magic = 0xFE;
inline constexpr std::uint8_t kMavlinkV2Magic = 0xFD;
inline constexpr std::uint8_t kMavlinkIncompatSigned = 0x01;
inline constexpr std::size_t kMavlinkSignatureLength = 13;  // link id, 6-byte timestamp, 6-byte hash

struct MavlinkMessageInfo {
  std::uint32_t id;
  const char* name;
  std::uint8_t crc_extra;
  std::uint8_t base_length;  // without extensions: what MAVLink 1 frames carry
  std::uint8_t max_length;   // with extensions
};

// The messages licd knows (HEARTBEAT, VISION_POSITION_ESTIMATE, VISION_SPEED_ESTIMATE,
// TIMESYNC, STATUSTEXT, ODOMETRY); nullptr for any other id.
const MavlinkMessageInfo* find_mavlink_message(std::uint32_t id);
std::span<const MavlinkMessageInfo> mavlink_message_table();

// CRC-16/MCRF4XX ("X.25" in MAVLink's sources), init 0xFFFF, over the bytes.
std::uint16_t mavlink_crc(std::span<const std::uint8_t> bytes, std::uint16_t crc = 0xFFFF);

// MAVLink 2 signing (https://mavlink.io/en/guide/message_signing.html): a 32-byte secret shared
// with the autopilot; timestamps in 10 us units since 2015-01-01 00:00 UTC.
using MavlinkSecretKey = std::array<std::uint8_t, 32>;
std::uint64_t mavlink_signing_timestamp_now();
// The 6-byte signature of a frame's bytes up to and including link id and timestamp.
std::array<std::uint8_t, 6> mavlink_signature(const MavlinkSecretKey& key, std::span<const std::uint8_t> signed_bytes);
// Reads a key file: 32 raw bytes or 64 hex digits (whitespace around them ignored). The file must
// not be readable by group or others (0600 or stricter). nullopt with error set otherwise.
std::optional<MavlinkSecretKey> read_mavlink_key_file(const std::string& path, std::string& error);

// Frames messages as MAVLink 2 with this component's ids and sequence counter. frame() may be
// called from several threads (pose thread and link thread): sequence and signing timestamp are
// atomic, so every frame gets its own sequence number and a strictly increasing timestamp.
class MavlinkFramer {
 public:
  MavlinkFramer(std::uint8_t system_id, std::uint8_t component_id)
      : system_id_(system_id), component_id_(component_id) {}
  MavlinkFramer(const MavlinkFramer&) = delete;
  MavlinkFramer& operator=(const MavlinkFramer&) = delete;

  // Set before the first frame (not thread-safe against frame()).
  void enable_signing(const MavlinkSecretKey& key, std::uint8_t link_id);
  void set_system_id(std::uint8_t id) { system_id_.store(id, std::memory_order_relaxed); }
  std::uint8_t system_id() const { return system_id_.load(std::memory_order_relaxed); }
  std::uint8_t component_id() const { return component_id_; }
  bool signing() const { return key_.has_value(); }

  // Payload trailing zeros are truncated (at least one byte kept), as MAVLink 2 requires.
  std::vector<std::uint8_t> frame(std::uint32_t message_id, std::uint8_t crc_extra,
                                  std::span<const std::uint8_t> payload);
  // The same for a message of the table (its CRC_EXTRA).
  std::vector<std::uint8_t> frame(const MavlinkMessageInfo& message, std::span<const std::uint8_t> payload);
  std::uint8_t next_sequence() const { return sequence_.load(std::memory_order_relaxed); }

 private:
  std::uint64_t next_timestamp();

  std::atomic<std::uint8_t> system_id_;
  std::uint8_t component_id_;
  std::atomic<std::uint8_t> sequence_{0};
  std::optional<MavlinkSecretKey> key_;
  std::uint8_t link_id_ = 0;
  std::atomic<std::uint64_t> last_timestamp_{0};
};

// One received message. The payload is zero-filled to the message's full length (MAVLink 2
// truncation undone), so decoders read fixed offsets.
struct MavlinkMessage {
  int version = 2;
  std::uint8_t sequence = 0;
  std::uint8_t system_id = 0;
  std::uint8_t component_id = 0;
  std::uint32_t id = 0;
  bool is_signed = false;
  std::array<std::uint8_t, 255> payload{};
  std::uint8_t length = 0;  // as received (before zero-filling)
};

struct MavlinkParserCounters {
  std::uint64_t bytes = 0;
  std::uint64_t messages = 0;          // valid frames of known messages, delivered
  std::uint64_t ignored = 0;           // well-formed frames of messages licd does not use
  std::uint64_t crc_errors = 0;
  std::uint64_t length_errors = 0;     // a known message with an impossible length
  std::uint64_t bad_signatures = 0;    // signed, but not with our key
  std::uint64_t replayed = 0;          // signature timestamp not newer than the stream's last
  std::uint64_t unsigned_rejected = 0; // unsigned (or MAVLink 1) while signing is required
  std::uint64_t unsupported_flags = 0; // incompat flags other than signing
  std::uint64_t discarded_bytes = 0;   // skipped while looking for a frame start
};

class MavlinkParser {
 public:
  using Handler = std::function<void(const MavlinkMessage&)>;
  // With a key, only frames signed with it are delivered (MAVLink 1 frames cannot be signed).
  explicit MavlinkParser(std::optional<MavlinkSecretKey> key = std::nullopt) : key_(key) {}

  // Bytes of a stream (serial) or a datagram: frames may span calls.
  void feed(std::span<const std::uint8_t> bytes, const Handler& on_message);
  // One UDP datagram: frames never span datagrams, so a partial frame at its end is discarded.
  void feed_datagram(std::span<const std::uint8_t> datagram, const Handler& on_message);
  // Forgets a partial frame (a serial port reopened).
  void reset() { buffer_.clear(); }
  const MavlinkParserCounters& counters() const { return counters_; }

 private:
  enum class Step { kNeedMore, kConsumed, kResync };
  Step parse_one(std::span<const std::uint8_t> in, std::size_t& consumed, const Handler& on_message);
  Step parse_v1(std::span<const std::uint8_t> in, std::size_t& consumed, const Handler& on_message);
  Step parse_v2(std::span<const std::uint8_t> in, std::size_t& consumed, const Handler& on_message);
  bool signature_accepted(std::span<const std::uint8_t> frame, std::size_t signed_length,
                          const MavlinkMessage& m);

  std::optional<MavlinkSecretKey> key_;
  std::vector<std::uint8_t> buffer_;
  MavlinkParserCounters counters_;
  std::map<std::uint32_t, std::uint64_t> last_timestamp_;  // (link id, system, component) -> timestamp
};

}  // namespace licd::daemon
