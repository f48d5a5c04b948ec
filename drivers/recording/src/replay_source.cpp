#include "licd/drivers/recording/replay_source.hpp"

#include <stdexcept>

#include "euroc_source.hpp"
#include "licd/drivers/bag/bag_reader.hpp"
#include "licd/drivers/recording/bag_source.hpp"
#include "licd/drivers/recording/recording_reader.hpp"

namespace licd::recording {
namespace {

bool is_dir(const std::filesystem::path& p) {
  std::error_code ec;
  return std::filesystem::is_directory(p, ec);
}

bool is_file(const std::filesystem::path& p) {
  std::error_code ec;
  return std::filesystem::is_regular_file(p, ec);
}

// The mav0 folder of a EuRoC-layout dataset at `path` (the folder holding mav0/ or mav0/
// itself), if it is one.
std::optional<std::filesystem::path> euroc_root(const std::filesystem::path& path) {
  if (is_dir(path / "mav0") && is_dir(path / "mav0" / "imu0")) return path / "mav0";
  if (is_dir(path / "imu0") && is_file(path / "imu0" / "data.csv")) return path;
  return std::nullopt;
}

}  // namespace

std::string detect_replay_format(const std::filesystem::path& path) {
  if (is_file(path / kManifestFile) || (is_file(path) && path.filename() == kManifestFile)) return "licd-recording";
  if (euroc_root(path)) return "euroc";
  return bag::bag_format(path);  // "rosbag1", "mcap", "rosbag2" or ""
}

std::unique_ptr<ReplaySource> open_replay_source(const std::filesystem::path& path, const ReplaySourceOptions& options) {
  const std::string format = detect_replay_format(path);
  if (format == "licd-recording") return std::make_unique<RecordingReader>(is_file(path) ? path.parent_path() : path);
  if (format == "euroc") return std::make_unique<EurocSource>(*euroc_root(path));
  if (!format.empty()) return std::make_unique<BagSource>(path, topic_choice(options.topics));
  if (!is_dir(path) && !is_file(path)) throw std::runtime_error(path.string() + ": no such file or directory");
  throw std::runtime_error(path.string() +
                           ": not a replayable source: neither a licd recording (recording.yaml) nor a "
                           "EuRoC/ASL/TUM-VI dataset (mav0/imu0/data.csv) nor a ROS bag (.bag 2.0, .mcap, rosbag2 folder or .db3)");
}

}  // namespace licd::recording
