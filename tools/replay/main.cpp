// lic-replay: runs the estimator over a recording (or a EuRoC/TUM-VI dataset folder; any
// recording::ReplaySource, the format detected from the path) as fast as possible, single-threaded and
// deterministic, writing the trajectory (TUM), the pose covariance (COV.txt) and the
// calibration estimates (CALIB.txt) after every filter update. Formats: docs/evaluation.md.
//
//   lic-replay --config FILE --recording DIR --trajectory-out EST.txt
//              [--covariance-out COV.txt] [--calibration-out CALIB.txt] [--sensors imu,camera,lidar]
//              [--topics imu=/imu/data,camera=/cam0/image_raw,lidar=/velodyne_packets]   (ROS bags)
//              [--timing] [--stats-out STATS.csv]
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

#include "licd/core/estimator/config.hpp"
#include "licd/core/estimator/estimator.hpp"
#include "licd/daemon/daemon_config.hpp"
#include "licd/drivers/recording/replay_source.hpp"
#include "licd/eval/calibration.hpp"
#include "licd/eval/nees.hpp"
#include "licd/tools/trajectory_io.hpp"
#include "licd/drivers/recording/bag_source.hpp"
#include "licd/pipeline/recording_pipeline.hpp"
#include "lidar_summary.hpp"
#include "stats_writer.hpp"
#include "licd/version.hpp"

