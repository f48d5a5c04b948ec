#include "licd/drivers/xsens/serial_source.hpp"

#include <fcntl.h>
#include <linux/serial.h>
#include <poll.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <thread>

// Asio's scheduler trips g++ 12's -Wnull-dereference once inlined (a false positive in
// /usr/include); silence it for these headers only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <boost/asio/io_context.hpp>
#include <boost/asio/serial_port.hpp>
#include <boost/asio/write.hpp>
#pragma GCC diagnostic pop
#include <spdlog/spdlog.h>

#include "licd/drivers/common/host_clock.hpp"

namespace licd::xsens {

std::int64_t monotonic_now_ns() { return host_monotonic_ns(); }

// --- SerialPort ---------------------------------------------------------------------------

struct SerialPort::Impl {
  boost::asio::io_context io;
  boost::asio::serial_port port{io};
};

SerialPort::SerialPort(SerialPortOptions options)
    : impl_(std::make_unique<Impl>()), options_(std::move(options)) {}

SerialPort::~SerialPort() { close(); }

bool SerialPort::is_open() const { return impl_->port.is_open(); }

void SerialPort::close() {
  boost::system::error_code ignored;
  impl_->port.close(ignored);
}

bool SerialPort::open() {
  close();
  boost::system::error_code ec;
  impl_->port.open(options_.device, ec);
  if (ec) {
    error_ = options_.device + ": " + ec.message();
    return false;
  }
  if (!claim_exclusive() || !configure()) {
    close();
    return false;
  }
  try_low_latency();
  return true;
}

// One reader per device, as gpsd does: an flock on the device (held until close; the kernel
// drops it when the holder dies) refuses a second licd, or any tool that locks the tty, even
// as root; TIOCEXCL then refuses further open()s by unprivileged processes. Not every tty
// driver honours TIOCEXCL, so it is best effort.
bool SerialPort::claim_exclusive() {
  const int fd = impl_->port.native_handle();
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    error_ = options_.device + ": in use by another process (the device is locked: " + std::strerror(errno) + ")";
    return false;
  }
  ::ioctl(fd, TIOCEXCL);
  return true;
}

bool SerialPort::configure() {
  using boost::asio::serial_port_base;
  boost::system::error_code ec;
  auto& port = impl_->port;
  port.set_option(serial_port_base::baud_rate(options_.baud), ec);
  if (!ec) port.set_option(serial_port_base::character_size(8), ec);
  if (!ec) port.set_option(serial_port_base::parity(serial_port_base::parity::none), ec);
  if (!ec) port.set_option(serial_port_base::stop_bits(serial_port_base::stop_bits::one), ec);
  if (!ec) port.set_option(serial_port_base::flow_control(options_.rtscts ? serial_port_base::flow_control::hardware
                                                                         : serial_port_base::flow_control::none),
                           ec);
  if (ec) {
    error_ = options_.device + ": cannot set line options: " + ec.message();
    return false;
  }
  // Raw mode regardless of what the port was left in (asio clears most flags; be explicit).
  termios tio{};
  const int fd = port.native_handle();
  if (tcgetattr(fd, &tio) != 0) {
    error_ = options_.device + ": tcgetattr: " + std::strerror(errno);
    return false;
  }
  const speed_t ispeed = cfgetispeed(&tio);
  const speed_t ospeed = cfgetospeed(&tio);
  cfmakeraw(&tio);
  cfsetispeed(&tio, ispeed);
  cfsetospeed(&tio, ospeed);
  tio.c_cflag |= CLOCAL | CREAD;
  if (options_.rtscts) tio.c_cflag |= CRTSCTS;
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (tcsetattr(fd, TCSANOW, &tio) != 0) {
    error_ = options_.device + ": tcsetattr: " + std::strerror(errno);
    return false;
  }
  tcflush(fd, TCIFLUSH);
  return true;
}

// ASYNC_LOW_LATENCY makes the UART driver push bytes to the tty at once instead of after
// its flip-buffer timer (up to ~16 ms on FTDI-style adapters). Not all drivers (nor ptys)
// implement TIOCSSERIAL; that is not an error.
void SerialPort::try_low_latency() {
  low_latency_active_ = false;
  if (!options_.low_latency) return;
  const int fd = impl_->port.native_handle();
  serial_struct ss{};
  if (ioctl(fd, TIOCGSERIAL, &ss) != 0) return;
  ss.flags |= ASYNC_LOW_LATENCY;
  low_latency_active_ = ioctl(fd, TIOCSSERIAL, &ss) == 0;
}

bool SerialPort::write_all(std::span<const std::uint8_t> bytes) {
  if (!is_open()) return false;
  boost::system::error_code ec;
  boost::asio::write(impl_->port, boost::asio::buffer(bytes.data(), bytes.size()), ec);
  if (ec) error_ = options_.device + ": write: " + ec.message();
  return !ec;
}

