#include "euroc_source.hpp"

#include <stdexcept>

#include "licd/drivers/recording/euroc_dataset.hpp"

namespace licd::recording {

EurocSource::EurocSource(const std::filesystem::path& mav0) {
  contents_.format = "euroc";
  contents_.path = mav0;
  contents_.has_arrival_times = false;
  read_imu(mav0 / "imu0");
  open_camera(mav0 / "cam0");
  if (T_BS_cam_ && T_BS_imu_) contents_.calibration.camera_imu = camera_imu_extrinsics(*T_BS_cam_, *T_BS_imu_);
}

void EurocSource::note_error(const std::string& error) {
  ++stats_.unreadable_files;
  stats_.errors.push_back(error);
}

void EurocSource::read_imu(const std::filesystem::path& dir) {
  ImuCsvStats csv;
  imu_ = parse_euroc_imu_csv(read_text_file(dir / "data.csv"), csv);  // throws: no IMU, no replay
  stats_.malformed_records += csv.bad_rows;
  stats_.out_of_order += csv.out_of_order;
  if (csv.bad_rows > 0) {
    stats_.errors.push_back((dir / "data.csv").string() + ": " + std::to_string(csv.bad_rows) + " unusable rows skipped");
  }
  contents_.imu = !imu_.empty();
  try {
    const EurocImuSensor sensor = parse_euroc_imu_yaml(read_text_file(dir / "sensor.yaml"), (dir / "sensor.yaml").string());
    contents_.imu_rate_hz = sensor.rate_hz;
    contents_.calibration.imu_noise = sensor.noise;
    T_BS_imu_ = sensor.T_BS;
  } catch (const EurocError& e) {
    note_error(e.what());  // without it: the configuration's noise, an identity T_BS
    T_BS_imu_ = Eigen::Matrix4d::Identity();
  }
}

void EurocSource::open_camera(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return;  // an IMU-only dataset
  try {
    camera_ = std::make_unique<camera::EurocReader>(dir, 0);
  } catch (const std::exception& e) {
    note_error(e.what());
    return;
  }
  CameraStream stream;
  stream.name = "cam0";
  try {
    const auto file = dir / "sensor.yaml";
    const EurocCameraSensor sensor = parse_euroc_camera_yaml(read_text_file(file), file.string());
    stream.width = sensor.intrinsics.width;
    stream.height = sensor.intrinsics.height;
    camera_->set_expected_size({stream.width, stream.height});  // refused from the PNG header
    stream.rate_hz = sensor.rate_hz;
    contents_.calibration.camera = sensor.intrinsics;
    T_BS_cam_ = sensor.T_BS;
  } catch (const EurocError& e) {
    note_error(e.what());
    contents_.calibration.camera_error = e.what();
  }
  contents_.cameras.push_back(stream);
  camera_head_ = camera_->next();
}

// Stamp order; an IMU sample and an image with the same stamp: the sample first, so that the
// IMU has reached the image's time when the image is processed.
std::optional<Event> EurocSource::next() {
  const bool have_imu = next_imu_ < imu_.size();
  if (!have_imu && !camera_head_) return std::nullopt;
  Event event;
  if (have_imu && (!camera_head_ || imu_[next_imu_].stamp.sensor_ns <= camera_head_->stamp.sensor_ns)) {
    event.kind = Event::ImuDecoded;
    event.imu = imu_[next_imu_++];
    event.arrival_ns = event.imu.stamp.arrival_ns;
    ++stats_.imu_records;
    return event;
  }
  event.kind = Event::CameraImage;
  event.frame = std::move(*camera_head_);
  event.arrival_ns = event.frame.stamp.arrival_ns;
  camera_head_ = camera_->next();
  ++stats_.camera_frames;
  return event;
}

const ReaderStats& EurocSource::stats() const {
  if (camera_) stats_.camera = camera_->stats();
  return stats_;
}

}  // namespace licd::recording
