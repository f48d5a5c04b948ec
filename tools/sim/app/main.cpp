// lic-sim: wire-level simulator. Writes a recording (VLP-16 pcap, Xsens capture, EuRoC
// images) with ground truth, or plays the streams live (--live).
#include <unistd.h>

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "licd/sim/faults.hpp"
#include "licd/sim/live.hpp"
#include "licd/sim/outputs.hpp"
#include "licd/sim/scenario.hpp"
#include "licd/version.hpp"

namespace {

// A progress bar on stderr, only when stderr is a terminal.
licd::sim::ProgressCallback make_progress_bar() {
  if (::isatty(STDERR_FILENO) == 0) return {};
  return [](double fraction) {
    const int width = 40;
    const int filled = static_cast<int>(fraction * width + 0.5);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(static_cast<std::size_t>(width), '.');
    std::fprintf(stderr, "\rlic-sim [%s] %5.1f%%", bar.c_str(), 100.0 * fraction);
    if (fraction >= 1.0) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  };
}

// --imu-noise FILE sets the four densities; any of them given on the command line wins.
void apply_imu_noise_file(const CLI::App& app, const std::string& file, licd::sim::ImuNoise& noise) {
  const licd::sim::ImuNoise from_file = licd::sim::load_imu_noise(file);
  if (app.count("--gyro-noise-density") == 0) noise.gyro_white = from_file.gyro_white;
  if (app.count("--gyro-random-walk") == 0) noise.gyro_walk = from_file.gyro_walk;
  if (app.count("--accel-noise-density") == 0) noise.accel_white = from_file.accel_white;
  if (app.count("--accel-random-walk") == 0) noise.accel_walk = from_file.accel_walk;
}

void print_fault_counts(const licd::sim::Simulation::Counts& c) {
  if (c.fault_dropped + c.fault_added + c.fault_altered == 0) return;
  std::fprintf(stderr, "lic-sim: faults: %llu events not sent, %llu extra events sent, %llu images altered\n",
               static_cast<unsigned long long>(c.fault_dropped), static_cast<unsigned long long>(c.fault_added),
               static_cast<unsigned long long>(c.fault_altered));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"lic-sim: simulated VLP-16, Xsens MTi and camera with ground truth"};
  app.set_version_flag("--version", licd::version_text("lic-sim"));
  licd::sim::SimConfig config;
  std::string out_dir;
  std::string trajectory;
  bool no_camera = false, no_lidar = false, live = false;
  std::string lidar_model = "vlp16";
  std::string image_format = "png";
  licd::sim::LiveOptions live_options;
  std::string imu_device, image_dir;
  std::vector<std::string> fault_specs;

  app.add_option("--out", out_dir, "Output directory (recording, ground truth, estimator.yaml)");
  app.add_option("--trajectory", trajectory, "trajectory to follow: TUM (t x y z qx qy qz qw) or EuRoC ground-truth CSV")
      ->check(CLI::ExistingFile);
  std::string imu_csv, imu_noise;
  app.add_option("--imu-csv", imu_csv, "real IMU samples (EuRoC imu0/data.csv) of the --trajectory's sequence "
                 "instead of synthesized ones")->check(CLI::ExistingFile);
  app.add_option("--imu-noise", imu_noise, "IMU noise densities (EuRoC sensor.yaml or Kalibr imu.yaml): "
                 "synthesized, and written into estimator.yaml")->check(CLI::ExistingFile);
  app.add_option("--gyro-noise-density", config.imu_noise.gyro_white, "rad/s/sqrt(Hz) (overrides --imu-noise)");
  app.add_option("--gyro-random-walk", config.imu_noise.gyro_walk, "rad/s^2/sqrt(Hz) (overrides --imu-noise)");
  app.add_option("--accel-noise-density", config.imu_noise.accel_white, "m/s^2/sqrt(Hz) (overrides --imu-noise)");
  app.add_option("--accel-random-walk", config.imu_noise.accel_walk, "m/s^3/sqrt(Hz) (overrides --imu-noise)");
  app.add_option("--world", config.world, "room | corridor | FILE.yaml")->capture_default_str();
  app.add_option("--seed", config.seed, "Random seed (same seed, same bytes)")->capture_default_str();
  app.add_option("--duration", config.duration_s, "Recording length in s, standstill included (default: whole trajectory; 60 s for the built-in path)");
  app.add_option("--standstill", config.standstill_s, "Rest before the motion, s")->capture_default_str();
  app.add_option("--imu-rate", config.imu_rate_hz, "IMU rate, Hz")->capture_default_str();
  app.add_option("--lidar-rpm", config.lidar_options.rpm, "VLP-16 rotation rate, rpm (paper: 420)")->capture_default_str();
  app.add_option("--lidar-model", lidar_model, "vlp16 | puck-hires")->check(CLI::IsMember({"vlp16", "puck-hires"}))->capture_default_str();
  app.add_option("--camera-rate", config.camera_rate_hz, "Camera rate, Hz")->capture_default_str();
  app.add_flag("--no-camera", no_camera, "No camera stream");
  app.add_option("--image-format", image_format, "png (EuRoC) | pgm (same pixels, uncompressed: cheaper to replay)")
      ->check(CLI::IsMember({"png", "pgm"}))->capture_default_str();
  app.add_flag("--no-lidar", no_lidar, "No LiDAR stream");
  app.add_flag("--perturb-calib", config.perturb_calib, "estimator.yaml starts from a perturbed calibration (paper's magnitudes)");
  app.add_flag("--yaw-only", config.yaw_only, "Remove roll and pitch (1-axis rotation degenerate motion)");
  app.add_flag("--imu-sdi", config.imu_sdi, "Also send DeltaQ/DeltaV (strapdown integration) in every MTData2 frame");
  app.add_option("--time-offset", config.time_offset_s, "True dt_CtoI and dt_LtoI, s")->capture_default_str();
  app.add_flag("--live", live, "Play the streams in real time instead of writing a recording");
  app.add_option("--lidar-host", live_options.lidar_host, "--live: IPv4 destination of the VLP-16 datagrams")->capture_default_str();
  app.add_option("--lidar-port", live_options.lidar_port, "--live: data port")->capture_default_str();
  app.add_option("--position-port", live_options.position_port, "--live: position port")->capture_default_str();
  app.add_option("--imu-device", imu_device, "--live: serial device or pty for the Xbus bytes");
  app.add_option("--image-dir", image_dir, "--live: EuRoC directory the images are written to at their times");
  app.add_option("--fault", fault_specs,
                 "Inject a sensor fault KIND@START+DURATION (s; repeatable): imu-gap, camera-freeze, camera-dark, "
                 "lidar-gap, lidar-duplicate, lidar-replay, clock-step");
  CLI11_PARSE(app, argc, argv);

