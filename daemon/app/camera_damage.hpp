#pragma once
// Damaged camera frames, live and in replays, counted by class in the status ("camera"
// group: damaged_<class>) with the latest one described, and logged once per class: a camera
// that delivers garbage is visible without flooding the journal. Lock free counters; the
// description under a mutex. Any thread may count and read.
#include <array>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>

#include "licd/daemon/status_board.hpp"

namespace licd::daemon {

enum class FrameDamage : std::uint8_t {
  kZeroBytes,   // an empty image (file of zero bytes, frame without pixels)
  kTruncated,   // cut short
  kCorrupt,     // undecodable
  kWrongSize,   // not the camera's size (checked from the header, before decoding)
  kOutOfOrder,  // stamp not after the previous frame's
  kMissing,     // listed in a recording but absent
};
inline constexpr std::size_t kFrameDamageClasses = 6;
const char* status_name(FrameDamage damage);  // "zero_bytes", "truncated", ...

class CameraDamage {
 public:
  // n frames of one class (replays report counter deltas), detail: which and why.
  void count(FrameDamage damage, std::uint64_t n, const std::string& detail);
  std::uint64_t count_of(FrameDamage damage) const;
  std::uint64_t total() const;
  std::string last() const;
  void register_status(StatusBoard& board) const;

 private:
  std::array<std::atomic<std::uint64_t>, kFrameDamageClasses> counts_{};
  std::array<std::atomic<bool>, kFrameDamageClasses> logged_{};
  mutable std::mutex mutex_;
  std::string last_;
};

}  // namespace licd::daemon
