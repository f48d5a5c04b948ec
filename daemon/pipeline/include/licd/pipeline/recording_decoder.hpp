#pragma once
// Recording events (arrival order) -> the measurements the estimator takes: Xsens bytes ->
// ImuSample, VLP-16 datagrams -> LidarSweep, EuRoC images -> CameraFrame, each handed to its
// sink at once, in the recording's order. A stream without a sink is skipped. Shared by
// lic-replay (sinks feed the estimator directly) and licd --replay (sinks push into the
// daemon's queues).
#include <cstdint>
#include <functional>
#include <memory>

#include "licd/core/measurements.hpp"
#include "licd/drivers/recording/manifest.hpp"
#include "licd/drivers/recording/recording_reader.hpp"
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
  // Throws std::runtime_error when a sink is given for a stream the recording lacks.
  RecordingDecoder(const recording::Manifest& manifest, MeasurementSinks sinks);
  // False when a LiDAR datagram did not advance its stream (LidarInput::push); true otherwise.
  bool push(const recording::Event& ev);
  void finish();  // end of the recording: the sweep in progress
  const LidarInput* lidar() const { return lidar_.get(); }

 private:
  MeasurementSinks sinks_;
  ImuInput imu_;
  std::unique_ptr<LidarInput> lidar_;
};

}  // namespace licd::pipeline
