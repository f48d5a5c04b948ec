#pragma once
// Replays a licd recording directory: every stream merged in arrival order. The reader hands
// back raw bytes; the VLP-16 and Xsens decoders (and their clock translators) do the rest.
// One of the ReplaySource formats (replay_source.hpp).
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
#include "licd/drivers/recording/replay_source.hpp"

namespace licd::recording {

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

class RecordingReader final : public ReplaySource {
 public:
  // Throws ManifestError if recording.yaml is missing or malformed. Missing or unreadable
  // stream files are counted (stats().unreadable_files) and the other streams still replay.
  // Images declaring another size than the manifest's camera (width, height) are refused from
  // their header, before decoding (stats().camera.wrong_size_images).
  explicit RecordingReader(const std::filesystem::path& dir);
  ~RecordingReader() override;
  RecordingReader(const RecordingReader&) = delete;
  RecordingReader& operator=(const RecordingReader&) = delete;

  // The next event in arrival order (ties: lidar, imu, cameras), or nullopt at the end.
  std::optional<Event> next() override;

  const Manifest& manifest() const { return manifest_; }
  const ReaderStats& stats() const override;
  // Sensors from the manifest; calibration: the first camera's intrinsics from its camchain.
  const SourceContents& contents() const override { return contents_; }

 private:
  struct Source;
  void open_pcap(const std::string& file, Event::Kind kind);
  bool refill(Source& source);
  void describe_contents();

  std::filesystem::path dir_;
  Manifest manifest_;
  std::vector<std::unique_ptr<Source>> sources_;
  mutable ReaderStats stats_;
  SourceContents contents_;
};

}  // namespace licd::recording