  config.camera = !no_camera;
  config.camera_pgm = image_format == "pgm";
  config.lidar = !no_lidar;
  config.lidar_options.model = lidar_model == "vlp16" ? licd::vlp16::Model::Vlp16 : licd::vlp16::Model::PuckHiRes;
  if (!trajectory.empty()) config.trajectory = trajectory;
  if (!imu_csv.empty()) config.imu_csv = imu_csv;
  if (!live && out_dir.empty()) {
    std::fprintf(stderr, "lic-sim: --out DIR is required (or --live)\n");
    return 2;
  }
  try {
    if (!imu_noise.empty()) apply_imu_noise_file(app, imu_noise, config.imu_noise);
    for (const std::string& spec : fault_specs) config.faults.push_back(licd::sim::parse_fault(spec));
    const licd::sim::Scenario scenario = licd::sim::build_scenario(config);
    std::fprintf(stderr, "lic-sim: %s in world '%s' (%zu polygons), %.1f s, seed %llu\n", scenario.trajectory_name.c_str(),
                 scenario.world.name().c_str(), scenario.world.size(), scenario.motion.duration_s,
                 static_cast<unsigned long long>(config.seed));
    if (scenario.real_imu) {
      std::fprintf(stderr, "lic-sim: real IMU %s: %zu samples at %.1f Hz from dataset time %.3f s (%llu rows rejected)\n",
                   scenario.real_imu->file.c_str(), scenario.real_imu->samples.size(), scenario.real_imu->rate_hz,
                   scenario.real_imu->t0_s, static_cast<unsigned long long>(scenario.real_imu->rows_rejected));
    }
    for (const licd::sim::Fault& f : config.faults) std::fprintf(stderr, "lic-sim: fault %s\n", licd::sim::fault_spec(f).c_str());
    if (scenario.trajectory_lines_rejected > 0) {
      std::fprintf(stderr, "lic-sim: warning: %zu malformed trajectory lines skipped (first: %s)\n",
                   scenario.trajectory_lines_rejected, scenario.trajectory_first_error.c_str());
    }
    if (live) {
      if (!imu_device.empty()) live_options.imu_device = imu_device;
      if (!image_dir.empty()) live_options.image_dir = image_dir;
      if (!out_dir.empty()) live_options.truth_dir = out_dir;
      const auto s = licd::sim::run_live(scenario, live_options, make_progress_bar());
      std::fprintf(stderr, "lic-sim: live: %llu lidar packets, %llu imu samples, %llu images, %llu late, %llu send errors\n",
                   static_cast<unsigned long long>(s.counts.lidar_packets), static_cast<unsigned long long>(s.counts.imu_samples),
                   static_cast<unsigned long long>(s.counts.images), static_cast<unsigned long long>(s.late_events),
                   static_cast<unsigned long long>(s.send_errors));
      print_fault_counts(s.counts);
      return s.send_errors == 0 ? 0 : 1;
    }
    const auto s = licd::sim::write_recording(scenario, out_dir, make_progress_bar());
    std::fprintf(stderr,
                 "lic-sim: wrote %s: %llu lidar packets (%llu returns), %llu position packets, %llu imu samples "
                 "(%llu chunks), %llu images\n",
                 out_dir.c_str(), static_cast<unsigned long long>(s.counts.lidar_packets),
                 static_cast<unsigned long long>(s.counts.lidar_returns),
                 static_cast<unsigned long long>(s.counts.position_packets),
                 static_cast<unsigned long long>(s.counts.imu_samples), static_cast<unsigned long long>(s.counts.imu_chunks),
                 static_cast<unsigned long long>(s.counts.images));
    print_fault_counts(s.counts);
    if (s.write_rejected != 0) {
      std::fprintf(stderr, "lic-sim: %llu records were refused by the writers\n", static_cast<unsigned long long>(s.write_rejected));
      return 1;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lic-sim: %s\n", e.what());
    return 1;
  }
  return 0;
}