std::optional<std::size_t> SerialPort::try_write(std::span<const std::uint8_t> bytes) {
  if (!is_open()) return std::nullopt;
  // O_NONBLOCK from the first try_write on: read_some polls anyway, and Asio's write_all waits
  // for POLLOUT itself when a write would block.
  const int fd = impl_->port.native_handle();
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0 && (flags & O_NONBLOCK) == 0) ::fcntl(fd, F_SETFL, flags | O_NONBLOCK);
  const ssize_t n = ::write(fd, bytes.data(), bytes.size());
  if (n >= 0) return static_cast<std::size_t>(n);
  if (errno == EAGAIN || errno == EINTR) return 0;
  error_ = options_.device + ": write: " + std::strerror(errno);
  return std::nullopt;
}

std::optional<std::size_t> SerialPort::read_some(std::span<std::uint8_t> buffer,
                                                 std::chrono::milliseconds timeout) {
  if (!is_open()) return std::nullopt;
  pollfd pfd{impl_->port.native_handle(), POLLIN, 0};
  const int ready = ::poll(&pfd, 1, static_cast<int>(timeout.count()));
  if (ready < 0) {
    if (errno == EINTR) return 0;
    error_ = options_.device + ": poll: " + std::strerror(errno);
    return std::nullopt;
  }
  if (ready == 0) return 0;
  if ((pfd.revents & POLLIN) == 0) {  // POLLHUP / POLLERR / POLLNVAL: the device is gone
    error_ = options_.device + ": device hung up";
    return std::nullopt;
  }
  const ssize_t n = ::read(pfd.fd, buffer.data(), buffer.size());
  if (n > 0) return static_cast<std::size_t>(n);
  if (n < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
  error_ = options_.device + (n == 0 ? ": end of stream" : ": read: " + std::string(std::strerror(errno)));
  return std::nullopt;
}

// --- XsensSerialSource ----------------------------------------------------------------------

XsensSerialSource::XsensSerialSource(XsensSerialSourceOptions options,
                                     HostTimeTranslator translator)
    : options_(std::move(options)), decoder_(std::move(translator)) {}

XsensSerialStats XsensSerialSource::stats() const {
  std::lock_guard lock(stats_mutex_);
  return published_;
}

void XsensSerialSource::publish_stats() {
  working_.stream = decoder_.stats();
  std::lock_guard lock(stats_mutex_);
  published_ = working_;
}

bool XsensSerialSource::connect(SerialPort& port, std::stop_token stop) {
  bool warned = false;
  while (!stop.stop_requested()) {
    if (port.open()) break;
    ++working_.open_failures;
    if (!warned) spdlog::warn("xsens: {} (retrying every {} ms)", port.error(),
                              options_.reconnect_interval.count());
    warned = true;
    publish_stats();
    std::this_thread::sleep_for(options_.reconnect_interval);
  }
  if (stop.stop_requested()) return false;
  ++working_.connects;
  working_.low_latency = port.low_latency_active();
  spdlog::info("xsens: connected to {} at {} baud{}", options_.port.device, options_.port.baud,
               port.low_latency_active() ? " (low latency)" : "");
  if (options_.configure) {
    XsensController controller(port);
    const ControlResult r = controller.start_measurement(*options_.configure);
    if (!r) {
      ++working_.configure_failures;
      spdlog::error("xsens: configuration failed: {}", r.message);
      port.close();
      return false;
    }
    if (!r.message.empty()) spdlog::warn("xsens: {}", r.message);
  }
  decoder_.reset();  // new connection: no partial frame, new time series
  publish_stats();
  return true;
}

void XsensSerialSource::read_until_failure(SerialPort& port, std::stop_token stop,
                                           const XsensStreamDecoder::DataHandler& on_data) {
  std::array<std::uint8_t, 4096> buffer{};
  while (!stop.stop_requested()) {
    const std::optional<std::size_t> n = port.read_some(buffer, options_.read_timeout);
    if (!n) {
      ++working_.disconnects;
      spdlog::warn("xsens: {}; reconnecting", port.error());
      port.close();
      publish_stats();
      return;
    }
    if (*n == 0) continue;
    const std::int64_t arrival_ns = monotonic_now_ns();
    const std::span<const std::uint8_t> bytes(buffer.data(), *n);
    working_.bytes += *n;
    if (on_bytes_) on_bytes_(bytes, arrival_ns);
    decoder_.push(bytes, arrival_ns, on_data);
    publish_stats();
  }
}

void XsensSerialSource::run(std::stop_token stop, const XsensStreamDecoder::DataHandler& on_data) {
  SerialPort port(options_.port);
  while (!stop.stop_requested()) {
    if (!connect(port, stop)) {
      if (!stop.stop_requested()) std::this_thread::sleep_for(options_.reconnect_interval);
      continue;
    }
    read_until_failure(port, stop, on_data);
  }
  port.close();
  publish_stats();
}

}  // namespace licd::xsens
