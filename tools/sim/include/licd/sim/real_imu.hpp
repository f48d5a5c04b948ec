#pragma once
// Real IMU errors in the simulator (lic-sim --imu-csv): the IMU stream of a dataset (EuRoC
// imu0/data.csv layout) replaces the synthesized one, while camera and LiDAR are rendered
// from that dataset's ground truth. The samples keep their real spacing; their dataset time t
// maps onto the simulation's clock as tau = t - t0, t0 the start of the span that both the
// IMU file and the ground truth cover.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "licd/sim/imu_synth.hpp"
#include "licd/tools/trajectory_io.hpp"

namespace licd::sim {

struct RealImuSample {
  double tau_s = 0.0;  // simulation time
  Eigen::Vector3d w_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_m = Eigen::Vector3d::Zero();
};

struct RealImu {
  std::string file;                   // for the manifest
  std::vector<RealImuSample> samples; // tau in [0, duration]
  double t0_s = 0.0;                  // dataset time at tau = 0
  double duration_s = 0.0;            // the span both cover (or less, --duration)
  double rate_hz = 0.0;               // median sample rate
  std::uint64_t rows_rejected = 0;    // unusable CSV rows (counted, skipped)
};

// Loads `csv` and cuts both it and `poses` (dataset time) to the span both cover, at most
// max_duration_s long (<= 0: all of it); `poses` then starts at t0. Throws
// std::runtime_error when they overlap by less than a second.
RealImu load_real_imu(const std::filesystem::path& csv, std::vector<tools::StampedPose>& poses, double max_duration_s);

// IMU noise densities from an EuRoC sensor.yaml or a Kalibr imu.yaml (--imu-noise FILE).
ImuNoise load_imu_noise(const std::filesystem::path& file);

}  // namespace licd::sim
