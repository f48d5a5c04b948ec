#include "licd/pipeline/camera_front_end.hpp"

#include <stdexcept>

#include "licd/drivers/camera/kalibr.hpp"
#include "licd/vision/klt_tracker.hpp"

namespace licd::pipeline {

namespace {
constexpr double kTrackerHistoryS = 1.0;  // the tracker's copy of the tracks
}  // namespace

CameraFrontEnd::CameraFrontEnd(const CameraIntrinsics& intrinsics)
    : tracker_(std::make_unique<vision::KltTracker>(CameraModel(intrinsics))) {}

CameraFrontEnd::~CameraFrontEnd() = default;

std::optional<estimator::FeatureFrame> CameraFrontEnd::track(const CameraFrame& frame) {
  const vision::FrameResult result = tracker_->track(frame, tracks_);
  if (!result.ok()) {
    ++rejected_;
    return std::nullopt;
  }
  estimator::FeatureFrame out;
  out.t_cam = frame.stamp.seconds();
  out.camera_id = frame.camera_id;
  out.features.reserve(result.features.size());
  for (const auto& f : result.features) out.features.emplace_back(f.id, f.uv_norm);
  tracks_.remove_measurements_older_than(out.t_cam - kTrackerHistoryS);
  return out;
}

CameraIntrinsics camera_intrinsics(const std::filesystem::path& camchain, const std::string& name) {
  for (const auto& cam : camera::load_kalibr_camchain(camchain)) {
    if (cam.name == name) return cam.intrinsics;
  }
  throw std::runtime_error(camchain.string() + ": no camera '" + name + "'");
}

CameraIntrinsics source_camera_intrinsics(const recording::SourceContents& contents) {
  if (contents.calibration.camera) return *contents.calibration.camera;
  throw std::runtime_error(contents.calibration.camera_error.empty() ? "the source has no camera calibration"
                                                                     : contents.calibration.camera_error);
}

void set_camera_intrinsics(estimator::EstimatorConfig& config, const CameraIntrinsics& intrinsics) {
  config.camera.focal_length_px = 0.5 * (intrinsics.fx + intrinsics.fy);
}

}  // namespace licd::pipeline