namespace {

using licd::estimator::Diagnostic;
using licd::estimator::Estimator;
using licd::estimator::FeedResult;

struct Outputs {
  std::ofstream trajectory, covariance, calibration;
  std::uint64_t updates = 0;
  licd::estimator::VisualUpdateStats visual;  // summed over the run
  std::uint64_t msckf_updates = 0, msckf_iterated = 0;  // MSCKF updates, those relinearized
  bool camera = false, lidar = false;  // which calibration lines to write
  licd::replay::LidarUpdateSummary lidar_summary;
  std::unique_ptr<licd::replay::StatsWriter> stats;  // --stats-out
};

void add_stats(licd::estimator::PointUpdateStats& sum, const licd::estimator::PointUpdateStats& s) {
  sum.candidates += s.candidates;
  sum.used += s.used;
  sum.rejected_triangulation += s.rejected_triangulation;
  sum.rejected_chi2 += s.rejected_chi2;
  sum.rows += s.rows;
}

void write_calibration(std::ofstream& file, double t, const char* sensor, const licd::estimator::State& s,
                       const licd::estimator::SensorCalibration& c) {
  licd::eval::CalibrationSample sample;
  sample.t = t;
  sample.sensor = sensor;
  sample.estimate.R_ItoS = c.R_ItoS();
  sample.estimate.p_IinS = c.p_IinS;
  sample.estimate.dt_StoI = c.dt_StoI;
  auto sigma = [&](const licd::estimator::VarBlock& v, int i) {
    return v.active() ? std::sqrt(s.P(v.index + i, v.index + i)) : 0.0;
  };
  for (int i = 0; i < 3; ++i) {
    sample.sigma(i) = sigma(c.rotation, i);
    sample.sigma(3 + i) = sigma(c.translation, i);
  }
  sample.sigma(6) = sigma(c.time_offset, 0);
  licd::eval::write_calibration_line(file, sample);
}

// Writes one line per update to each requested file.
void write_updates(const FeedResult& r, const Estimator& est, Outputs& out) {
  for (const auto& v : r.visual) {
    add_stats(out.visual.msckf, v.msckf);
    out.msckf_updates += v.msckf.iterations > 0 ? 1 : 0;
    out.msckf_iterated += v.msckf.iterations > 1 ? 1 : 0;
    add_stats(out.visual.slam, v.slam);
    out.visual.slam_inserted += v.slam_inserted;
  }
  out.lidar_summary.add(r.lidar);
  if (out.stats) out.stats->write(r);
  for (const auto& e : r.updates) {
    ++out.updates;
    licd::tools::StampedPose pose;
    pose.t = e.t;
    pose.p_IinG = e.p_IinG;
    pose.q_ItoG = Eigen::Quaterniond(e.R_ItoG).normalized();
    licd::tools::write_tum_line(out.trajectory, pose);
    if (out.covariance.is_open()) licd::eval::write_covariance_line(out.covariance, e.t, e.covariance);
    if (out.calibration.is_open()) {
      if (out.camera || !out.lidar) {  // cam0 lines as before the LiDAR path existed
        write_calibration(out.calibration, e.t, "cam0", est.state(), est.state().camera_calib);
      }
      if (out.lidar) write_calibration(out.calibration, e.t, "lidar0", est.state(), est.state().lidar_calib);
    }
  }
}

// Per-stage CPU times of the camera path (--timing). A frame's filter update runs in whichever
// feed call releases it (feed_camera, or the feed_imu that brings IMU data past the frame), so
// update times are those of the calls that returned a visual update, paired in order with the
// tracking times.
using licd::pipeline::StageTimes;

double median_ms(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return 1e3 * *mid;
}

void print_timing(const StageTimes& t) {
  std::vector<double> total;
  for (std::size_t i = 0; i < std::min(t.track.size(), t.update.size()); ++i) total.push_back(t.track[i] + t.update[i]);
  std::fprintf(stderr, "lic-replay: camera timing over %zu frames (thread CPU, median ms): tracking %.2f, "
               "filter update %.2f, total %.2f\n", total.size(), median_ms(t.track), median_ms(t.update),
               median_ms(total));
}

// The sensors to run: --sensors when given (each must be enabled in the configuration),
// otherwise those the configuration enables and the recording holds.
std::set<std::string> sensors_to_use(const std::string& option, const licd::daemon::DaemonConfig& c,
                                     const licd::recording::SourceContents& contents) {
  std::set<std::string> use;
  if (!option.empty()) {
    std::stringstream ss(option);
    for (std::string s; std::getline(ss, s, ',');) use.insert(s);
    if (use.count("imu") == 0) throw std::runtime_error("--sensors must include imu (the base sensor)");
    for (const auto& s : use) {
      if (s != "imu" && s != "camera" && s != "lidar") throw std::runtime_error("unknown sensor '" + s + "'");
    }
    return use;
  }
  use.insert("imu");
  if (c.camera.enabled && !contents.cameras.empty()) use.insert("camera");
  if (c.lidar.enabled && contents.lidar) use.insert("lidar");
  return use;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"lic-replay: run the licd estimator over a recording"};
  app.set_version_flag("--version", licd::version_text("lic-replay"));
  std::string config_path, recording_dir, trajectory_out, covariance_out, calibration_out, stats_out;
  std::string sensors;  // empty: what the configuration enables and the recording holds
  bool timing = false;
  app.add_option("--config", config_path, "licd configuration (config/licd.yaml) or estimator-only (config/estimator/*.yaml)")->required();
  app.add_option("--recording", recording_dir,
                 "licd recording directory, or EuRoC/TUM-VI dataset folder (holding mav0/, or mav0/ itself)")
      ->required();
  app.add_option("--trajectory-out", trajectory_out, "EST.txt: TUM trajectory")->required();
  app.add_option("--covariance-out", covariance_out, "COV.txt: 6x6 (orientation, position) covariance");
  app.add_option("--calibration-out", calibration_out, "CALIB.txt: camera-IMU calibration");
  app.add_option("--sensors", sensors, "comma-separated: imu, camera, lidar (default: those the configuration enables and the recording holds)");
  std::string topics;
  app.add_option("--topics", topics, "ROS bags: imu=TOPIC,camera=TOPIC,lidar=TOPIC (default: the only topic of each kind)");
  app.add_option("--stats-out", stats_out, "STATS.csv: per-update stage CPU times and counts");
  app.add_flag("--timing", timing, "print the median CPU time of tracking and filter update per frame");
  CLI11_PARSE(app, argc, argv);

