#pragma once
// Replay-source events (arrival order) -> the measurements the estimator takes: Xsens bytes ->
// ImuSample, VLP-16 datagrams -> LidarSweep, images -> CameraFrame; decoded samples and sweeps
// (datasets, bags) pass through. Each is handed to its sink at once, in the source's order. A
// stream without a sink is skipped. Shared by lic-replay (sinks feed the estimator directly)
// and licd --replay (sinks push into the daemon's queues).
#include <cstdint>
#include <functional>
#include <memory>

#include "licd/core/measurements.hpp"
#include "licd/drivers/recording/replay_source.hpp"
#include "licd/pipeline/imu_input.hpp"
#include "licd/pipeline/lidar_input.hpp"

namespace licd::pipeline {

struct MeasurementSinks {
  std::function<void(const ImuSample&)> imu;
  std::function<void(LidarSweep&)> lidar;
  std::function<void(const CameraFrame&)> camera;
  LidarTimeMonitor* lidar_time = nullptr;  // optional: hears of LiDAR time running backwards
};

class RecordingDecoder {
 public:
  // Throws std::runtime_error when a sink is given for a stream the source lacks.
  RecordingDecoder(const recording::SourceContents& contents, MeasurementSinks sinks);
  // Decoded sweeps are moved to the sink. False when a LiDAR datagram did not advance its
  // stream (LidarInput::push: older than the newest, a clock step back); true otherwise.
  bool push(recording::Event& ev);
  void finish();  // end of the recording: the sweep in progress
  const LidarInput* lidar() const { return lidar_.get(); }

 private:
  MeasurementSinks sinks_;
  ImuInput imu_;
  std::unique_ptr<LidarInput> lidar_;
};

}  // namespace licd::pipeline
