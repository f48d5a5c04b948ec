#include <sys/socket.h>
#include <sys/types.h>
#include <time.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <algorithm>
#include <netinet/in.h>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

// Asio's scheduler trips GCC's -Wnull-dereference once inlined at -O3 (a false positive in
// boost/asio/detail/impl/scheduler.ipp); silence it for Asio only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#pragma GCC diagnostic pop

#include <spdlog/spdlog.h>
#include "licd/drivers/common/host_clock.hpp"

#include "licd/drivers/vlp16/source.hpp"

namespace licd::vlp16 {
namespace {

namespace asio = boost::asio;
using asio::ip::udp;

}  // namespace

struct UdpSource::Impl {
  struct Port {
    explicit Port(asio::io_context& io) : socket(io) {}
    udp::socket socket;
  };

  UdpSourceConfig config;
  DatagramHandler handler;
  asio::io_context io;
  std::vector<std::unique_ptr<Port>> ports;
  std::optional<asio::ip::address> source_filter;
  bool lock_on_first = false;          // no source_address configured
  std::int64_t source_last_ns = 0;     // monotonic time of the accepted source's last datagram
  bool warned_foreign = false;
  mutable std::mutex source_text_mutex;  // source_text is read by stats readers
  std::string source_text;
  int granted_rcvbuf = 0;
  std::atomic<bool> stop_requested{false};
  std::atomic<std::uint64_t> received{0}, filtered{0}, truncated{0}, errors{0}, relocks{0};
  std::array<std::uint8_t, 2048> buffer{};  // > both payload sizes: larger ones are truncated

  Impl(UdpSourceConfig c, DatagramHandler h) : config(std::move(c)), handler(std::move(h)) {
    if (!config.source_address.empty()) {
      boost::system::error_code ec;
      source_filter = asio::ip::make_address(config.source_address, ec);
      if (ec) throw std::runtime_error("vlp16: bad source address " + config.source_address);
      set_source_text(source_filter->to_string());
    } else {
      lock_on_first = true;
    }
    open(config.data_port);
    if (config.listen_position) open(config.position_port);
  }

  void open(std::uint16_t port) {
    boost::system::error_code ec;
    const auto address = asio::ip::make_address(config.bind_address, ec);
    if (ec) throw std::runtime_error("vlp16: bad bind address " + config.bind_address);
    auto p = std::make_unique<Port>(io);
    udp::socket& s = p->socket;
    const udp::endpoint endpoint(address, port);
    s.open(endpoint.protocol());
    s.set_option(udp::socket::reuse_address(true));
    // SO_RCVBUFFORCE passes net.core.rmem_max with CAP_NET_ADMIN; otherwise the capped request.
    const int wanted = config.receive_buffer_bytes;
    if (setsockopt(s.native_handle(), SOL_SOCKET, SO_RCVBUFFORCE, &wanted, sizeof wanted) != 0) {
      s.set_option(asio::socket_base::receive_buffer_size(wanted), ec);
    }
    asio::socket_base::receive_buffer_size granted;
    s.get_option(granted, ec);
    granted_rcvbuf = granted.value();
    const int on = 1;
    // Kernel receive time stamps: the arrival time without our scheduling delay.
    if (setsockopt(s.native_handle(), SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) != 0) {
      ++errors;
    }
    s.bind(endpoint, ec);
    if (ec) throw std::runtime_error("vlp16: cannot bind UDP " + config.bind_address + ":" +
                                     std::to_string(port) + ": " + ec.message());
    s.non_blocking(true);
    ports.push_back(std::move(p));
  }

  void arm(udp::socket& s) {
    s.async_wait(udp::socket::wait_read, [this, &s](const boost::system::error_code& ec) {
      if (ec) return;  // cancelled (stop)
      drain(s);
      arm(s);
    });
  }

  // Reads every datagram queued on the socket.
  void drain(udp::socket& s) {
    while (true) {
      sockaddr_storage from{};
      iovec iov{buffer.data(), buffer.size()};
      alignas(cmsghdr) std::array<char, CMSG_SPACE(sizeof(timespec))> control{};
      msghdr msg{};
      msg.msg_name = &from;
      msg.msg_namelen = sizeof from;
      msg.msg_iov = &iov;
      msg.msg_iovlen = 1;
      msg.msg_control = control.data();
      msg.msg_controllen = control.size();
      const ssize_t n = recvmsg(s.native_handle(), &msg, MSG_DONTWAIT);
      if (n < 0) {
        if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) ++errors;
        if (errno == EINTR) continue;
        return;
      }
      ++received;
      if ((msg.msg_flags & MSG_TRUNC) != 0) {
        ++truncated;
        continue;
      }
      if (!accept_sender(from)) continue;
      deliver(s, msg, static_cast<std::size_t>(n));
    }
  }

