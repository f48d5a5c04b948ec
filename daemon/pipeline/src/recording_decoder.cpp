#include "licd/pipeline/recording_decoder.hpp"

#include <stdexcept>

namespace licd::pipeline {

RecordingDecoder::RecordingDecoder(const recording::SourceContents& contents, MeasurementSinks sinks)
    : sinks_(std::move(sinks)) {
  const std::string what = contents.format == "licd-recording" ? "the recording" : contents.path.string();
  if (sinks_.imu && !contents.imu) throw std::runtime_error(what + " has no IMU stream");
  if (sinks_.camera && contents.cameras.empty()) throw std::runtime_error(what + " has no camera");
  if (sinks_.lidar) {
    if (!contents.lidar) throw std::runtime_error(what + " has no lidar");
    lidar_ = std::make_unique<LidarInput>(contents.lidar_data_port, contents.lidar_position_port, sinks_.lidar,
                                          sinks_.lidar_time);
  }
}

bool RecordingDecoder::push(recording::Event& ev) {
  switch (ev.kind) {
    case recording::Event::ImuSerial:
      if (sinks_.imu) imu_.push(ev.bytes, ev.arrival_ns, sinks_.imu);
      break;
    case recording::Event::LidarUdp:
      return lidar_ ? lidar_->push(ev) : true;
    case recording::Event::CameraImage:
      if (sinks_.camera) sinks_.camera(ev.frame);
      break;
    case recording::Event::ImuDecoded:  // stamped by the source (replay_source.hpp: Time)
      if (sinks_.imu) sinks_.imu(ev.imu);
      break;
    case recording::Event::LidarSweepDecoded:
      if (sinks_.lidar) sinks_.lidar(ev.sweep);
      break;
  }
  return true;
}

void RecordingDecoder::finish() {
  if (lidar_) lidar_->finish();
}

}  // namespace licd::pipeline
