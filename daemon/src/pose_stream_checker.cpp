#include "licd/daemon/pose_stream_checker.hpp"

#include <charconv>
#include <string_view>

namespace licd::daemon {

std::optional<std::uint32_t> json_pose_sequence(std::string_view line) {
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.remove_suffix(1);
  if (line.size() < 2 || line.front() != '{' || line.back() != '}') return std::nullopt;
  if (line.find("\"type\":\"licd.pose\"") == std::string_view::npos) return std::nullopt;
  constexpr std::string_view kKey = "\"seq\":";
  const auto at = line.find(kKey);
  if (at == std::string_view::npos) return std::nullopt;
  const char* begin = line.data() + at + kKey.size();
  std::uint32_t seq = 0;
  const auto [ptr, ec] = std::from_chars(begin, line.data() + line.size(), seq);
  if (ec != std::errc() || ptr == begin || (*ptr != ',' && *ptr != '}')) return std::nullopt;
  return seq;
}

std::optional<std::span<const std::uint8_t>> PoseStreamChecker::authenticated(
    std::span<const std::uint8_t> datagram, CheckedPose& pose) {
  if (!key_) {
    // No key: a signed datagram still reads (the trailer follows the `length` bytes).
    if (datagram.size() > 8 + kPoseAuthTrailerSize && datagram.front() != '{') {
      const std::size_t length = static_cast<std::size_t>(datagram[6]) | (static_cast<std::size_t>(datagram[7]) << 8);
      if (datagram.size() == length + kPoseAuthTrailerSize) return datagram.first(length);
    }
    return datagram;
  }
  const PoseAuthResult auth = verify_pose_auth(datagram, *key_);
  if (auth.verdict == PoseAuthVerdict::kAuthentic) return auth.datagram;
  pose.error = std::string(to_string(auth.verdict));
  ++(auth.verdict == PoseAuthVerdict::kUnauthenticated ? stats_.unauthenticated : stats_.forged);
  return std::nullopt;
}

CheckedPose PoseStreamChecker::feed(std::span<const std::uint8_t> received) {
  ++stats_.received;
  CheckedPose pose;
  const auto signed_part = authenticated(received, pose);
  const std::span<const std::uint8_t> datagram = signed_part.value_or(std::span<const std::uint8_t>{});
  if (!signed_part) {
    // rejected by the key: counted above
  } else if (!datagram.empty() && datagram.front() == '{') {
    const std::string_view text(reinterpret_cast<const char*>(datagram.data()), datagram.size());
    if (const auto seq = json_pose_sequence(text)) {
      pose.format = CheckedPose::Format::kJson;
      pose.sequence = *seq;
    } else {
      pose.error = "not a licd JSON pose line";
    }
  } else {
    const PoseDecodeResult result = decode_pose_datagram(datagram);
    if (result.record) {
      pose.format = CheckedPose::Format::kBinary;
      pose.sequence = result.record->sequence;
      pose.record = result.record;
    } else {
      pose.error = std::string(to_string(result.error));
      if (result.error == PoseDecodeError::kBadCrc) ++stats_.crc_errors;
    }
  }
  if (pose.format == CheckedPose::Format::kInvalid) {
    ++stats_.invalid;
    return pose;
  }
  ++stats_.valid;
  track_sequence(pose);
  track_health(pose);
  return pose;
}

// A change of state, cause or named sensors (the unmeasured direction's wobble is no change).
void PoseStreamChecker::track_health(CheckedPose& pose) {
  if (!pose.record) return;
  Health h = health_of(*pose.record);
  h.unconstrained_inG = {};
  pose.health_changed = !last_health_ || !(*last_health_ == h);
  if (pose.health_changed) ++stats_.health_changes;
  last_health_ = h;
}

void PoseStreamChecker::track_sequence(CheckedPose& pose) {
  if (!expected_) {
    expected_ = pose.sequence + 1;
    return;
  }
  // Modular difference: wrap-around of the 32-bit counter is not a gap.
  const std::uint32_t ahead = pose.sequence - *expected_;
  if (ahead < 0x80000000u) {
    pose.gap = ahead;
    stats_.lost += ahead;
    expected_ = pose.sequence + 1;
  } else {
    ++stats_.out_of_order;
  }
}

}  // namespace licd::daemon
