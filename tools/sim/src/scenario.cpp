#include "licd/sim/scenario.hpp"

#include <cmath>
#include <stdexcept>

#include "licd/tools/groundtruth_io.hpp"

namespace licd::sim {
namespace {

void validate(const SimConfig& c) {
  auto positive = [](double v, const char* what) {
    if (!(v > 0.0) || !std::isfinite(v)) throw std::invalid_argument(std::string(what) + " must be positive");
  };
  positive(c.imu_rate_hz, "--imu-rate");
  if (c.camera) positive(c.camera_rate_hz, "--camera-rate");
  if (c.lidar) positive(c.lidar_options.rpm, "--lidar-rpm");
  if (c.lidar && (c.lidar_options.rpm < 60.0 || c.lidar_options.rpm > 1500.0)) {
    throw std::invalid_argument("--lidar-rpm must be within 60..1500");
  }
  if (!(c.standstill_s >= 0.0)) throw std::invalid_argument("--standstill must not be negative");
  if (!std::isfinite(c.duration_s)) throw std::invalid_argument("--duration must be finite");
  if (c.imu_rate_hz > 2000.0) throw std::invalid_argument("--imu-rate above 2000 Hz is not an MTi rate");
}

std::vector<Eigen::Vector3d> sampled_positions(const Motion& motion) {
  std::vector<Eigen::Vector3d> positions;
  for (double t = 0.0; t <= motion.duration_s; t += 0.05) {
    Eigen::Matrix3d R;
    Eigen::Vector3d p;
    motion.spline.pose(t, R, p);
    positions.push_back(p);
  }
  return positions;
}

// --imu-csv: the motion is the dataset's own, on its own time (no standstill, no easing: the
// real IMU measured exactly that motion), over the span the IMU file and trajectory share.
void use_real_imu(Scenario& s, MotionOptions& mo) {
  s.real_imu = load_real_imu(*s.config.imu_csv, s.source_poses, s.config.duration_s);
  mo.standstill_s = 0.0;
  mo.ease_s = 0.0;
  mo.duration_s = s.real_imu->duration_s;
  s.config.standstill_s = 0.0;
  s.config.imu_rate_hz = s.real_imu->rate_hz;
}

}  // namespace

Scenario build_scenario(const SimConfig& config) {
  validate(config);
  Scenario s;
  s.config = config;
  MotionOptions mo;
  mo.standstill_s = config.standstill_s;
  mo.yaw_only = config.yaw_only;
  if (config.trajectory) {
    const tools::TrajectoryReadResult read = tools::read_trajectory_file(*config.trajectory);  // TUM or EuRoC CSV
    if (read.poses.size() < 2) {
      throw std::runtime_error("trajectory " + config.trajectory->string() + ": fewer than two valid poses" +
                               (read.first_error.empty() ? "" : " (" + read.first_error + ")"));
    }
    s.source_poses = read.poses;
    s.trajectory_lines_rejected = read.lines_rejected;
    s.trajectory_first_error = read.first_error;
    s.trajectory_name = config.trajectory->filename().string();
    mo.duration_s = config.duration_s;
    if (config.imu_csv) use_real_imu(s, mo);
  } else {
    if (config.imu_csv) throw std::invalid_argument("--imu-csv needs --trajectory: the ground truth of the same sequence");
    const double duration = config.duration_s > 0.0 ? config.duration_s : 60.0;
    const bool corridor = config.world == "corridor";
    s.source_poses = corridor ? corridor_path(duration + 10.0) : default_path(duration + 10.0);
    s.trajectory_name = corridor ? "corridor-path" : "default-path";
    mo.duration_s = duration;
  }
  if (config.yaw_only) s.source_poses = yaw_only(s.source_poses);
  mo.yaw_only = false;  // already applied
  s.motion = build_motion(s.source_poses, mo);
  // The built-in path is defined with body x forward and z up; files are inspected.
  s.R_MtoI = config.trajectory ? mount_rotation(s.source_poses) : Eigen::Matrix3d::Identity();

  const std::vector<Eigen::Vector3d> positions = sampled_positions(s.motion);
  if (config.world == "room") {
    s.world = make_room_world(positions, config.world_options, config.seed);
  } else if (config.world == "corridor") {
    s.world = make_corridor_world(positions, config.world_options, config.seed);
  } else {
    s.world = load_world_yaml(config.world, config.world_options.texture, config.seed);
  }
  s.truth = default_rig(s.R_MtoI, config.time_offset_s);
  s.initial = config.perturb_calib ? perturb(s.truth, CalibrationPerturbation{}, config.seed) : s.truth;
  return s;
}

}  // namespace licd::sim
