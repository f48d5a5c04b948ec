#include "licd/drivers/recording/pcap_writers.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "licd/drivers/common/file_modes.hpp"
#include "pcap_file.hpp"

namespace licd::recording {
namespace {

constexpr int kSnapLength = 65535 + 64;
constexpr std::int64_t kNsPerSecond = 1'000'000'000;

void put_u16(std::span<std::uint8_t> out, std::size_t at, std::uint16_t v) {
  out[at] = static_cast<std::uint8_t>(v >> 8);
  out[at + 1] = static_cast<std::uint8_t>(v & 0xFF);
}

// Locally administered unicast MAC derived from the IP, so that each endpoint keeps one
// MAC across the file (Wireshark's conversation views stay tidy). Broadcast stays broadcast.
void put_mac(std::span<std::uint8_t> out, std::size_t at, const std::array<std::uint8_t, 4>& ip) {
  const bool broadcast = ip == std::array<std::uint8_t, 4>{255, 255, 255, 255};
  out[at] = broadcast ? 0xFF : 0x02;
  out[at + 1] = broadcast ? 0xFF : 0x00;
  for (std::size_t i = 0; i < 4; ++i) out[at + 2 + i] = broadcast ? 0xFF : ip[i];
}

}  // namespace

std::uint16_t internet_checksum(std::span<const std::uint8_t> bytes, std::uint32_t seed) {
  std::uint64_t sum = seed;
  for (std::size_t i = 0; i + 1 < bytes.size(); i += 2) {
    sum += static_cast<std::uint32_t>(bytes[i] << 8 | bytes[i + 1]);
  }
  if (bytes.size() % 2 != 0) sum += static_cast<std::uint32_t>(bytes.back() << 8);
  while (sum >> 16) sum = (sum & 0xFFFF) + (sum >> 16);
  return static_cast<std::uint16_t>(~sum & 0xFFFF);
}

std::size_t build_udp_frame(const Endpoint& src, const Endpoint& dst, std::uint16_t ip_id,
                            std::span<const std::uint8_t> payload, std::span<std::uint8_t> out) {
  const std::size_t total = kUdpFrameOverhead + payload.size();
  if (payload.size() > kMaxUdpPayload || out.size() < total) return 0;
  // Ethernet II
  put_mac(out, 0, dst.ip);
  put_mac(out, 6, src.ip);
  put_u16(out, 12, 0x0800);
  // IPv4, 20-byte header, DF, TTL 64, protocol UDP
  const auto ip = out.subspan(14, 20);
  ip[0] = 0x45;
  ip[1] = 0;
  put_u16(ip, 2, static_cast<std::uint16_t>(20 + 8 + payload.size()));
  put_u16(ip, 4, ip_id);
  put_u16(ip, 6, 0x4000);
  ip[8] = 64;
  ip[9] = 17;
  put_u16(ip, 10, 0);
  std::copy(src.ip.begin(), src.ip.end(), ip.begin() + 12);
  std::copy(dst.ip.begin(), dst.ip.end(), ip.begin() + 16);
  put_u16(ip, 10, internet_checksum(ip));
  // UDP with checksum over the pseudo-header (0 means "none", so 0 is sent as 0xFFFF)
  const auto udp = out.subspan(34, 8 + payload.size());
  const auto udp_length = static_cast<std::uint16_t>(8 + payload.size());
  put_u16(udp, 0, src.port);
  put_u16(udp, 2, dst.port);
  put_u16(udp, 4, udp_length);
  put_u16(udp, 6, 0);
  std::copy(payload.begin(), payload.end(), udp.begin() + 8);
  std::uint32_t pseudo = 17u + udp_length;
  for (std::size_t i = 0; i < 4; i += 2) {
    pseudo += static_cast<std::uint32_t>(src.ip[i] << 8 | src.ip[i + 1]);
    pseudo += static_cast<std::uint32_t>(dst.ip[i] << 8 | dst.ip[i + 1]);
  }
  const std::uint16_t udp_sum = internet_checksum(udp, pseudo);
  put_u16(udp, 6, udp_sum == 0 ? 0xFFFF : udp_sum);
  return total;
}

// ---- PcapFile ----

PcapFile::PcapFile(const std::filesystem::path& path, int link_type,
                   std::int64_t monotonic_to_realtime_ns)
    : path_(path), monotonic_to_realtime_ns_(monotonic_to_realtime_ns) {
  pcap_ = pcap_open_dead_with_tstamp_precision(link_type, kSnapLength, PCAP_TSTAMP_PRECISION_NANO);
  if (pcap_ == nullptr) throw std::runtime_error("pcap: cannot create a writer for " + path.string());
  try {
    create_file_with_mode(path);  // pcap_dump_open keeps the mode: 0640 whatever the umask
  } catch (const std::exception& e) {
    pcap_close(pcap_);
    throw std::runtime_error(std::string("pcap: ") + e.what());
  }
  dumper_ = pcap_dump_open(pcap_, path.c_str());
  if (dumper_ == nullptr) {
    const std::string error = pcap_geterr(pcap_);
    pcap_close(pcap_);
    throw std::runtime_error("pcap: cannot open " + path.string() + " for writing: " + error);
  }
}

PcapFile::~PcapFile() {
  try {
    close();
  } catch (...) {
    // Destructors must not throw; close() explicitly to see I/O errors.
  }
}

std::optional<timeval> PcapFile::record_time(std::int64_t arrival_ns) const {
  std::int64_t realtime_ns = 0;
  if (__builtin_add_overflow(arrival_ns, monotonic_to_realtime_ns_, &realtime_ns)) return std::nullopt;
  if (realtime_ns < 0) return std::nullopt;
  const std::int64_t seconds = realtime_ns / kNsPerSecond;
  if (seconds > std::numeric_limits<std::uint32_t>::max()) return std::nullopt;
  timeval ts{};
  ts.tv_sec = static_cast<time_t>(seconds);
  ts.tv_usec = static_cast<suseconds_t>(realtime_ns % kNsPerSecond);  // ns: nano-precision file
  return ts;
}

bool PcapFile::write(const timeval& ts, std::span<const std::uint8_t> record) {
  if (dumper_ == nullptr) return false;
  pcap_pkthdr header{};
  header.ts = ts;
  header.caplen = static_cast<bpf_u_int32>(record.size());
  header.len = header.caplen;
  pcap_dump(reinterpret_cast<u_char*>(dumper_), &header, record.data());
  if (std::ferror(pcap_dump_file(dumper_)) != 0) note_io_error();
  return true;
}

void PcapFile::note_io_error() {
  if (io_error_.empty()) io_error_ = path_.filename().string() + ": " + std::strerror(errno);
}

void PcapFile::flush() {
  if (dumper_ == nullptr) return;
  if (pcap_dump_flush(dumper_) != 0 || std::ferror(pcap_dump_file(dumper_)) != 0) {
    note_io_error();
    throw std::runtime_error("pcap: I/O error writing " + path_.string());
  }
}

void PcapFile::close() {
  if (dumper_ == nullptr) return;
  const bool failed = pcap_dump_flush(dumper_) != 0 || std::ferror(pcap_dump_file(dumper_)) != 0;
  if (failed) note_io_error();
  pcap_dump_close(dumper_);
  pcap_close(pcap_);
  dumper_ = nullptr;
  pcap_ = nullptr;
  if (failed) throw std::runtime_error("pcap: I/O error writing " + path_.string());
}

// ---- UdpPcapWriter ----

UdpPcapWriter::UdpPcapWriter(const std::filesystem::path& file, std::int64_t monotonic_to_realtime_ns)
    : file_(std::make_unique<PcapFile>(file, kLinkTypeEthernet, monotonic_to_realtime_ns)),
      frame_(kUdpFrameOverhead + kMaxUdpPayload) {}

UdpPcapWriter::~UdpPcapWriter() = default;

void UdpPcapWriter::write(std::int64_t arrival_ns, const Endpoint& src, const Endpoint& dst,
                          std::span<const std::uint8_t> payload) {
  const auto ts = file_->record_time(arrival_ns);
  if (!ts || payload.size() > kMaxUdpPayload) {
    ++stats_.rejected;
    return;
  }
  const std::size_t size = build_udp_frame(src, dst, next_ip_id_, payload, frame_);
  if (!file_->write(*ts, std::span<const std::uint8_t>(frame_.data(), size))) {
    ++stats_.rejected;
    return;
  }
  ++next_ip_id_;
  ++stats_.records;
  stats_.payload_bytes += payload.size();
}

void UdpPcapWriter::flush() { file_->flush(); }
std::string UdpPcapWriter::io_error() const { return file_->io_error(); }
void UdpPcapWriter::close() { file_->close(); }

// ---- SerialCaptureWriter ----

SerialCaptureWriter::SerialCaptureWriter(const std::filesystem::path& file,
                                         std::int64_t monotonic_to_realtime_ns)
    : file_(std::make_unique<PcapFile>(file, kLinkTypeUser0, monotonic_to_realtime_ns)) {}

SerialCaptureWriter::~SerialCaptureWriter() = default;

void SerialCaptureWriter::write(std::int64_t arrival_ns, std::span<const std::uint8_t> bytes) {
  const auto ts = file_->record_time(arrival_ns);
  if (!ts) {
    ++stats_.rejected;
    return;
  }
  // Chunks longer than one record are split; every piece keeps the arrival time.
  for (std::size_t at = 0; at < bytes.size(); at += kMaxSerialChunk) {
    const auto piece = bytes.subspan(at, std::min(kMaxSerialChunk, bytes.size() - at));
    if (!file_->write(*ts, piece)) {
      ++stats_.rejected;
      return;
    }
    ++stats_.records;
  }
  stats_.payload_bytes += bytes.size();
}

void SerialCaptureWriter::flush() { file_->flush(); }
std::string SerialCaptureWriter::io_error() const { return file_->io_error(); }
void SerialCaptureWriter::close() { file_->close(); }

}  // namespace licd::recording
