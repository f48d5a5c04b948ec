#pragma once
// The single-threaded, deterministic measurement pipeline of lic-replay: a replay source (a
// recording, a dataset; recording::open_replay_source) -> RecordingDecoder -> (camera) CameraFrontEnd -> Estimator::feed_imu / feed_lidar /
// feed_camera, in the recording's arrival order. Every FeedResult goes to the caller's sink.
// licd runs the same stages on threads (daemon/app/pipeline.hpp): same decoders, same front
// end, same feeding order in --fast replay.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <vector>

#include "licd/core/estimator/config.hpp"
#include "licd/core/estimator/estimator.hpp"
#include "licd/daemon/health.hpp"
#include "licd/drivers/recording/replay_source.hpp"
#include "licd/pipeline/camera_front_end.hpp"
#include "licd/pipeline/recording_decoder.hpp"

namespace licd::pipeline {

// Thread CPU times (s) of the camera path: tracking per frame (once initialized), and the
// duration of each feed call that returned a visual update.
struct StageTimes {
  std::vector<double> track, update;
};
double thread_cpu_seconds();

class RecordingPipeline {
 public:
  using ResultSink = std::function<void(const estimator::FeedResult&)>;
  using TrackingSink = std::function<void(double t_cam, double tracking_ms)>;  // per tracked frame
  // config.camera / config.lidar enabled: those streams are used (the source must have
  // them; throws std::runtime_error otherwise). Sets the camera's focal length from the
  // source's calibration. Build `config` with estimator_config_for_source() so that the
  // source's calibration is used where the configuration is silent.
  RecordingPipeline(estimator::EstimatorConfig config, std::unique_ptr<recording::ReplaySource> source);
  RecordingPipeline(estimator::EstimatorConfig config, const std::filesystem::path& path);
  ~RecordingPipeline();

  void run(const ResultSink& sink);  // the whole recording
  // Called with the KLT front end's thread CPU time of every tracked frame, before it is fed.
  void set_tracking_sink(TrackingSink sink) { tracking_sink_ = std::move(sink); }

  const estimator::Estimator& estimator() const { return *estimator_; }
  const estimator::EstimatorConfig& config() const { return config_; }
  const StageTimes& times() const { return times_; }
  std::uint64_t frames_rejected() const { return camera_ ? camera_->rejected() : 0; }
  const LidarInput* lidar() const { return decoder_->lidar(); }
  // Sweeps not fused: they overlapped the previous one (SweepOrderMonitor, docs/health.md).
  std::uint64_t sweeps_rejected_order() const { return sweep_order_.rejected(); }
  const recording::ReplaySource& source() const { return *source_; }
  const recording::ReaderStats& reader_stats() const { return source_->stats(); }
  std::uint64_t imu_samples() const { return imu_samples_; }

 private:
  void on_frame(const CameraFrame& frame);
  void on_sweep(LidarSweep& sweep);

  estimator::EstimatorConfig config_;
  std::unique_ptr<recording::ReplaySource> source_;
  std::unique_ptr<estimator::Estimator> estimator_;
  std::unique_ptr<CameraFrontEnd> camera_;
  std::unique_ptr<RecordingDecoder> decoder_;
  const ResultSink* sink_ = nullptr;  // valid during run()
  TrackingSink tracking_sink_;
  StageTimes times_;
  std::uint64_t imu_samples_ = 0;
  daemon::SweepOrderMonitor sweep_order_;
};

// The source's calibration (camera-IMU extrinsics, IMU noise densities) as the defaults that
// the configuration text is parsed onto: keys the text sets override it. A source without
// calibration (licd recordings: only intrinsics) gives parse_estimator_config(text).
estimator::ConfigResult estimator_config_for_source(const std::string& yaml_text,
                                                    const recording::SourceContents& contents);

}  // namespace licd::pipeline
