#pragma once
// Everything one simulation run is made of: options, motion, world, rig, time base.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "licd/sim/calibration.hpp"
#include "licd/sim/camera_render.hpp"
#include "licd/sim/faults.hpp"
#include "licd/sim/imu_synth.hpp"
#include "licd/sim/lidar_synth.hpp"
#include "licd/sim/motion.hpp"
#include "licd/sim/real_imu.hpp"
#include "licd/sim/world.hpp"

namespace licd::sim {

struct SimConfig {
  std::optional<std::filesystem::path> trajectory;  // TUM or EuRoC CSV; none: the built-in path
  // Real IMU samples (EuRoC imu0/data.csv of the trajectory's sequence) instead of synthesized
  // ones: no standstill or easing is added, the IMU rate is the file's (real_imu.hpp).
  std::optional<std::filesystem::path> imu_csv;
  std::string world = "room";                       // room | corridor | FILE.yaml
  std::uint64_t seed = 1;
  double duration_s = 0.0;      // whole recording incl. standstill; <= 0: file length (path: 60 s)
  double standstill_s = 2.0;
  bool yaw_only = false;
  double imu_rate_hz = 200.0;
  double camera_rate_hz = 10.0;
  bool camera = true;
  bool camera_pgm = false;      // cam0/data/*.pgm instead of *.png (same pixels, cheaper to decode)
  bool lidar = true;
  bool perturb_calib = false;
  double time_offset_s = 0.01;  // dt_CtoI and dt_LtoI
  ImuNoise imu_noise;
  LidarOptions lidar_options;   // rpm, noise, range, model
  RenderOptions render;
  double pixel_noise_px = 1.0;  // feature measurement noise the estimator should assume
  std::uint32_t imu_baud = 921600;
  bool imu_sdi = false;         // also send DeltaQ / DeltaV (strapdown integration) items
  WorldOptions world_options;
  std::vector<Fault> faults;    // --fault KIND@START+DURATION (faults.hpp)
};

// Time bases, all in nanoseconds. The ground-truth time base is the host CLOCK_MONOTONIC
// onto which a minimum-delay clock translator (docs/time-model.md) maps the IMU. The minimum
// transport delays are folded into the sensor clock origins, so that the translated time of
// every stream differs from ground truth by exactly the stated time offsets:
//   ground truth / IMU   t = start + tau
//   camera stamp         t - dt_CtoI
//   LiDAR packet stamp   translated to t - dt_LtoI (first firing of the packet)
struct TimeBase {
  std::int64_t host_start_ns = 1'000'000'000'000;  // CLOCK_MONOTONIC at tau = 0 (1000 s)
  std::int64_t monotonic_to_realtime_ns = 1'748'779'200'000'000'000 - 1'000'000'000'000;  // 2025-06-01T12:00Z
  std::uint32_t imu_tick_origin = 371'234;         // SampleTimeFine at tau = 0 (IMU booted 37 s before)
  std::int64_t lidar_fold_ns = 1'408'000;          // packet span (1327 us) + minimum UDP delay, whole us

  std::int64_t host_ns(double tau_s) const { return host_start_ns + seconds_to_nanoseconds(tau_s); }
};

struct Scenario {
  SimConfig config;
  std::string trajectory_name;  // file name or "default-path"
  std::size_t trajectory_lines_rejected = 0;  // malformed lines of the trajectory file
  std::string trajectory_first_error;
  std::vector<tools::StampedPose> source_poses;
  Motion motion;
  World world;
  Eigen::Matrix3d R_MtoI = Eigen::Matrix3d::Identity();
  RigCalibration truth;
  RigCalibration initial;  // what estimator.yaml starts from (perturbed with --perturb-calib)
  std::optional<RealImu> real_imu;  // --imu-csv: the IMU stream, on the simulation clock
  TimeBase time;
};

// Throws std::runtime_error / std::invalid_argument with a readable message on bad input
// (unreadable trajectory, bad world file, non-positive rates).
Scenario build_scenario(const SimConfig& config);

}  // namespace licd::sim
