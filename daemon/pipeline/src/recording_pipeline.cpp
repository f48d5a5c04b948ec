#include "licd/pipeline/recording_pipeline.hpp"

#include <algorithm>

#include "licd/core/cpu_timer.hpp"
#include "licd/vision/klt_tracker.hpp"

namespace licd::pipeline {

double thread_cpu_seconds() { return 1e-3 * licd::thread_cpu_ms(); }

RecordingPipeline::RecordingPipeline(estimator::EstimatorConfig config, const std::filesystem::path& path)
    : RecordingPipeline(std::move(config), recording::open_replay_source(path)) {}

RecordingPipeline::RecordingPipeline(estimator::EstimatorConfig config, std::unique_ptr<recording::ReplaySource> source)
    : config_(std::move(config)), source_(std::move(source)) {
  if (config_.camera.enabled) {
    const CameraIntrinsics intrinsics = source_camera_intrinsics(source_->contents());
    set_camera_intrinsics(config_, intrinsics);
    vision::set_vision_threads(1);  // one core, deterministic
    camera_ = std::make_unique<CameraFrontEnd>(intrinsics);
  }
  estimator_ = std::make_unique<estimator::Estimator>(config_);
  MeasurementSinks sinks;
  sinks.imu = [this](const ImuSample& s) {
    ++imu_samples_;
    const double t0 = thread_cpu_seconds();
    const estimator::FeedResult r = estimator_->feed_imu(s);
    if (!r.visual.empty()) times_.update.push_back(thread_cpu_seconds() - t0);
    (*sink_)(r);
  };
  if (config_.lidar.enabled) sinks.lidar = [this](LidarSweep& sweep) { on_sweep(sweep); };
  if (camera_) sinks.camera = [this](const CameraFrame& frame) { on_frame(frame); };
  decoder_ = std::make_unique<RecordingDecoder>(source_->contents(), std::move(sinks));
}

RecordingPipeline::~RecordingPipeline() = default;

void RecordingPipeline::run(const ResultSink& sink) {
  sink_ = &sink;
  while (auto ev = source_->next()) decoder_->push(*ev);
  decoder_->finish();
  sink_ = nullptr;
}

// A sweep that starts before the previous one has half finished (a duplicate, an older copy
// interleaved, a second sensor) is not fused, as in licd (docs/health.md).
void RecordingPipeline::on_sweep(LidarSweep& sweep) {
  double span = 0;
  for (const LidarPoint& p : sweep.points) span = std::max(span, static_cast<double>(p.time_offset_s));
  if (!sweep_order_.accept(sweep.stamp.seconds(), span)) return;
  (*sink_)(estimator_->feed_lidar(sweep));
}

void RecordingPipeline::on_frame(const CameraFrame& frame) {
  const double t0 = thread_cpu_seconds();
  const auto features = camera_->track(frame);
  const double t1 = thread_cpu_seconds();
  if (!features) return;
  if (tracking_sink_) tracking_sink_(features->t_cam, 1e3 * (t1 - t0));
  const estimator::FeedResult r = estimator_->feed_camera(*features);
  if (estimator_->initialized()) times_.track.push_back(t1 - t0);
  if (!r.visual.empty()) times_.update.push_back(thread_cpu_seconds() - t1);
  (*sink_)(r);
}

estimator::ConfigResult estimator_config_for_source(const std::string& yaml_text,
                                                    const recording::SourceContents& contents) {
  estimator::EstimatorConfig defaults;
  const recording::SourceCalibration& c = contents.calibration;
  if (c.imu_noise) defaults.imu = *c.imu_noise;
  if (c.camera_imu) {
    estimator::CalibrationConfig& cam = defaults.camera.calibration;
    cam.R_StoI = c.camera_imu->R_ItoC.transpose();
    cam.p_IinS = c.camera_imu->p_IinC;
    cam.dt_StoI = c.camera_imu->dt_CtoI;
  }
  return estimator::parse_estimator_config(yaml_text, defaults);
}

}  // namespace licd::pipeline
