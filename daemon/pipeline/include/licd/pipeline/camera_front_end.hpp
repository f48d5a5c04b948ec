#pragma once
// One camera's visual front end: CameraFrame -> KLT tracker -> FeatureFrame (normalized,
// undistorted coordinates per track id), the estimator's camera input. The tracker keeps its
// own FeatureDatabase, trimmed to the last second.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "licd/core/camera_model.hpp"
#include "licd/core/estimator/config.hpp"
#include "licd/core/estimator/estimator.hpp"
#include "licd/core/feature_database.hpp"
#include "licd/core/measurements.hpp"
#include "licd/drivers/recording/replay_source.hpp"

namespace licd::vision {
class KltTracker;
}

namespace licd::pipeline {

class CameraFrontEnd {
 public:
  explicit CameraFrontEnd(const CameraIntrinsics& intrinsics);
  ~CameraFrontEnd();
  CameraFrontEnd(const CameraFrontEnd&) = delete;
  CameraFrontEnd& operator=(const CameraFrontEnd&) = delete;

  // nullopt when the tracker rejects the frame (counted in rejected()).
  std::optional<estimator::FeatureFrame> track(const CameraFrame& frame);
  std::uint64_t rejected() const { return rejected_; }

 private:
  std::unique_ptr<vision::KltTracker> tracker_;
  FeatureDatabase tracks_;
  std::uint64_t rejected_ = 0;
};

// The intrinsics of camera `name` in a Kalibr camchain; throws std::runtime_error without it.
CameraIntrinsics camera_intrinsics(const std::filesystem::path& camchain, const std::string& name);
// The first camera's intrinsics from a replay source's calibration (a recording's camchain,
// a dataset's sensor.yaml); throws std::runtime_error saying why the source has none.
CameraIntrinsics source_camera_intrinsics(const recording::SourceContents& contents);
// The estimator's pixel noise is set in pixels: it needs the focal length in pixels.
void set_camera_intrinsics(estimator::EstimatorConfig& config, const CameraIntrinsics& intrinsics);

}  // namespace licd::pipeline
