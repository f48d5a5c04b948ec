#include "licd/pipeline/recording_decoder.hpp"

#include <stdexcept>

namespace licd::pipeline {

RecordingDecoder::RecordingDecoder(const recording::Manifest& manifest, MeasurementSinks sinks)
    : sinks_(std::move(sinks)) {
  if (sinks_.imu && !manifest.imu) throw std::runtime_error("the recording has no IMU stream");
  if (sinks_.camera && manifest.cameras.empty()) throw std::runtime_error("the recording has no camera");
  if (sinks_.lidar) {
    if (!manifest.lidar) throw std::runtime_error("the recording has no lidar");
    lidar_ = std::make_unique<LidarInput>(manifest.lidar->data_port, manifest.lidar->position_port, sinks_.lidar);
  }
}

void RecordingDecoder::push(const recording::Event& ev) {
  switch (ev.kind) {
    case recording::Event::ImuSerial:
      if (sinks_.imu) imu_.push(ev.bytes, ev.arrival_ns, sinks_.imu);
      break;
    case recording::Event::LidarUdp:
      if (lidar_) lidar_->push(ev);
      break;
    case recording::Event::CameraImage:
      if (sinks_.camera) sinks_.camera(ev.frame);
      break;
    case recording::Event::ImuDecoded:
      if (sinks_.imu) sinks_.imu(ev.imu);
      break;
    case recording::Event::LidarSweepDecoded:
      if (sinks_.lidar) {
        LidarSweep sweep = ev.sweep;
        sinks_.lidar(sweep);
      }
      break;
  }
}

void RecordingDecoder::finish() {
  if (lidar_) lidar_->finish();
}

}  // namespace licd::pipeline
