#include "camera_damage.hpp"

#include "licd/daemon/log.hpp"

namespace licd::daemon {

const char* status_name(FrameDamage damage) {
  switch (damage) {
    case FrameDamage::kZeroBytes: return "zero_bytes";
    case FrameDamage::kTruncated: return "truncated";
    case FrameDamage::kCorrupt: return "corrupt";
    case FrameDamage::kWrongSize: return "wrong_size";
    case FrameDamage::kOutOfOrder: return "out_of_order";
    case FrameDamage::kMissing: return "missing";
  }
  return "?";
}

void CameraDamage::count(FrameDamage damage, std::uint64_t n, const std::string& detail) {
  if (n == 0) return;
  const auto i = static_cast<std::size_t>(damage);
  counts_[i].fetch_add(n, std::memory_order_relaxed);
  {
    std::lock_guard lock(mutex_);
    last_ = detail;
  }
  if (logged_[i].exchange(true, std::memory_order_relaxed)) return;
  log_line(LogPriority::kWarning, std::string("camera: damaged frame (") + status_name(damage) + "): " + detail +
                                      "; dropped and counted in the status (camera.damaged_" +
                                      status_name(damage) + "), further ones of this kind are not logged");
}

std::uint64_t CameraDamage::count_of(FrameDamage damage) const {
  return counts_[static_cast<std::size_t>(damage)].load(std::memory_order_relaxed);
}

std::uint64_t CameraDamage::total() const {
  std::uint64_t sum = 0;
  for (const auto& c : counts_) sum += c.load(std::memory_order_relaxed);
  return sum;
}

std::string CameraDamage::last() const {
  std::lock_guard lock(mutex_);
  return last_;
}

void CameraDamage::register_status(StatusBoard& board) const {
  for (std::size_t i = 0; i < kFrameDamageClasses; ++i) {
    board.add_counter("camera", std::string("damaged_") + status_name(static_cast<FrameDamage>(i)), &counts_[i]);
  }
  board.add_text("camera", "damaged_last", [this] { return last(); });
}

}  // namespace licd::daemon
