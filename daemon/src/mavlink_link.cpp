#include "licd/daemon/mavlink_link.hpp"

#include <arpa/inet.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <mutex>
#include <shared_mutex>
#include <stdexcept>
#include <thread>

#include "licd/daemon/log.hpp"
#include "licd/drivers/xsens/serial_source.hpp"

namespace licd::daemon {
namespace {

constexpr auto kSerialReopenInterval = std::chrono::milliseconds(500);

std::string endpoint_text(const sockaddr_storage& a) {
  char host[INET6_ADDRSTRLEN] = {};
  std::uint16_t port = 0;
  if (a.ss_family == AF_INET) {
    const auto* v4 = reinterpret_cast<const sockaddr_in*>(&a);
    inet_ntop(AF_INET, &v4->sin_addr, host, sizeof host);
    port = ntohs(v4->sin_port);
    std::string out(host);
    out.append(":").append(std::to_string(port));
    return out;
  }
  const auto* v6 = reinterpret_cast<const sockaddr_in6*>(&a);
  inet_ntop(AF_INET6, &v6->sin6_addr, host, sizeof host);
  port = ntohs(v6->sin6_port);
  std::string out(1, '[');  // appended piecewise: "[" + std::string trips g++ 12's -Wrestrict
  out.append(host).append("]:").append(std::to_string(port));
  return out;
}

sockaddr_storage resolve(const std::string& host, std::uint16_t port, int family, const std::string& what) {
  addrinfo hints{};
  hints.ai_family = family;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  const int rc = ::getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found);
  if (rc != 0 || found == nullptr) throw std::runtime_error(what + " " + host + ": " + gai_strerror(rc));
  sockaddr_storage out{};
  std::memcpy(&out, found->ai_addr, found->ai_addrlen);
  ::freeaddrinfo(found);
  return out;
}

socklen_t length_of(const sockaddr_storage& a) {
  return a.ss_family == AF_INET ? sizeof(sockaddr_in) : sizeof(sockaddr_in6);
}

// --- UDP --------------------------------------------------------------------------------------

class UdpMavlinkLink final : public MavlinkLink {
 public:
  explicit UdpMavlinkLink(const MavlinkOutputConfig& c) {
    std::string bind_host = c.bind_address;
    int family = AF_UNSPEC;
    if (!c.host.empty()) {
      peer_ = resolve(c.host, c.port, AF_UNSPEC, "outputs.mavlink: peer");
      family = peer_.ss_family;
      has_peer_.store(true);
      // Bind in the peer's family (0.0.0.0 cannot reach an IPv6 peer).
      if (family == AF_INET6 && bind_host == "0.0.0.0") bind_host = "::";
    }
    const sockaddr_storage local = resolve(bind_host, c.bind_port, family, "outputs.mavlink: bind address");
    fd_ = ::socket(local.ss_family, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw std::runtime_error(std::string("outputs.mavlink: socket: ") + std::strerror(errno));
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&local), length_of(local)) != 0) {
      const std::string why = std::strerror(errno);
      ::close(fd_);
      throw std::runtime_error("outputs.mavlink: cannot bind " + endpoint_text(local) + ": " + why);
    }
    sockaddr_storage bound{};
    socklen_t len = sizeof bound;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &len);
    local_ = endpoint_text(bound);
    peer_text_ = has_peer_.load() ? endpoint_text(peer_) : "";
  }
  ~UdpMavlinkLink() override { ::close(fd_); }

  bool send(std::span<const std::uint8_t> frame) noexcept override {
    // The peer may change (discovery) on the link thread: a copy per sending thread, refreshed
    // without blocking when its version moved.
    thread_local const UdpMavlinkLink* cached_for = nullptr;
    thread_local std::uint32_t cached_version = 0;
    thread_local sockaddr_storage cached_peer{};
    const std::uint32_t version = peer_version_.load(std::memory_order_acquire);
    if (cached_for != this || cached_version != version) {
      std::unique_lock lock(peer_mutex_, std::try_to_lock);
      if (lock.owns_lock()) {
        cached_peer = peer_;
        cached_version = peer_version_.load(std::memory_order_relaxed);
        cached_for = this;
      }
    }
    if (cached_for != this || !has_peer_.load(std::memory_order_acquire)) {
      counters_.dropped.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    return send_to(frame, cached_peer);
  }

  bool receive(std::chrono::milliseconds timeout, const BytesHandler& on_bytes) override {
    pollfd pfd{fd_, POLLIN, 0};
    if (::poll(&pfd, 1, static_cast<int>(timeout.count())) <= 0) return false;
    bool any = false;
    for (int i = 0; i < 64; ++i) {  // drain what is queued, boundedly
      socklen_t len = sizeof last_sender_;
      const ssize_t n = ::recvfrom(fd_, buffer_.data(), buffer_.size(), 0,
                                   reinterpret_cast<sockaddr*>(&last_sender_), &len);
      if (n < 0) break;
      any = true;
      counters_.bytes_received.fetch_add(static_cast<std::uint64_t>(n), std::memory_order_relaxed);
      on_bytes(std::span(buffer_.data(), static_cast<std::size_t>(n)), monotonic_now_ns());
    }
    return any;
  }

  bool reply(std::span<const std::uint8_t> frame) noexcept override { return send_to(frame, last_sender_); }

  void adopt_sender() override {
    if (has_peer_.load() && std::memcmp(&peer_, &last_sender_, length_of(last_sender_)) == 0) return;
    {
      std::lock_guard lock(peer_mutex_);
      peer_ = last_sender_;
      peer_version_.fetch_add(1, std::memory_order_release);
      std::lock_guard text_lock(text_mutex_);
      peer_text_ = endpoint_text(peer_);
    }
    has_peer_.store(true, std::memory_order_release);
    log_line(LogPriority::kNotice, "mavlink: autopilot at " + peer() + " (on " + local_ + ")");
  }

  bool is_datagram() const override { return true; }
  bool has_peer() const override { return has_peer_.load(std::memory_order_acquire); }
  std::string peer() const override {
    std::lock_guard lock(text_mutex_);
    return peer_text_;
  }
  std::string local() const override { return local_; }

 private:
  bool send_to(std::span<const std::uint8_t> frame, const sockaddr_storage& to) noexcept {
    const ssize_t n = ::sendto(fd_, frame.data(), frame.size(), MSG_DONTWAIT,
                               reinterpret_cast<const sockaddr*>(&to), length_of(to));
    if (n == static_cast<ssize_t>(frame.size())) {
      counters_.frames_sent.fetch_add(1, std::memory_order_relaxed);
      counters_.bytes_sent.fetch_add(frame.size(), std::memory_order_relaxed);
      return true;
    }
    (n < 0 && (errno == EAGAIN || errno == ENOBUFS) ? counters_.dropped : counters_.errors)
        .fetch_add(1, std::memory_order_relaxed);
    return false;
  }

  int fd_ = -1;
  std::string local_;
  std::mutex peer_mutex_;
  sockaddr_storage peer_{};
  std::atomic<std::uint32_t> peer_version_{0};
  std::atomic<bool> has_peer_{false};
  mutable std::mutex text_mutex_;
  std::string peer_text_;
  sockaddr_storage last_sender_{};
  std::array<std::uint8_t, 2048> buffer_{};
};

