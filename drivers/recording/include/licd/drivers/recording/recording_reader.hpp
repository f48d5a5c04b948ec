#pragma once
// Replays a recording directory: every stream merged in arrival order. The reader hands back
// raw bytes; the VLP-16 and Xsens decoders (and their clock translators) do the rest.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "licd/core/measurements.hpp"
#include "licd/drivers/camera/euroc.hpp"
#include "licd/drivers/recording/endpoint.hpp"
#include "licd/drivers/recording/manifest.hpp"

namespace licd::recording {

struct Event {
  // LidarUdp, ImuSerial: raw bytes for the decoders. ImuDecoded, LidarSweepDecoded: sources
  // that carry decoded measurements (datasets, ROS bags), stamps already set.
  enum Kind : std::uint8_t { LidarUdp, ImuSerial, CameraImage, ImuDecoded, LidarSweepDecoded };
  Kind kind = LidarUdp;
  std::int64_t arrival_ns = 0;       // host CLOCK_MONOTONIC, as when recorded
  Endpoint src;                      // LidarUdp: datagram source
  Endpoint dst;                      // LidarUdp: datagram destination
  std::uint16_t dst_port = 0;        // LidarUdp: dst.port (2368 data, 8308 position)
  std::vector<std::uint8_t> bytes;   // LidarUdp: UDP payload; ImuSerial: the serial chunk
  CameraFrame frame;                 // CameraImage: stamps all equal the EuRoC timestamp
  ImuSample imu;                     // ImuDecoded
  LidarSweep sweep;                  // LidarSweepDecoded
};

struct ReaderStats {
  std::uint64_t lidar_records = 0;      // UDP datagrams delivered
  std::uint64_t imu_records = 0;        // serial chunks delivered
  std::uint64_t camera_frames = 0;      // images delivered
  std::uint64_t malformed_records = 0;  // not a valid Ethernet/IPv4/UDP frame: bad lengths,
                                        // bad IPv4 header checksum, fragments
  std::uint64_t skipped_records = 0;    // valid frames of other protocols (ARP, TCP, IPv6)
  std::uint64_t ip_length_mismatch = 0; // IPv4 total length beyond the frame, UDP intact:
                                        // delivered (VLP-16 position packets do this)
  std::uint64_t truncated_files = 0;    // a pcap ended inside a record or has a corrupt record
                                        // header: what preceded it was delivered
  std::uint64_t unreadable_files = 0;   // missing, not a pcap, or of an unexpected link type
  std::uint64_t out_of_order = 0;       // records whose time went back within their stream
  camera::EurocReaderStats camera;      // summed over the cameras
  std::vector<std::string> errors;      // one readable line per file problem
};

class PcapStream;  // libpcap reader, hidden

// One UDP datagram parsed out of a captured frame.
struct UdpDatagram {
  Endpoint src;
  Endpoint dst;
  std::span<const std::uint8_t> payload;
  // The IPv4 total length claimed more bytes than the frame has, but the UDP datagram fits.
  // Real VLP-16 position packets carry the data packets' total length (1234).
  bool ip_length_mismatch = false;
};
enum class FrameVerdict { Udp, OtherProtocol, Malformed };
// Parses an Ethernet II (optionally 802.1Q-tagged), Linux cooked (SLL) or raw IPv4 frame.
// Exposed for tests and for the pcap readers of other tools.
FrameVerdict parse_udp_frame(int link_type, std::span<const std::uint8_t> frame, UdpDatagram& out);

class RecordingReader {
 public:
  // Throws ManifestError if recording.yaml is missing or malformed. Missing or unreadable
  // stream files are counted (stats().unreadable_files) and the other streams still replay.
  explicit RecordingReader(const std::filesystem::path& dir);
  ~RecordingReader();
  RecordingReader(const RecordingReader&) = delete;
  RecordingReader& operator=(const RecordingReader&) = delete;

  // The next event in arrival order (ties: lidar, imu, cameras), or nullopt at the end.
  std::optional<Event> next();

  const Manifest& manifest() const { return manifest_; }
  const ReaderStats& stats() const;

 private:
  struct Source;
  void open_pcap(const std::string& file, Event::Kind kind);
  bool refill(Source& source);

  std::filesystem::path dir_;
  Manifest manifest_;
  std::vector<std::unique_ptr<Source>> sources_;
  mutable ReaderStats stats_;
};

}  // namespace licd::recording
