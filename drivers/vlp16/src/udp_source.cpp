#include <sys/socket.h>
#include <sys/types.h>
#include <time.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <algorithm>
#include <netinet/in.h>
#include <optional>
#include <stdexcept>
#include <vector>

// Asio's scheduler trips GCC's -Wnull-dereference once inlined at -O3 (a false positive in
// boost/asio/detail/impl/scheduler.ipp); silence it for Asio only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#pragma GCC diagnostic pop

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
  int granted_rcvbuf = 0;
  std::atomic<bool> stop_requested{false};
  std::atomic<std::uint64_t> received{0}, filtered{0}, truncated{0}, errors{0};
  std::array<std::uint8_t, 2048> buffer{};  // > both payload sizes: larger ones are truncated

  Impl(UdpSourceConfig c, DatagramHandler h) : config(std::move(c)), handler(std::move(h)) {
    if (!config.source_address.empty()) {
      boost::system::error_code ec;
      source_filter = asio::ip::make_address(config.source_address, ec);
      if (ec) throw std::runtime_error("vlp16: bad source address " + config.source_address);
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
      if (source_filter && !from_source(from)) {
        ++filtered;
        continue;
      }
      deliver(s, msg, static_cast<std::size_t>(n));
    }
  }

  bool from_source(const sockaddr_storage& from) const {
    if (from.ss_family == AF_INET && source_filter->is_v4()) {
      sockaddr_in in{};
      std::memcpy(&in, &from, sizeof in);
      return asio::ip::address_v4(ntohl(in.sin_addr.s_addr)) == source_filter->to_v4();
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
  return {impl_->received.load(), impl_->filtered.load(), impl_->truncated.load(),
          impl_->errors.load()};
}

}  // namespace licd::vlp16
