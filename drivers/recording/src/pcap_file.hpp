#pragma once
// Internal: a libpcap savefile opened for writing with nanosecond time stamps.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>

#include <pcap/pcap.h>

namespace licd::recording {

class PcapFile {
 public:
  PcapFile(const std::filesystem::path& path, int link_type, std::int64_t monotonic_to_realtime_ns);
  ~PcapFile();
  PcapFile(const PcapFile&) = delete;
  PcapFile& operator=(const PcapFile&) = delete;

  // Absolute pcap time of a monotonic arrival; nullopt when not representable in pcap.
  std::optional<timeval> record_time(std::int64_t arrival_ns) const;
  bool write(const timeval& ts, std::span<const std::uint8_t> record);  // false once closed
  void flush();
  void close();
  // The first I/O error ("lidar.pcap: No space left on device"), empty while none: checked after
  // every record, so a full disk is seen at the first failed write of the stdio buffer.
  const std::string& io_error() const { return io_error_; }

 private:
  void note_io_error();
  std::string io_error_;
  std::filesystem::path path_;
  std::int64_t monotonic_to_realtime_ns_;
  pcap_t* pcap_ = nullptr;
  pcap_dumper_t* dumper_ = nullptr;
};

}  // namespace licd::recording
