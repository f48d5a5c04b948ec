#include "licd/daemon/mavlink_wire.hpp"

#include <fcntl.h>
#include <openssl/sha.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstring>

namespace licd::daemon {
namespace {

// CRC_EXTRA and lengths from message_definitions/v1.0/common.xml (HEARTBEAT: minimal.xml);
// tests/daemon/test_mavlink_wire.cpp recomputes them from a copy of those definitions.
constexpr std::array<MavlinkMessageInfo, 6> kMessages{{
    {0, "HEARTBEAT", 50, 9, 9},
    {102, "VISION_POSITION_ESTIMATE", 158, 32, 117},
    {103, "VISION_SPEED_ESTIMATE", 208, 20, 57},
    {111, "TIMESYNC", 34, 16, 18},
    {253, "STATUSTEXT", 83, 51, 54},
    {331, "ODOMETRY", 91, 230, 233},
}};

constexpr std::size_t kV1Header = 6;   // magic, len, seq, sys, comp, msgid
constexpr std::size_t kV2Header = 10;  // magic, len, incompat, compat, seq, sys, comp, msgid x3
constexpr std::size_t kChecksum = 2;
// 2015-01-01 00:00:00 UTC in Unix seconds: the signing timestamp's epoch.
constexpr std::int64_t kSigningEpochUnixS = 1420070400;

std::uint16_t frame_crc(std::span<const std::uint8_t> header_and_payload_without_magic, std::uint8_t crc_extra) {
  const std::uint16_t crc = mavlink_crc(header_and_payload_without_magic);
  return mavlink_crc(std::span(&crc_extra, 1), crc);
}

std::uint16_t read_u16(std::span<const std::uint8_t> b, std::size_t at) {
  return static_cast<std::uint16_t>(b[at] | (b[at + 1] << 8));
}

std::optional<MavlinkSecretKey> key_from_hex(const std::string& text) {
  if (text.size() != 64) return std::nullopt;
  MavlinkSecretKey key{};
  for (std::size_t i = 0; i < 32; ++i) {
    unsigned value = 0;
    for (char c : text.substr(2 * i, 2)) {
      if (!std::isxdigit(static_cast<unsigned char>(c))) return std::nullopt;
      value = value * 16 + static_cast<unsigned>(std::isdigit(static_cast<unsigned char>(c))
                                                     ? c - '0'
                                                     : std::tolower(static_cast<unsigned char>(c)) - 'a' + 10);
    }
    key[i] = static_cast<std::uint8_t>(value);
  }
  return key;
}

}  // namespace

const MavlinkMessageInfo* find_mavlink_message(std::uint32_t id) {
  for (const MavlinkMessageInfo& m : kMessages)
    if (m.id == id) return &m;
  return nullptr;
}

std::span<const MavlinkMessageInfo> mavlink_message_table() { return kMessages; }

std::uint16_t mavlink_crc(std::span<const std::uint8_t> bytes, std::uint16_t crc) {
  for (std::uint8_t b : bytes) {
    std::uint8_t tmp = static_cast<std::uint8_t>(b ^ (crc & 0xFF));
    tmp = static_cast<std::uint8_t>(tmp ^ (tmp << 4));
    crc = static_cast<std::uint16_t>((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4));
  }
  return crc;
}

// --- signing ----------------------------------------------------------------------------------

std::uint64_t mavlink_signing_timestamp_now() {
  const auto since_unix = std::chrono::system_clock::now().time_since_epoch();
  const std::int64_t us = std::chrono::duration_cast<std::chrono::microseconds>(since_unix).count();
  return static_cast<std::uint64_t>(std::max<std::int64_t>(us - kSigningEpochUnixS * 1'000'000, 0) / 10);
}

std::array<std::uint8_t, 6> mavlink_signature(const MavlinkSecretKey& key, std::span<const std::uint8_t> signed_bytes) {
  std::vector<std::uint8_t> message(key.begin(), key.end());
  message.insert(message.end(), signed_bytes.begin(), signed_bytes.end());
  std::array<std::uint8_t, SHA256_DIGEST_LENGTH> digest{};
  SHA256(message.data(), message.size(), digest.data());
  std::array<std::uint8_t, 6> out{};
  std::copy_n(digest.begin(), 6, out.begin());
  return out;
}

std::optional<MavlinkSecretKey> read_mavlink_key_file(const std::string& path, std::string& error) {
  // One descriptor for the mode check and the read: the file checked is the file read.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    error = path + ": cannot read the signing key: " + std::strerror(errno);
    return std::nullopt;
  }
  struct stat st {};
  std::string bytes(256, '\0');
  ssize_t n = -1;
  if (::fstat(fd, &st) == 0 && (st.st_mode & (S_IRWXG | S_IRWXO)) == 0) n = ::read(fd, bytes.data(), bytes.size());
  const bool private_mode = (st.st_mode & (S_IRWXG | S_IRWXO)) == 0;
  ::close(fd);
  if (!private_mode) {
    error = path + ": the signing key must not be accessible to group or others (chmod 600)";
    return std::nullopt;
  }
  if (n < 0) {
    error = path + ": cannot read the signing key";
    return std::nullopt;
  }
  bytes.resize(static_cast<std::size_t>(n));
  if (bytes.size() == 32) {
    MavlinkSecretKey key{};
    std::copy(bytes.begin(), bytes.end(), key.begin());
    return key;
  }
  std::string text;
  for (char c : bytes)
    if (!std::isspace(static_cast<unsigned char>(c))) text.push_back(c);
  if (auto key = key_from_hex(text)) return key;
  error = path + ": expected 32 raw bytes or 64 hex digits, got " + std::to_string(bytes.size()) + " bytes";
  return std::nullopt;
}