  try {
    // The configuration (daemon or estimator-only file) on the source's calibration (a
    // dataset's sensor.yaml) where the file's estimator section is silent; the rig sections
    // (extrinsics:, noise:) win over both.
    licd::recording::ReplaySourceOptions source_options;
    const auto choice = licd::recording::parse_topic_choice(topics);
    for (const auto& [kind, topic] : {std::pair{"imu", choice.imu}, {"camera", choice.camera}, {"lidar", choice.lidar}}) {
      if (!topic.empty()) source_options.topics[kind] = topic;
    }
    auto source = licd::recording::open_replay_source(recording_dir, source_options);
    licd::daemon::DaemonConfig daemon_config = licd::daemon::load_licd_config(config_path);
    YAML::Emitter estimator_text;
    estimator_text << daemon_config.estimator;
    const bool silent = !daemon_config.estimator.IsDefined() || daemon_config.estimator.IsNull();
    const auto cfg = licd::pipeline::estimator_config_for_source(silent ? "" : estimator_text.c_str(), source->contents());
    if (!cfg.ok) throw std::runtime_error(config_path + ": estimator: " + cfg.error);
    daemon_config.estimator_config = cfg.config;
    licd::daemon::reapply_rig_sections(daemon_config);
    const std::set<std::string> use = sensors_to_use(sensors, daemon_config, source->contents());
    licd::estimator::EstimatorConfig config = daemon_config.estimator_config;
    config.camera.enabled = daemon_config.camera.enabled && use.count("camera") != 0;
    config.lidar.enabled = daemon_config.lidar.enabled && use.count("lidar") != 0;
    for (const char* s : {"camera", "lidar"}) {
      const bool on = std::string(s) == "camera" ? config.camera.enabled : config.lidar.enabled;
      if (use.count(s) != 0 && !on) {
        std::cerr << "lic-replay: warning: the " << s << " is not enabled in " << config_path << "; ignored\n";
      }
    }
    std::fprintf(stderr, "lic-replay: sensors imu%s%s\n", config.camera.enabled ? ",camera" : "",
                 config.lidar.enabled ? ",lidar" : "");

    // recording -> decoders, KLT front end -> estimator (licd::pipeline); one line per update.
    licd::pipeline::RecordingPipeline pipeline(config, std::move(source));
    const Estimator& est = pipeline.estimator();
    Outputs out;
    out.trajectory.open(trajectory_out);
    if (!out.trajectory) throw std::runtime_error("cannot write " + trajectory_out);
    if (!covariance_out.empty()) out.covariance.open(covariance_out);
    if (!calibration_out.empty()) out.calibration.open(calibration_out);
    if (!stats_out.empty()) {
      out.stats = std::make_unique<licd::replay::StatsWriter>(stats_out);
      pipeline.set_tracking_sink([&out](double t_cam, double ms) { out.stats->frame_tracked(t_cam, ms); });
    }
    out.camera = config.camera.enabled;
    out.lidar = config.lidar.enabled;

    // One line per update to each requested file.
    pipeline.run([&](const FeedResult& r) { write_updates(r, est, out); });

    if (const licd::pipeline::LidarInput* lidar = pipeline.lidar()) {
      std::fprintf(stderr, "lic-replay: %llu lidar sweeps, %llu lidar packets rejected, %llu sweeps not fused "
                   "(overlapping the previous one)\n",
                   static_cast<unsigned long long>(lidar->sweeps()),
                   static_cast<unsigned long long>(lidar->packets_rejected()),
                   static_cast<unsigned long long>(pipeline.sweeps_rejected_order()));
      out.lidar_summary.print(stderr);
    }
    const std::uint64_t frames_rejected = pipeline.frames_rejected();
    std::fprintf(stderr, "lic-replay: %llu updates, %llu camera frames rejected by the tracker\n",
                 static_cast<unsigned long long>(out.updates),
                 static_cast<unsigned long long>(frames_rejected));
    const auto& v = out.visual;
    std::fprintf(stderr, "  msckf features: %d candidates, %d used, %d failed triangulation, %d failed chi2; "
                 "%llu of %llu updates relinearized\n"
                 "  slam: %d inserted, %d updates used, %d failed chi2\n",
                 v.msckf.candidates, v.msckf.used, v.msckf.rejected_triangulation, v.msckf.rejected_chi2,
                 static_cast<unsigned long long>(out.msckf_iterated),
                 static_cast<unsigned long long>(out.msckf_updates), v.slam_inserted, v.slam.used,
                 v.slam.rejected_chi2);
    if (timing) print_timing(pipeline.times());
    // What the recording lacked or had damaged, and where; no IMU sample: nothing usable.
    const auto damage = licd::recording::damage_summary(pipeline.reader_stats());
    for (const std::string& line : damage) std::fprintf(stderr, "lic-replay: warning: %s\n", line.c_str());
    std::fprintf(stderr, "lic-replay: %llu IMU samples decoded, %s\n",
                 static_cast<unsigned long long>(pipeline.imu_samples()),
                 damage.empty() ? "no damage found" : (std::to_string(damage.size()) + " problems (above)").c_str());
    if (pipeline.imu_samples() == 0) {
      std::fprintf(stderr, "lic-replay: nothing usable replayed from %s: no IMU sample decoded\n", recording_dir.c_str());
      return 1;
    }
    for (int d = 0; d < static_cast<int>(Diagnostic::kCount); ++d) {
      const auto n = est.diagnostic_count(static_cast<Diagnostic>(d));
      if (n > 0) {
        std::fprintf(stderr, "  %-48s %llu\n", licd::estimator::to_string(static_cast<Diagnostic>(d)),
                     static_cast<unsigned long long>(n));
      }
    }
    return est.initialized() ? 0 : 2;
  } catch (const std::exception& e) {
    std::cerr << "lic-replay: " << e.what() << "\n";
    return 1;
  }
}
