#pragma once
// The transports of a MAVLink companion link: UDP (a fixed peer, or discovery: the peer is
// whoever sent an autopilot HEARTBEAT to the bound port) and serial (licd's SerialPort,
// reopened when the device goes away, as the Xsens driver does). One socket or port carries
// both directions, so an autopilot that answers to the source of licd's datagrams is heard.
//
// Threads: send() from any thread (the pose thread, the link thread), never blocking: a frame
// the socket or UART buffer cannot take whole now is dropped and counted. receive(), reply()
// and adopt_sender() from the link thread only.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "licd/daemon/daemon_config.hpp"

namespace licd::daemon {

struct MavlinkLinkCounters {
  std::atomic<std::uint64_t> frames_sent{0};
  std::atomic<std::uint64_t> bytes_sent{0};
  std::atomic<std::uint64_t> dropped{0};   // buffer full, or no peer yet
  std::atomic<std::uint64_t> errors{0};    // send errors, torn (partially written) serial frames
  std::atomic<std::uint64_t> bytes_received{0};
  std::atomic<std::uint64_t> reconnects{0};  // serial: opens after the first
};

class MavlinkLink {
 public:
  using BytesHandler = std::function<void(std::span<const std::uint8_t> bytes, std::int64_t rx_ns)>;
  virtual ~MavlinkLink() = default;

  // Any thread; never blocks.
  virtual bool send(std::span<const std::uint8_t> frame) noexcept = 0;
  // Link thread: waits up to timeout for input and hands it over (one datagram per call of
  // on_bytes for UDP). Reopens a lost serial port. False when nothing arrived.
  virtual bool receive(std::chrono::milliseconds timeout, const BytesHandler& on_bytes) = 0;
  // To the sender of the last input received (UDP: that datagram's source).
  virtual bool reply(std::span<const std::uint8_t> frame) noexcept = 0;
  // UDP discovery: the last input's sender becomes the peer (no-op otherwise).
  virtual void adopt_sender() {}
  virtual bool is_datagram() const = 0;
  virtual bool has_peer() const = 0;
  virtual std::string peer() const = 0;   // "address:port", the device, or "" (not discovered yet)
  virtual std::string local() const = 0;  // the bound address or device
  const MavlinkLinkCounters& counters() const { return counters_; }

 protected:
  MavlinkLinkCounters counters_;
};

// Throws std::runtime_error for a configuration that cannot work (unresolvable peer, a port
// that cannot be bound). A serial device that is absent is not an error: it is retried.
std::unique_ptr<MavlinkLink> open_mavlink_link(const MavlinkOutputConfig& config);

}  // namespace licd::daemon
