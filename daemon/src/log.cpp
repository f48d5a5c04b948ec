#include "licd/daemon/log.hpp"

#include <unistd.h>

#include "licd/drivers/common/host_clock.hpp"

namespace licd::daemon {
namespace {

std::atomic<int> g_max_priority{static_cast<int>(LogPriority::kInfo)};
std::atomic<int> g_fd{2};

}  // namespace

std::int64_t monotonic_now_ns() { return host_monotonic_ns(); }
std::int64_t realtime_now_ns() { return host_realtime_ns(); }

void set_log_max_priority(LogPriority max) { g_max_priority.store(static_cast<int>(max)); }
void set_log_fd(int fd) { g_fd.store(fd); }

std::string format_log_line(LogPriority priority, std::string_view message) {
  std::string prefix(1, '<');
  prefix.append(std::to_string(static_cast<int>(priority)));
  prefix.push_back('>');
  if (!message.empty() && message.back() == '\n') message.remove_suffix(1);
  std::string out;
  for (;;) {
    const auto end = message.find('\n');
    out += prefix;
    out += message.substr(0, end);
    out += '\n';
    if (end == std::string_view::npos) return out;
    message.remove_prefix(end + 1);
  }
}

void log_line(LogPriority priority, std::string_view message) {
  if (static_cast<int>(priority) > g_max_priority.load(std::memory_order_relaxed)) return;
  const std::string line = format_log_line(priority, message);
  const int fd = g_fd.load(std::memory_order_relaxed);
  std::size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = ::write(fd, line.data() + done, line.size() - done);
    if (n <= 0) return;  // nowhere to log to; never block or throw
    done += static_cast<std::size_t>(n);
  }
}

bool RateLimiter::allow(std::int64_t now_ns, std::uint64_t& suppressed_before) {
  std::int64_t start = window_start_.load(std::memory_order_acquire);
  if (start == INT64_MIN || now_ns - start >= interval_ns_) {
    if (window_start_.compare_exchange_strong(start, now_ns, std::memory_order_acq_rel)) {
      in_window_.store(0, std::memory_order_release);
    }
  }
  if (in_window_.fetch_add(1, std::memory_order_acq_rel) < burst_) {
    suppressed_before = suppressed_.exchange(0, std::memory_order_acq_rel);
    return true;
  }
  suppressed_.fetch_add(1, std::memory_order_relaxed);
  total_suppressed_.fetch_add(1, std::memory_order_relaxed);
  return false;
}

bool log_limited(RateLimiter& limiter, LogPriority priority, std::string_view message, std::int64_t now_ns) {
  std::uint64_t suppressed = 0;
  if (!limiter.allow(now_ns, suppressed)) return false;
  if (suppressed == 0) {
    log_line(priority, message);
  } else {
    log_line(priority, std::string(message) + " (" + std::to_string(suppressed) + " similar messages suppressed)");
  }
  return true;
}

bool log_limited(RateLimiter& limiter, LogPriority priority, std::string_view message) {
  return log_limited(limiter, priority, message, monotonic_now_ns());
}

}  // namespace licd::daemon
