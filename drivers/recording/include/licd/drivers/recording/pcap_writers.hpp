#pragma once
// Writers of the two pcap streams of a recording (docs/recording-format.md):
//   lidar.pcap  LINKTYPE_ETHERNET, one Ethernet+IPv4+UDP frame per datagram
//   imu.pcap    LINKTYPE_USER0 (147), one record per chunk of serial bytes, no header
// Both use nanosecond-precision pcap (magic a1b23c4d). Record times are absolute:
// realtime = arrival_ns (host CLOCK_MONOTONIC) + monotonic_to_realtime_ns, the offset the
// manifest stores; replay subtracts it again. Not thread-safe: one writer thread per file.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "licd/drivers/recording/endpoint.hpp"

namespace licd::recording {

inline constexpr int kLinkTypeEthernet = 1;   // DLT_EN10MB
inline constexpr int kLinkTypeUser0 = 147;    // DLT_USER0: the serial-chunk stream
inline constexpr std::size_t kMaxUdpPayload = 65507;  // 65535 - IPv4 header - UDP header
inline constexpr std::size_t kMaxSerialChunk = 65535; // one pcap record; longer writes split

struct PcapWriterStats {
  std::uint64_t records = 0;         // pcap records written
  std::uint64_t payload_bytes = 0;   // UDP payload / serial bytes written
  std::uint64_t rejected = 0;        // writes refused (time not representable, oversize)
};

class PcapFile;  // libpcap dumper, hidden from users

class UdpPcapWriter {
 public:
  explicit UdpPcapWriter(const std::filesystem::path& file,
                         std::int64_t monotonic_to_realtime_ns = 0);
  ~UdpPcapWriter();
  UdpPcapWriter(const UdpPcapWriter&) = delete;
  UdpPcapWriter& operator=(const UdpPcapWriter&) = delete;

  // Writes one datagram. Refused (counted) if the payload exceeds kMaxUdpPayload or the
  // absolute time falls outside the pcap range (1970..2106), or after close().
  void write(std::int64_t arrival_ns, const Endpoint& src, const Endpoint& dst,
             std::span<const std::uint8_t> payload);
  void flush();  // throws std::runtime_error if the file has an I/O error
  void close();  // flush and close; idempotent
  std::string io_error() const;  // the first I/O error ("lidar.pcap: No space left on device"), or ""
  const PcapWriterStats& stats() const { return stats_; }

 private:
  std::unique_ptr<PcapFile> file_;
  std::vector<std::uint8_t> frame_;  // reused frame buffer: no allocation per datagram
  std::uint16_t next_ip_id_ = 0;
  PcapWriterStats stats_;
};

class SerialCaptureWriter {
 public:
  explicit SerialCaptureWriter(const std::filesystem::path& file,
                               std::int64_t monotonic_to_realtime_ns = 0);
  ~SerialCaptureWriter();
  SerialCaptureWriter(const SerialCaptureWriter&) = delete;
  SerialCaptureWriter& operator=(const SerialCaptureWriter&) = delete;

  // Writes the bytes read at once from the serial port, stamped with their arrival time.
  void write(std::int64_t arrival_ns, std::span<const std::uint8_t> bytes);
  void flush();
  void close();
  std::string io_error() const;  // as UdpPcapWriter::io_error
  const PcapWriterStats& stats() const { return stats_; }

 private:
  std::unique_ptr<PcapFile> file_;
  PcapWriterStats stats_;
};

// Builds the Ethernet+IPv4+UDP frame for one datagram (IPv4 header checksum and UDP
// checksum valid). Exposed for tests and for tools that emit frames themselves.
std::size_t build_udp_frame(const Endpoint& src, const Endpoint& dst, std::uint16_t ip_id,
                            std::span<const std::uint8_t> payload, std::span<std::uint8_t> out);
inline constexpr std::size_t kUdpFrameOverhead = 14 + 20 + 8;

// The ones'-complement Internet checksum (RFC 1071) of the bytes.
std::uint16_t internet_checksum(std::span<const std::uint8_t> bytes, std::uint32_t seed = 0);

}  // namespace licd::recording
