#include "licd/sim/real_imu.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "licd/drivers/recording/euroc_dataset.hpp"

namespace licd::sim {

RealImu load_real_imu(const std::filesystem::path& csv, std::vector<tools::StampedPose>& poses, double max_duration_s) {
  recording::ImuCsvStats stats;
  const std::vector<ImuSample> all = recording::parse_euroc_imu_csv(recording::read_text_file(csv), stats);
  if (all.size() < 2) throw std::runtime_error(csv.string() + ": fewer than two IMU samples");
  const double imu_begin = nanoseconds_to_seconds(all.front().stamp.sensor_ns);
  const double imu_end = nanoseconds_to_seconds(all.back().stamp.sensor_ns);
  std::erase_if(poses, [&](const tools::StampedPose& p) { return p.t < imu_begin || p.t > imu_end; });
  if (poses.size() < 2 || poses.back().t - poses.front().t < 1.0) {
    throw std::runtime_error(csv.string() + ": the IMU stream and the trajectory overlap by less than 1 s "
                             "(are they of the same sequence, both in seconds or EuRoC nanoseconds?)");
  }
  RealImu out;
  out.file = csv.filename().string();
  out.rows_rejected = stats.bad_rows;
  out.t0_s = poses.front().t;
  out.duration_s = poses.back().t - poses.front().t;
  if (max_duration_s > 0.0) out.duration_s = std::min(out.duration_s, max_duration_s);
  // tau from integer nanoseconds: dataset times near 1.4e9 s keep only ~0.2 us in a double.
  const std::int64_t t0_ns = std::llround(out.t0_s * 1e9);
  for (const ImuSample& s : all) {
    const double tau = nanoseconds_to_seconds(s.stamp.sensor_ns - t0_ns);
    if (tau < 0.0 || tau > out.duration_s) continue;
    out.samples.push_back({tau, s.w_m, s.a_m});
  }
  std::vector<double> dt;
  for (std::size_t k = 1; k < out.samples.size(); ++k) dt.push_back(out.samples[k].tau_s - out.samples[k - 1].tau_s);
  if (dt.empty()) throw std::runtime_error(csv.string() + ": no IMU sample in the covered span");
  std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
  out.rate_hz = 1.0 / dt[dt.size() / 2];
  return out;
}

ImuNoise load_imu_noise(const std::filesystem::path& file) {
  const recording::EurocImuSensor sensor = recording::parse_euroc_imu_yaml(recording::read_text_file(file), file.string());
  if (!sensor.noise) throw std::runtime_error(file.string() + ": no IMU noise densities (gyroscope_noise_density, ...)");
  ImuNoise noise;
  noise.gyro_white = sensor.noise->gyro_noise_density;
  noise.gyro_walk = sensor.noise->gyro_random_walk;
  noise.accel_white = sensor.noise->accel_noise_density;
  noise.accel_walk = sensor.noise->accel_random_walk;
  return noise;
}

}  // namespace licd::sim
