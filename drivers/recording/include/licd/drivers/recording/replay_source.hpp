#pragma once
// What lic-replay and licd --replay read: any source of recorded sensor data, in arrival
// order, behind one interface. open_replay_source() detects the format from the path:
//   - a licd recording directory (recording.yaml; docs/recording-format.md): raw bytes with
//     their arrival times, decoded downstream exactly as live;
//   - a EuRoC / ASL / TUM-VI dataset: the folder holding mav0/, or mav0/ itself (imu0/ and
//     cam0/; cam1 is ignored): decoded samples stamped with the dataset's sensor times.
// Nothing above a ReplaySource knows where its data came from.
//
// Time. A source without arrival times (datasets, bags) stamps every measurement with the
// header stamp it carries: sensor_ns = arrival_ns = host_ns = that stamp, and events come in
// stamp order. A dataset's sensors share one clock (EuRoC and TUM-VI stamp everything on
// the sensor unit's clock), so that clock is the estimator's time base; the camera-IMU
// offset the dataset leaves is the estimator's online dt_CtoI. See docs/time-model.md.
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "licd/core/camera_model.hpp"
#include "licd/core/estimator/imu_model.hpp"
#include "licd/drivers/camera/euroc.hpp"
#include "licd/drivers/camera/kalibr.hpp"
#include "licd/drivers/recording/endpoint.hpp"
#include "licd/drivers/recording/manifest.hpp"

namespace licd::recording {

struct Event {
  // LidarUdp, ImuSerial: raw bytes, decoded downstream (licd recordings, VLP-16 packets in
  // bags). ImuDecoded, LidarSweepDecoded: sources that carry measurements, not bytes.
  enum Kind : std::uint8_t { LidarUdp, ImuSerial, CameraImage, ImuDecoded, LidarSweepDecoded };
  Kind kind = LidarUdp;
  std::int64_t arrival_ns = 0;       // host CLOCK_MONOTONIC as when recorded; the header
                                     // stamp for sources without arrival times
  Endpoint src;                      // LidarUdp: datagram source
  Endpoint dst;                      // LidarUdp: datagram destination
  std::uint16_t dst_port = 0;        // LidarUdp: dst.port (2368 data, 8308 position)
  std::vector<std::uint8_t> bytes;   // LidarUdp: UDP payload; ImuSerial: the serial chunk
  CameraFrame frame;                 // CameraImage: stamps all equal the image's timestamp
  ImuSample imu;                     // ImuDecoded: stamps all equal the sample's timestamp
  LidarSweep sweep;                  // LidarSweepDecoded: stamps all equal the sweep's
};

struct ReaderStats {
  std::uint64_t lidar_records = 0;      // UDP datagrams (or decoded sweeps) delivered
  std::uint64_t imu_records = 0;        // serial chunks (or decoded samples) delivered
  std::uint64_t camera_frames = 0;      // images delivered
  std::uint64_t malformed_records = 0;  // not a valid Ethernet/IPv4/UDP frame: bad lengths,
                                        // bad IPv4 header checksum, fragments; unusable rows
                                        // of a dataset's CSV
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

// What a replay skipped and where, one line per file problem and per kind of skipped record
// ("imu.pcap: truncated dump file; ... after record 812 (byte 1012344 of 1015000): the
// remaining 2656 bytes skipped", "3 malformed records skipped (...)"); empty when clean.
std::vector<std::string> damage_summary(const ReaderStats& stats);

// Calibration and sensor specifications a source carries. The configuration overrides them
// (pipeline: the source's values are the defaults the configuration file is parsed onto).
struct SourceCalibration {
  std::optional<CameraIntrinsics> camera;            // the first camera's
  std::string camera_error;                          // why `camera` is absent, when it is
  std::optional<camera::CameraImuExtrinsics> camera_imu;  // the first camera to the IMU
  std::optional<estimator::ImuNoise> imu_noise;      // the IMU's specified noise densities
};

// What a source holds.
struct SourceContents {
  std::string format;              // "licd-recording", "euroc", "rosbag1", "mcap", "rosbag2"
  std::filesystem::path path;      // as opened (for EuRoC: the mav0 folder)
  bool imu = false;
  double imu_rate_hz = 0.0;        // 0 when unknown
  bool lidar = false;
  std::uint16_t lidar_data_port = 2368;     // LidarUdp events: the VLP-16 ports
  std::uint16_t lidar_position_port = 8308;
  std::vector<CameraStream> cameras;        // name, resolution, rate
  bool has_arrival_times = true;   // false: every stamp is the sensor's header stamp
  SourceCalibration calibration;
  std::optional<Manifest> manifest;  // licd recordings only
};

class ReplaySource {
 public:
  virtual ~ReplaySource() = default;
  // The next event in arrival order (stamp order without arrival times), nullopt at the end.
  virtual std::optional<Event> next() = 0;
  virtual const ReaderStats& stats() const = 0;
  virtual const SourceContents& contents() const = 0;
};

struct ReplaySourceOptions {
  // Bags: kind ("imu", "camera", "lidar") -> topic. Datasets and recordings ignore it.
  std::map<std::string, std::string> topics;
};

// The source at `path`, its format detected from what the path holds. Throws
// std::runtime_error (ManifestError for a malformed recording.yaml) naming the path when it
// is no known format or cannot be opened; damage inside the source is counted in stats().
std::unique_ptr<ReplaySource> open_replay_source(const std::filesystem::path& path,
                                                 const ReplaySourceOptions& options = {});

// "licd-recording", "euroc" or "" (unknown), from the path alone.
std::string detect_replay_format(const std::filesystem::path& path);

}  // namespace licd::recording