  static std::optional<asio::ip::address> sender_address(const sockaddr_storage& from) {
    if (from.ss_family == AF_INET) {
      sockaddr_in in{};
      std::memcpy(&in, &from, sizeof in);
      return asio::ip::address_v4(ntohl(in.sin_addr.s_addr));
    }
    if (from.ss_family == AF_INET6) {
      sockaddr_in6 in6{};
      std::memcpy(&in6, &from, sizeof in6);
      asio::ip::address_v6::bytes_type bytes;
      std::memcpy(bytes.data(), in6.sin6_addr.s6_addr, bytes.size());
      return asio::ip::address_v6(bytes);
    }
    return std::nullopt;
  }

  void set_source_text(std::string text) {
    std::lock_guard lock(source_text_mutex);
    source_text = std::move(text);
  }

  void report(const std::string& message, bool warning) const {
    if (config.on_source_event) config.on_source_event(warning, message);
    else if (warning) spdlog::warn("{}", message);
    else spdlog::info("{}", message);
  }

  // One sensor per socket: packets of a second VLP-16 (or anyone else) on the same port would
  // be merged into the sweeps. Only the configured or the first sender is accepted.
  bool accept_sender(const sockaddr_storage& from) {
    const auto sender = sender_address(from);
    const std::int64_t now = now_ns(CLOCK_MONOTONIC);
    if (sender && source_filter && *sender == *source_filter) {
      source_last_ns = now;
      return true;
    }
    const bool silent = source_filter && now - source_last_ns > config.relock_after_ns;
    if (sender && lock_on_first && (!source_filter || silent)) {
      if (source_filter) {
        ++relocks;
        report("vlp16: source " + source_filter->to_string() + " silent for " +
                   std::to_string((now - source_last_ns) / 1'000'000) + " ms; now accepting " +
                   sender->to_string(), true);
      } else {
        report("vlp16: accepting packets from " + sender->to_string() +
                   " only (first sender; set sensors.lidar.source_address to choose)", false);
      }
      source_filter = *sender;
      source_last_ns = now;
      set_source_text(sender->to_string());
      return true;
    }
    ++filtered;
    if (!warned_foreign) {
      warned_foreign = true;
      report("vlp16: ignoring packets from " + (sender ? sender->to_string() : std::string("?")) +
                 ": accepting only " + (source_filter ? source_filter->to_string() : std::string("?")) +
                 " (counted as filtered; logged once)", true);
    }
    return false;
  }

  void deliver(udp::socket& s, msghdr& msg, std::size_t n) {
    const std::int64_t real_now = host_realtime_ns();
    const std::int64_t mono_now = host_monotonic_ns();
    std::int64_t utc_ns = real_now;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec ts{};
        std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
        utc_ns = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
      }
    }
    // The kernel stamps with CLOCK_REALTIME; carry the age of the datagram over to the
    // monotonic clock so that wall-clock steps never reach arrival_ns.
    const std::int64_t age_ns = std::max<std::int64_t>(0, real_now - utc_ns);
    const std::uint16_t port = s.local_endpoint().port();
    handler(Datagram{std::span<const std::uint8_t>(buffer.data(), n), mono_now - age_ns, utc_ns,
                     port});
  }
};

UdpSource::UdpSource(UdpSourceConfig config, DatagramHandler handler)
    : impl_(std::make_unique<Impl>(std::move(config), std::move(handler))) {}

UdpSource::~UdpSource() = default;

void UdpSource::run() {
  Impl& m = *impl_;
  if (!m.stop_requested.exchange(false)) {
    for (auto& p : m.ports) m.arm(p->socket);
    m.io.run();  // returns at once if stop() came first
    for (auto& p : m.ports) {
      boost::system::error_code ec;
      p->socket.cancel(ec);
    }
    m.io.restart();
    m.io.poll();  // retire the cancelled waits
  }
  m.stop_requested = false;
  m.io.restart();
}

void UdpSource::stop() {
  impl_->stop_requested = true;
  impl_->io.stop();
}

std::uint16_t UdpSource::data_port() const { return impl_->ports[0]->socket.local_endpoint().port(); }

std::uint16_t UdpSource::position_port() const {
  return impl_->ports.size() > 1 ? impl_->ports[1]->socket.local_endpoint().port() : 0;
}

int UdpSource::receive_buffer_bytes() const { return impl_->granted_rcvbuf; }

UdpSourceStats UdpSource::stats() const {
  return {impl_->received.load(), impl_->filtered.load(), impl_->relocks.load(),
          impl_->truncated.load(), impl_->errors.load()};
}

std::string UdpSource::source() const {
  std::lock_guard lock(impl_->source_text_mutex);
  return impl_->source_text;
}

}  // namespace licd::vlp16
