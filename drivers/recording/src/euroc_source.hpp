#pragma once
// A EuRoC / ASL / TUM-VI dataset folder (mav0/) as a ReplaySource: imu0 samples and cam0
// images merged in stamp order, the sensors' calibration from their sensor.yaml.
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "licd/drivers/camera/euroc.hpp"
#include "licd/drivers/recording/replay_source.hpp"

namespace licd::recording {

class EurocSource final : public ReplaySource {
 public:
  // mav0: the folder holding imu0/ (and cam0/). Throws std::runtime_error without imu0/data.csv.
  explicit EurocSource(const std::filesystem::path& mav0);
  std::optional<Event> next() override;
  const ReaderStats& stats() const override;
  const SourceContents& contents() const override { return contents_; }

 private:
  void read_imu(const std::filesystem::path& dir);
  void open_camera(const std::filesystem::path& dir);
  void note_error(const std::string& error);

  SourceContents contents_;
  std::vector<ImuSample> imu_;
  std::size_t next_imu_ = 0;
  std::unique_ptr<camera::EurocReader> camera_;
  std::optional<CameraFrame> camera_head_;  // the next decodable image
  std::optional<Eigen::Matrix4d> T_BS_imu_, T_BS_cam_;
  mutable ReaderStats stats_;
};

}  // namespace licd::recording
