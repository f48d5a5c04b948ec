#pragma once
// EuRoC / ASL dataset files (Burri et al., IJRR 2016; TUM-VI uses the same layout):
//   mav0/imu0/data.csv    "#timestamp [ns],w_RS_S_x,w_RS_S_y,w_RS_S_z,a_RS_S_x,a_RS_S_y,a_RS_S_z"
//                         (rad/s, m/s^2, in the IMU frame)
//   mav0/imu0/sensor.yaml T_BS, rate_hz, gyroscope/accelerometer noise density and random walk
//   mav0/cam0/sensor.yaml T_BS, rate_hz, resolution, intrinsics [fu fv cu cv],
//                         distortion_model (radial-tangential | equidistant), distortion_coefficients
// T_BS maps sensor coordinates into the body frame: p_inB = T_BS p_inS. The files start with
// OpenCV's "%YAML:1.0" line, which is not YAML 1.2: it is skipped. A Kalibr imu.yaml (same
// noise keys, update_rate; optionally under imu0:) is read by the same IMU parser.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "licd/core/camera_model.hpp"
#include "licd/core/estimator/imu_model.hpp"
#include "licd/core/measurements.hpp"
#include "licd/drivers/camera/kalibr.hpp"

namespace licd::recording {

// A malformed sensor.yaml. what() names the file and the key.
class EurocError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct EurocImuSensor {
  Eigen::Matrix4d T_BS = Eigen::Matrix4d::Identity();
  double rate_hz = 0.0;                      // 0 when the file does not say
  std::optional<estimator::ImuNoise> noise;  // all four densities, or none
};

struct EurocCameraSensor {
  Eigen::Matrix4d T_BS = Eigen::Matrix4d::Identity();
  double rate_hz = 0.0;
  CameraIntrinsics intrinsics;
};

EurocImuSensor parse_euroc_imu_yaml(const std::string& text, const std::string& origin = "imu0/sensor.yaml");
EurocCameraSensor parse_euroc_camera_yaml(const std::string& text, const std::string& origin = "cam0/sensor.yaml");
// Reads a file and parses it; throws EurocError when it cannot be read.
std::string read_text_file(const std::filesystem::path& file);

// The camera's pose relative to the IMU from the two T_BS (the same body frame):
// T_ItoC = T_BS_cam^-1 T_BS_imu. Rotation orthonormalized.
camera::CameraImuExtrinsics camera_imu_extrinsics(const Eigen::Matrix4d& T_BS_cam, const Eigen::Matrix4d& T_BS_imu);

struct ImuCsvStats {
  std::uint64_t rows = 0;          // data rows (comments and blanks excluded)
  std::uint64_t bad_rows = 0;      // fewer than 7 numbers, a negative stamp, a non-finite value
  std::uint64_t out_of_order = 0;  // stamp not increasing: sorted, duplicates dropped
};

// imu0/data.csv text -> samples sorted by stamp, every stamp (sensor, arrival, host) the
// row's timestamp. Extra columns are ignored.
std::vector<ImuSample> parse_euroc_imu_csv(const std::string& text, ImuCsvStats& stats);

}  // namespace licd::recording
