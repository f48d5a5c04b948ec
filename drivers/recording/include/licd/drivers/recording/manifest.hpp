#pragma once
// recording.yaml: what a recording directory holds (docs/recording-format.md).
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace licd::recording {

inline constexpr int kFormatVersion = 1;
inline constexpr const char* kManifestFile = "recording.yaml";

struct LidarStream {
  std::string model = "vlp16";      // vlp16 | puck-hires
  std::string file = "lidar.pcap";  // relative to the recording directory
  std::uint16_t data_port = 2368;
  std::uint16_t position_port = 8308;
};

struct ImuStream {
  std::string model = "xsens-mti";
  std::string file = "imu.pcap";
  double rate_hz = 400.0;
  std::uint32_t baud = 921600;
};

struct CameraStream {
  std::string name = "cam0";  // also the EuRoC directory name
  int width = 0;
  int height = 0;
  double rate_hz = 0.0;
  std::string calibration;    // optional Kalibr camchain file, relative; empty if none
};

struct Manifest {
  int format_version = kFormatVersion;
  std::string source = "live";               // live | simulation | converted | ...
  std::int64_t start_monotonic_ns = 0;       // host CLOCK_MONOTONIC at the start
  std::int64_t monotonic_to_realtime_ns = 0; // pcap record time = arrival_ns + this
  std::optional<LidarStream> lidar;
  std::optional<ImuStream> imu;
  std::vector<CameraStream> cameras;
  std::map<std::string, std::uint64_t> dropped;  // counters of anything lost while recording
  // Written by the Recorder: what the files hold (records flushed to disk), rewritten every few
  // seconds while recording, so that a killed recording still says what it holds.
  std::map<std::string, std::uint64_t> recorded;
  // false while recording (or when the recorder was killed: the counters are then those of its
  // last rewrite), true once closed; absent (nullopt) in recordings not made by the Recorder.
  std::optional<bool> closed;
  std::string error;  // why recording stopped early ("imu.pcap: No space left on device"), or ""
  YAML::Node configuration;                  // the configuration used, verbatim (may be null)
  // Free-form top-level keys (e.g. "simulation": seed, trajectory, noise). Written at the top
  // level of recording.yaml; on reading, every key the manifest does not know lands here.
  std::map<std::string, YAML::Node> extra;
};

// A malformed manifest. what() names the file and the offending key.
class ManifestError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// `path` is the recording directory (recording.yaml inside it) or the manifest file itself.
void write_manifest(const std::filesystem::path& path, const Manifest& manifest);
Manifest read_manifest(const std::filesystem::path& path);

// The same as text, for tests and tools.
std::string manifest_to_yaml(const Manifest& manifest);
Manifest manifest_from_yaml(const std::string& text, const std::string& origin = "recording.yaml");

}  // namespace licd::recording
