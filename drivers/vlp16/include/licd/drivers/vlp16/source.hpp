#pragma once
// Where VLP-16 datagrams come from: pcap captures, raw payload files and the live socket.
// Every source hands the same Datagram to the same driver (Vlp16Driver::on_datagram).
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "licd/drivers/vlp16/wire.hpp"

namespace licd::vlp16 {

struct Datagram {
  std::span<const std::uint8_t> payload;  // the UDP payload
  std::int64_t arrival_ns = 0;  // host CLOCK_MONOTONIC at reception, or the capture time
  std::int64_t utc_ns = 0;      // wall-clock UTC at reception (time reference); 0 = unknown
  std::uint16_t dst_port = 0;   // 0 = unknown (raw payload files)
};
using DatagramHandler = std::function<void(const Datagram&)>;

struct FileReadStats {
  std::uint64_t records = 0;       // pcap records / raw chunks read
  std::uint64_t delivered = 0;     // datagrams handed on
  std::uint64_t not_udp = 0;       // non-IPv4/UDP frames, IP fragments
  std::uint64_t other_port = 0;    // UDP to other ports
  std::uint64_t truncated = 0;     // capture shorter than the UDP length / partial raw chunk
  std::string error;               // why the file could not be read (empty on success)
};

struct PcapOptions {
  std::uint16_t data_port = kDataPort;          // 0 = any port
  std::uint16_t position_port = kPositionPort;  // 0 = any port
};

// Reads a pcap (Ethernet, 802.1Q, Linux cooked v1/v2, raw IP, BSD loopback), delivering the
// UDP payloads sent to the data or position port with the capture time as arrival and
// reference. Returns false (stats.error set) when the file cannot be opened.
bool read_pcap(const std::string& path, const DatagramHandler& handler, FileReadStats& stats,
               const PcapOptions& options = {});

// Reads a file of concatenated 1206-byte data payloads (no times: arrival and reference 0).
bool read_raw_payloads(const std::string& path, const DatagramHandler& handler,
                       FileReadStats& stats);

// True if the file starts with a pcap magic number (classic in either byte order and
// precision, or pcapng).
bool looks_like_pcap(const std::string& path);

struct UdpSourceConfig {
  std::string bind_address = "0.0.0.0";
  std::uint16_t data_port = kDataPort;          // 0 = an ephemeral port (tests)
  bool listen_position = true;
  std::uint16_t position_port = kPositionPort;  // 0 = an ephemeral port (tests)
  // Accept only this IPv4 sender. Empty: lock onto the first sender (data or position
  // packet) and count the others; after relock_after_ns of silence from it, the next sender
  // takes over (a sensor that changed address), logged.
  std::string source_address;
  std::int64_t relock_after_ns = 2'000'000'000;
  int receive_buffer_bytes = 16 << 20;  // SO_RCVBUFFORCE, else SO_RCVBUF (capped by rmem_max)
  // Called on the run() thread: the first datagram from a foreign sender and a relock
  // (warning = true), the first lock (false). Empty: spdlog::warn / spdlog::info.
  std::function<void(bool warning, const std::string&)> on_source_event;
};

struct UdpSourceStats {
  std::uint64_t received = 0;
  std::uint64_t filtered = 0;   // from another sender than the configured or locked source
  std::uint64_t relocks = 0;    // the locked source changed (after its silence)
  std::uint64_t truncated = 0;  // larger than the receive buffer
  std::uint64_t errors = 0;     // recvmsg errors other than "would block"
};

// Live source: one socket per port, kernel receive timestamps (SO_TIMESTAMPNS), a large
// receive buffer. run() blocks on the calling thread (the daemon gives it its own) until
// stop(), which any thread may call. Construction throws std::runtime_error when a socket
// cannot be opened or bound.
class UdpSource {
 public:
  UdpSource(UdpSourceConfig config, DatagramHandler handler);
  ~UdpSource();
  UdpSource(const UdpSource&) = delete;
  UdpSource& operator=(const UdpSource&) = delete;

  void run();
  void stop();

  std::uint16_t data_port() const;      // as bound
  std::uint16_t position_port() const;  // as bound (0 if not listening)
  int receive_buffer_bytes() const;     // as granted by the kernel
  UdpSourceStats stats() const;
  // The sender accepted: the configured source_address, the locked one ("" before the first
  // datagram), as text.
  std::string source() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace licd::vlp16