// --- serial -----------------------------------------------------------------------------------

class SerialMavlinkLink final : public MavlinkLink {
 public:
  explicit SerialMavlinkLink(const MavlinkOutputConfig& c)
      : device_(c.device), port_(xsens::SerialPortOptions{c.device, static_cast<std::uint32_t>(c.baud), true, c.flow_control}) {}

  bool send(std::span<const std::uint8_t> frame) noexcept override {
    std::shared_lock lock(port_mutex_, std::try_to_lock);  // reopening: drop, never wait
    if (!lock.owns_lock() || !open_.load(std::memory_order_acquire)) {
      counters_.dropped.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    const std::optional<std::size_t> n = port_.try_write(frame);
    if (n && *n == frame.size()) {
      counters_.frames_sent.fetch_add(1, std::memory_order_relaxed);
      counters_.bytes_sent.fetch_add(frame.size(), std::memory_order_relaxed);
      return true;
    }
    // Nothing written: the UART buffer is full (dropped). Part written: the autopilot's parser
    // discards the torn frame by its CRC (an error here).
    ((n && *n == 0) ? counters_.dropped : counters_.errors).fetch_add(1, std::memory_order_relaxed);
    return false;
  }

  bool receive(std::chrono::milliseconds timeout, const BytesHandler& on_bytes) override {
    if (!open_.load(std::memory_order_acquire) && !reopen(timeout)) return false;
    const std::optional<std::size_t> n = port_.read_some(buffer_, timeout);
    if (!n) {
      log_line(LogPriority::kWarning, "mavlink: " + port_.error() + " (reopening)");
      std::unique_lock lock(port_mutex_);
      open_.store(false, std::memory_order_release);
      port_.close();
      return false;
    }
    if (*n == 0) return false;
    counters_.bytes_received.fetch_add(*n, std::memory_order_relaxed);
    on_bytes(std::span(buffer_.data(), *n), monotonic_now_ns());
    return true;
  }

  bool reply(std::span<const std::uint8_t> frame) noexcept override { return send(frame); }
  bool is_datagram() const override { return false; }
  bool has_peer() const override { return open_.load(std::memory_order_acquire); }
  std::string peer() const override { return has_peer() ? device_ : ""; }
  std::string local() const override { return device_; }

 private:
  bool reopen(std::chrono::milliseconds timeout) {
    const auto now = std::chrono::steady_clock::now();
    if (now < next_open_) {
      std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(next_open_ - now, timeout));
      return false;
    }
    next_open_ = now + kSerialReopenInterval;
    std::unique_lock lock(port_mutex_);
    if (!port_.open()) {
      if (port_.error() != last_error_) log_line(LogPriority::kWarning, "mavlink: " + port_.error() + " (retrying)");
      last_error_ = port_.error();
      return false;
    }
    if (opened_once_) counters_.reconnects.fetch_add(1, std::memory_order_relaxed);
    opened_once_ = true;
    last_error_.clear();
    open_.store(true, std::memory_order_release);
    log_line(LogPriority::kNotice, "mavlink: " + device_ + " open");
    return true;
  }

  std::string device_;
  xsens::SerialPort port_;
  std::shared_mutex port_mutex_;  // exclusive while opening / closing
  std::atomic<bool> open_{false};
  bool opened_once_ = false;
  std::string last_error_;
  std::chrono::steady_clock::time_point next_open_{};
  std::array<std::uint8_t, 4096> buffer_{};
};

}  // namespace

std::unique_ptr<MavlinkLink> open_mavlink_link(const MavlinkOutputConfig& config) {
  if (config.transport == MavlinkTransport::kSerial) return std::make_unique<SerialMavlinkLink>(config);
  return std::make_unique<UdpMavlinkLink>(config);
}

}  // namespace licd::daemon