// --- framing ----------------------------------------------------------------------------------

void MavlinkFramer::enable_signing(const MavlinkSecretKey& key, std::uint8_t link_id) {
  key_ = key;
  link_id_ = link_id;
}

std::uint64_t MavlinkFramer::next_timestamp() {
  // Strictly increasing per link, also when two threads frame in the same 10 us tick.
  const std::uint64_t now = mavlink_signing_timestamp_now();
  std::uint64_t last = last_timestamp_.load(std::memory_order_relaxed);
  std::uint64_t next = 0;
  do {
    next = std::max(now, last + 1);
  } while (!last_timestamp_.compare_exchange_weak(last, next, std::memory_order_relaxed));
  return next;
}

std::vector<std::uint8_t> MavlinkFramer::frame(std::uint32_t message_id, std::uint8_t crc_extra,
                                               std::span<const std::uint8_t> payload) {
  std::size_t length = std::min<std::size_t>(payload.size(), 255);
  while (length > 1 && payload[length - 1] == 0) --length;
  std::vector<std::uint8_t> out;
  out.reserve(kV2Header + length + kChecksum + kMavlinkSignatureLength);
  out.push_back(kMavlinkV2Magic);
  out.push_back(static_cast<std::uint8_t>(length));
  out.push_back(key_ ? kMavlinkIncompatSigned : 0);
  out.push_back(0);  // compat_flags
  out.push_back(sequence_.fetch_add(1, std::memory_order_relaxed));
  out.push_back(system_id());
  out.push_back(component_id_);
  for (int i = 0; i < 3; ++i) out.push_back(static_cast<std::uint8_t>(message_id >> (8 * i)));
  out.insert(out.end(), payload.begin(), payload.begin() + static_cast<std::ptrdiff_t>(length));
  const std::uint16_t crc = frame_crc(std::span(out).subspan(1), crc_extra);
  out.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  out.push_back(static_cast<std::uint8_t>(crc >> 8));
  if (key_) {
    out.push_back(link_id_);
    const std::uint64_t ts = next_timestamp();
    for (int i = 0; i < 6; ++i) out.push_back(static_cast<std::uint8_t>(ts >> (8 * i)));
    const auto signature = mavlink_signature(*key_, out);
    out.insert(out.end(), signature.begin(), signature.end());
  }
  return out;
}

std::vector<std::uint8_t> MavlinkFramer::frame(const MavlinkMessageInfo& message,
                                               std::span<const std::uint8_t> payload) {
  return frame(message.id, message.crc_extra, payload);
}

// --- parsing ----------------------------------------------------------------------------------

void MavlinkParser::feed(std::span<const std::uint8_t> bytes, const Handler& on_message) {
  counters_.bytes += bytes.size();
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
  std::size_t pos = 0;
  while (pos < buffer_.size()) {
    const std::span<const std::uint8_t> rest = std::span(buffer_).subspan(pos);
    if (rest[0] != kMavlinkV1Magic && rest[0] != kMavlinkV2Magic) {
      ++counters_.discarded_bytes;
      ++pos;
      continue;
    }
    std::size_t consumed = 0;
    const Step step = parse_one(rest, consumed, on_message);
    if (step == Step::kNeedMore) break;
    if (step == Step::kResync) {
      ++counters_.discarded_bytes;  // the magic byte; look for the next frame right after it
      ++pos;
    } else {
      pos += consumed;
    }
  }
  buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(pos));
}

void MavlinkParser::feed_datagram(std::span<const std::uint8_t> datagram, const Handler& on_message) {
  reset();
  feed(datagram, on_message);
  counters_.discarded_bytes += buffer_.size();
  reset();
}

MavlinkParser::Step MavlinkParser::parse_one(std::span<const std::uint8_t> in, std::size_t& consumed,
                                             const Handler& on_message) {
  return in[0] == kMavlinkV2Magic ? parse_v2(in, consumed, on_message) : parse_v1(in, consumed, on_message);
}

