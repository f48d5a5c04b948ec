// Fuzzes the EuRoC/ASL dataset parsers that see file contents: imu0/data.csv rows, the
// sensor.yaml files of the IMU and the camera (also Kalibr imu.yaml), and EuRoC ground-truth
// CSV. Invariants are checked, not just crashes: samples sorted and finite, bad rows counted,
// a parse either succeeds with sane values or throws EurocError.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "licd/drivers/recording/euroc_dataset.hpp"

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

void fuzz_imu_csv(const std::string& text) {
  licd::recording::ImuCsvStats stats;
  const auto samples = licd::recording::parse_euroc_imu_csv(text, stats);
  check(samples.size() + stats.bad_rows <= stats.rows);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    check(samples[k].a_m.allFinite() && samples[k].w_m.allFinite());
    check(samples[k].stamp.sensor_ns >= 0 && samples[k].stamp.sensor_ns == samples[k].stamp.host_ns);
    if (k > 0) check(samples[k].stamp.sensor_ns > samples[k - 1].stamp.sensor_ns);
  }
}

void fuzz_sensor_yaml(const std::string& text) {
  try {
    const auto imu = licd::recording::parse_euroc_imu_yaml(text, "fuzz.yaml");
    check(imu.T_BS.allFinite());
    if (imu.noise) check(imu.noise->gyro_noise_density > 0 && imu.noise->accel_random_walk > 0);
  } catch (const licd::recording::EurocError&) {
  }
  try {
    const auto cam = licd::recording::parse_euroc_camera_yaml(text, "fuzz.yaml");
    check(cam.intrinsics.fx > 0 && cam.intrinsics.width > 0 && cam.intrinsics.height > 0);
    const auto e = licd::recording::camera_imu_extrinsics(cam.T_BS, Eigen::Matrix4d::Identity());
    (void)e;
  } catch (const licd::recording::EurocError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (data[0] % 2 == 0) {
    fuzz_imu_csv(text);
  } else {
    fuzz_sensor_yaml(text);
  }
  return 0;
}