MavlinkParser::Step MavlinkParser::parse_v1(std::span<const std::uint8_t> in, std::size_t& consumed,
                                            const Handler& on_message) {
  if (in.size() < 2) return Step::kNeedMore;
  const std::size_t length = in[1];
  const std::size_t total = kV1Header + length + kChecksum;
  if (in.size() < total) return Step::kNeedMore;
  const MavlinkMessageInfo* info = find_mavlink_message(in[5]);
  if (info == nullptr) {  // cannot be checked without its CRC_EXTRA: skip it by its length
    ++counters_.ignored;
    consumed = total;
    return Step::kConsumed;
  }
  if (frame_crc(in.subspan(1, kV1Header - 1 + length), info->crc_extra) != read_u16(in, total - 2)) {
    ++counters_.crc_errors;
    return Step::kResync;
  }
  consumed = total;
  // MAVLink 1 carries no extensions, but some senders (node-mavlink) append them anyway.
  if (length < info->base_length || length > info->max_length) {
    ++counters_.length_errors;
    return Step::kConsumed;
  }
  if (key_) {
    ++counters_.unsigned_rejected;
    return Step::kConsumed;
  }
  MavlinkMessage m;
  m.version = 1;
  m.sequence = in[2];
  m.system_id = in[3];
  m.component_id = in[4];
  m.id = in[5];
  m.length = static_cast<std::uint8_t>(length);
  std::copy_n(in.begin() + kV1Header, length, m.payload.begin());
  ++counters_.messages;
  on_message(m);
  return Step::kConsumed;
}

MavlinkParser::Step MavlinkParser::parse_v2(std::span<const std::uint8_t> in, std::size_t& consumed,
                                            const Handler& on_message) {
  if (in.size() < 3) return Step::kNeedMore;
  const std::size_t length = in[1];
  const std::uint8_t incompat = in[2];
  if ((incompat & ~kMavlinkIncompatSigned) != 0) {
    ++counters_.unsupported_flags;
    return Step::kResync;
  }
  const bool is_signed = (incompat & kMavlinkIncompatSigned) != 0;
  const std::size_t unsigned_total = kV2Header + length + kChecksum;
  const std::size_t total = unsigned_total + (is_signed ? kMavlinkSignatureLength : 0);
  if (in.size() < total) return Step::kNeedMore;
  const std::uint32_t id = static_cast<std::uint32_t>(in[7] | (in[8] << 8) | (in[9] << 16));
  const MavlinkMessageInfo* info = find_mavlink_message(id);
  if (info == nullptr) {
    ++counters_.ignored;
    consumed = total;
    return Step::kConsumed;
  }
  if (frame_crc(in.subspan(1, kV2Header - 1 + length), info->crc_extra) != read_u16(in, unsigned_total - 2)) {
    ++counters_.crc_errors;
    return Step::kResync;
  }
  consumed = total;
  if (length > info->max_length || length == 0) {
    ++counters_.length_errors;
    return Step::kConsumed;
  }
  MavlinkMessage m;
  m.version = 2;
  m.sequence = in[4];
  m.system_id = in[5];
  m.component_id = in[6];
  m.id = id;
  m.is_signed = is_signed;
  m.length = static_cast<std::uint8_t>(length);
  std::copy_n(in.begin() + kV2Header, length, m.payload.begin());
  if (key_ && !is_signed) {
    ++counters_.unsigned_rejected;
    return Step::kConsumed;
  }
  if (key_ && !signature_accepted(in.first(total), unsigned_total + 7, m)) return Step::kConsumed;
  ++counters_.messages;
  on_message(m);
  return Step::kConsumed;
}

bool MavlinkParser::signature_accepted(std::span<const std::uint8_t> frame, std::size_t signed_length,
                                       const MavlinkMessage& m) {
  const auto expected = mavlink_signature(*key_, frame.first(signed_length));
  if (!std::equal(expected.begin(), expected.end(), frame.begin() + static_cast<std::ptrdiff_t>(signed_length))) {
    ++counters_.bad_signatures;
    return false;
  }
  const std::size_t at = signed_length - 7;  // link id, then the 48-bit timestamp
  std::uint64_t timestamp = 0;
  for (int i = 0; i < 6; ++i) timestamp |= static_cast<std::uint64_t>(frame[at + 1 + static_cast<std::size_t>(i)]) << (8 * i);
  const std::uint32_t stream = (static_cast<std::uint32_t>(frame[at]) << 16) |
                               (static_cast<std::uint32_t>(m.system_id) << 8) | m.component_id;
  auto [it, fresh] = last_timestamp_.try_emplace(stream, timestamp);
  if (!fresh) {
    if (timestamp <= it->second) {
      ++counters_.replayed;
      return false;
    }
    it->second = timestamp;
  }
  return true;
}

}  // namespace licd::daemon
