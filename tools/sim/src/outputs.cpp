#include "licd/sim/outputs.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "licd/core/lidar/lidar_updater.hpp"
#include "licd/drivers/recording/recording.hpp"
#include "licd/drivers/vlp16/wire.hpp"
#include "licd/tools/trajectory_io.hpp"

namespace licd::sim {
namespace {

const recording::Endpoint kLidarData{{192, 168, 1, 201}, vlp16::kDataPort};
const recording::Endpoint kLidarDataDst{{255, 255, 255, 255}, vlp16::kDataPort};
const recording::Endpoint kLidarPosition{{192, 168, 1, 201}, vlp16::kPositionPort};
const recording::Endpoint kLidarPositionDst{{255, 255, 255, 255}, vlp16::kPositionPort};

std::string model_name(vlp16::Model m) { return m == vlp16::Model::Vlp16 ? "vlp16" : "puck-hires"; }

void emit_seq(YAML::Emitter& out, const double* values, int n) {
  out << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < n; ++i) out << values[i];
  out << YAML::EndSeq;
}

// 4x4 row-major T_StoI: p_inI = T_StoI * p_inS.
void emit_transform(YAML::Emitter& out, const char* key, const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  double m[16] = {};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m[4 * r + c] = R(r, c);
    m[4 * r + 3] = p(r);
  }
  m[15] = 1.0;
  out << YAML::Key << key << YAML::Value;
  emit_seq(out, m, 16);
}

void emit_intrinsics(YAML::Emitter& out, const CameraIntrinsics& k) {
  out << YAML::Key << "width" << YAML::Value << k.width;
  out << YAML::Key << "height" << YAML::Value << k.height;
  const double intr[4] = {k.fx, k.fy, k.cx, k.cy};
  out << YAML::Key << "intrinsics" << YAML::Value;
  emit_seq(out, intr, 4);
  out << YAML::Comment("fx fy cx cy [px]");
  out << YAML::Key << "distortion_model" << YAML::Value
      << (k.distortion_model == DistortionModel::RadialTangential ? "radtan" : "equidistant");
  out << YAML::Key << "distortion_coeffs" << YAML::Value;
  emit_seq(out, k.distortion.data(), 4);
}

// The same extrinsics in the estimator's form: R_StoI row-major and p_IinS.
void emit_estimator_form(YAML::Emitter& out, const char* rotation_key, const char* position_key, const Extrinsics& e) {
  double R[9];
  for (int i = 0; i < 9; ++i) R[i] = e.R_StoI(i / 3, i % 3);
  out << YAML::Key << rotation_key << YAML::Value;
  emit_seq(out, R, 9);
  const Eigen::Vector3d p_IinS = -e.R_StoI.transpose() * e.p_SinI;
  out << YAML::Key << position_key << YAML::Value;
  emit_seq(out, p_IinS.data(), 3);
}

// R_ItoS row-major: the key lic-eval reads (docs/evaluation.md, calibration.yaml).
void emit_eval_rotation(YAML::Emitter& out, const char* key, const Extrinsics& e) {
  double R[9];
  for (int i = 0; i < 9; ++i) R[i] = e.R_StoI(i % 3, i / 3);
  out << YAML::Key << key << YAML::Value;
  emit_seq(out, R, 9);
}

void emit_camera_extrinsics(YAML::Emitter& out, const Extrinsics& e) {
  emit_eval_rotation(out, "R_ItoC", e);
  emit_estimator_form(out, "R_CtoI", "p_IinC", e);
  emit_transform(out, "T_CtoI", e.R_StoI, e.p_SinI);
  out << YAML::Comment("row-major 4x4, p_inI = T_CtoI * p_inC");
  out << YAML::Key << "dt_CtoI" << YAML::Value << e.dt_StoI << YAML::Comment("s, t_imu = t_cam + dt_CtoI");
}

void emit_lidar_extrinsics(YAML::Emitter& out, const Extrinsics& e) {
  emit_eval_rotation(out, "R_ItoL", e);
  emit_estimator_form(out, "R_LtoI", "p_IinL", e);
  emit_transform(out, "T_LtoI", e.R_StoI, e.p_SinI);
  out << YAML::Comment("row-major 4x4, p_inI = T_LtoI * p_inL");
  out << YAML::Key << "dt_LtoI" << YAML::Value << e.dt_StoI << YAML::Comment("s, t_imu = t_lidar + dt_LtoI");
}

YAML::Node simulation_node(const Scenario& s) {
  const SimConfig& c = s.config;
  YAML::Node n;
  n["generator"] = "lic-sim";
  n["seed"] = c.seed;
  n["trajectory"] = s.trajectory_name;
  n["world"] = s.world.name();
  n["world_polygons"] = s.world.size();
  n["duration_s"] = s.motion.duration_s;
  n["standstill_s"] = c.standstill_s;
  n["yaw_only"] = c.yaw_only;
  n["perturb_calib"] = c.perturb_calib;
  n["imu_noise"]["gyroscope_noise_density"] = c.imu_noise.gyro_white;
  n["imu_noise"]["gyroscope_random_walk"] = c.imu_noise.gyro_walk;
  n["imu_noise"]["accelerometer_noise_density"] = c.imu_noise.accel_white;
  n["imu_noise"]["accelerometer_random_walk"] = c.imu_noise.accel_walk;
  if (s.real_imu) {
    n["imu"]["source"] = "real";
    n["imu"]["file"] = s.real_imu->file;
    n["imu"]["dataset_t0_s"] = s.real_imu->t0_s;
    n["imu"]["rate_hz"] = s.real_imu->rate_hz;
    n["imu"]["rows_rejected"] = s.real_imu->rows_rejected;
    n["imu"]["note"] = "samples are the dataset's at tau = t - dataset_t0_s; imu_noise: what estimator.yaml assumes; "
                       "groundtruth_state.csv biases are unknown (zero)";
  }
  n["lidar_rpm"] = c.lidar_options.rpm;
  n["lidar_range_noise_m"] = c.lidar_options.range_noise_m;
  n["camera_pixel_noise_gray"] = c.render.pixel_noise_gray;
  for (const Fault& f : c.faults) n["faults"].push_back(fault_spec(f));
  n["time_model"] =
      "ground truth is on the host monotonic base onto which a minimum-delay translator maps the "
      "IMU; minimum transport delays are folded into the sensor clock origins, so translated sensor "
      "times differ from ground truth by exactly the true time offsets";
  n["files"]["groundtruth"] = "groundtruth.txt";
  n["files"]["groundtruth_state"] = "groundtruth_state.csv";
  n["files"]["calibration_true"] = "calibration_true.yaml";
  n["files"]["estimator_config"] = "estimator.yaml";
  return n;
}

void write_text(const std::filesystem::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

// The estimator's `lidar.deskew/extraction/tracking/update` keys: the front end's defaults (the
// values docs/lidar.md was tuned with on this simulator), the range limits of the synthesizer.
void emit_lidar_frontend(YAML::Emitter& out, const LidarOptions& sim) {
  const lidar::LidarOptions o;
  out << YAML::Key << "deskew" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "min_range_m" << YAML::Value << std::max(o.deskew.min_range_m, sim.min_range_m);
  out << YAML::Key << "max_range_m" << YAML::Value << sim.max_range_m;
  out << YAML::Key << "grid_step_s" << YAML::Value << o.deskew.grid_step_s;
  out << YAML::EndMap;
  const lidar::ExtractionOptions& e = o.extraction;
  out << YAML::Key << "extraction" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "neighbours" << YAML::Value << e.neighbours;
  out << YAML::Key << "regions_per_ring" << YAML::Value << e.regions_per_ring;
  out << YAML::Key << "max_points_per_region" << YAML::Value << e.max_points_per_region;
  out << YAML::Key << "curvature_threshold" << YAML::Value << e.curvature_threshold;
  out << YAML::Key << "occlusion_ratio" << YAML::Value << e.occlusion_ratio;
  out << YAML::Key << "parallel_beam_ratio" << YAML::Value << e.parallel_beam_ratio;
  out << YAML::Key << "suppression" << YAML::Value << e.suppression;
  out << YAML::EndMap;
  const lidar::TrackingOptions& t = o.tracking;
  out << YAML::Key << "tracking" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "max_match_distance_m" << YAML::Value << t.max_match_distance_m;
  out << YAML::Key << "min_patch_side_m" << YAML::Value << t.min_patch_side_m;
  out << YAML::Key << "max_plane_distance_m" << YAML::Value << t.max_plane_distance_m;
  out << YAML::Key << "max_queries_per_track" << YAML::Value << t.max_queries_per_track;
  out << YAML::Key << "max_tracks" << YAML::Value << t.max_tracks;
  out << YAML::Key << "max_new_tracks_per_frame" << YAML::Value << t.max_new_tracks_per_frame;
  out << YAML::Key << "normal_chi2_multiplier" << YAML::Value << t.normal_chi2_multiplier;
  out << YAML::Key << "slam_point_gate_sigma" << YAML::Value << t.slam_point_gate_sigma;
  out << YAML::EndMap;
  const lidar::PlaneUpdateOptions& u = o.update;
  out << YAML::Key << "update" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "chi2_multiplier" << YAML::Value << u.chi2_multiplier;
  out << YAML::Key << "min_track_frames" << YAML::Value << u.min_track_frames;
  out << YAML::Key << "max_msckf_planes" << YAML::Value << u.max_msckf_planes;
  out << YAML::Key << "slam_min_angle_deg" << YAML::Value << u.slam_min_angle_deg << YAML::Comment("paper Sec. II-C");
  out << YAML::Key << "max_plane_rms_m" << YAML::Value << u.max_plane_rms_m;
  out << YAML::Key << "range_noise" << YAML::Value << u.range_noise << YAML::Comment("isotropic, see docs/lidar.md");
  out << YAML::Key << "time_offset_model" << YAML::Value << "clone_jacobian";
  out << YAML::EndMap;
}

}  // namespace

// The one place that knows the estimator's configuration keys (the schema of
// core/include/licd/core/estimator/config.hpp: unknown keys are errors there, so only its
// keys are written; intrinsics travel in camchain.yaml, referenced by the manifest).
std::string estimator_config_yaml(const Scenario& s) {
  const SimConfig& c = s.config;
  const CalibrationPerturbation sigma;  // the prior the estimator should assume (Table I)
  YAML::Emitter out;
  out.SetDoublePrecision(15);
  out << YAML::Comment("licd estimator configuration written by lic-sim (seed " + std::to_string(c.seed) + ", " +
                       (c.perturb_calib ? "perturbed" : "true") + " initial calibration)");
  out << YAML::BeginMap;
  out << YAML::Key << "imu" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "gyro_noise_density" << YAML::Value << c.imu_noise.gyro_white << YAML::Comment("rad/s/sqrt(Hz)");
  out << YAML::Key << "gyro_random_walk" << YAML::Value << c.imu_noise.gyro_walk << YAML::Comment("rad/s^2/sqrt(Hz)");
  out << YAML::Key << "accel_noise_density" << YAML::Value << c.imu_noise.accel_white << YAML::Comment("m/s^2/sqrt(Hz)");
  out << YAML::Key << "accel_random_walk" << YAML::Value << c.imu_noise.accel_walk << YAML::Comment("m/s^3/sqrt(Hz)");
  out << YAML::Key << "max_gap_s" << YAML::Value << 10.0 / c.imu_rate_hz << YAML::Comment("10 sample periods");
  out << YAML::EndMap;

  auto calibration = [&](const char* rotation_key, const char* position_key, const char* dt_key, const Extrinsics& e) {
    out << YAML::Key << "calibration" << YAML::Value << YAML::BeginMap;
    emit_estimator_form(out, rotation_key, position_key, e);
    out << YAML::Comment("row-major R; m");
    out << YAML::Key << dt_key << YAML::Value << e.dt_StoI << YAML::Comment("s, t_imu = t_sensor + dt");
    out << YAML::Key << "estimate_extrinsics" << YAML::Value << true;
    out << YAML::Key << "estimate_time_offset" << YAML::Value << true;
    out << YAML::Key << "sigma_rotation_rad" << YAML::Value << sigma.rotation_rad;
    out << YAML::Key << "sigma_translation_m" << YAML::Value << sigma.translation_m;
    out << YAML::Key << "sigma_time_offset_s" << YAML::Value << sigma.time_offset_s;
    out << YAML::EndMap;
  };

  out << YAML::Key << "camera" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "enabled" << YAML::Value << c.camera;
  calibration("R_CtoI", "p_IinC", "dt_CtoI", s.initial.camera);
  out << YAML::Key << "pixel_noise_px" << YAML::Value << c.pixel_noise_px;
  out << YAML::Key << "focal_length_px" << YAML::Value << 0.5 * (s.initial.intrinsics.fx + s.initial.intrinsics.fy);
  out << YAML::Key << "max_clones" << YAML::Value << 11 << YAML::Comment("Table I");
  out << YAML::Key << "max_slam_points" << YAML::Value << 12 << YAML::Comment("Table I (simulation)");
  out << YAML::EndMap;

  out << YAML::Key << "lidar" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "enabled" << YAML::Value << c.lidar;
  calibration("R_LtoI", "p_IinL", "dt_LtoI", s.initial.lidar);
  out << YAML::Key << "point_noise_m" << YAML::Value << c.lidar_options.range_noise_m;
  out << YAML::Key << "max_clones" << YAML::Value << 8 << YAML::Comment("Table I");
  out << YAML::Key << "max_slam_planes" << YAML::Value << 8 << YAML::Comment("Table I");
  emit_lidar_frontend(out, c.lidar_options);
  out << YAML::EndMap;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string true_calibration_yaml(const Scenario& s) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::Comment("True calibration of the simulated rig (lic-sim, seed " + std::to_string(s.config.seed) + ")");
  out << YAML::BeginMap;
  // Sensor keys cam0 / lidar0 as lic-eval expects them (docs/evaluation.md).
  out << YAML::Key << "cam0" << YAML::Value << YAML::BeginMap;
  emit_intrinsics(out, s.truth.intrinsics);
  emit_camera_extrinsics(out, s.truth.camera);
  out << YAML::EndMap;
  out << YAML::Key << "lidar0" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "model" << YAML::Value << model_name(s.config.lidar_options.model);
  emit_lidar_extrinsics(out, s.truth.lidar);
  out << YAML::EndMap;
  out << YAML::Key << "imu" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "initial_gyroscope_bias" << YAML::Value << YAML::Flow << YAML::BeginSeq << 0.0 << 0.0 << 0.0 << YAML::EndSeq;
  out << YAML::Key << "initial_accelerometer_bias" << YAML::Value << YAML::Flow << YAML::BeginSeq << 0.0 << 0.0 << 0.0 << YAML::EndSeq;
  out << YAML::EndMap;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string camchain_yaml(const Scenario& s) {
  // Kalibr: T_cam_imu maps IMU points into the camera (= T_ItoC); t_imu = t_cam + timeshift.
  const Extrinsics& e = s.initial.camera;
  const Eigen::Matrix3d R_ItoC = e.R_StoI.transpose();
  const Eigen::Vector3d p_IinC = -R_ItoC * e.p_SinI;
  const CameraIntrinsics& k = s.initial.intrinsics;
  YAML::Emitter out;
  out.SetDoublePrecision(15);
  out << YAML::BeginMap << YAML::Key << "cam0" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "camera_model" << YAML::Value << "pinhole";
  const double intr[4] = {k.fx, k.fy, k.cx, k.cy};
  out << YAML::Key << "intrinsics" << YAML::Value;
  emit_seq(out, intr, 4);
  out << YAML::Key << "distortion_model" << YAML::Value
      << (k.distortion_model == DistortionModel::RadialTangential ? "radtan" : "equidistant");
  out << YAML::Key << "distortion_coeffs" << YAML::Value;
  emit_seq(out, k.distortion.data(), 4);
  out << YAML::Key << "resolution" << YAML::Value << YAML::Flow << YAML::BeginSeq << k.width << k.height << YAML::EndSeq;
  out << YAML::Key << "T_cam_imu" << YAML::Value << YAML::BeginSeq;
  for (int r = 0; r < 4; ++r) {
    const double row[4] = {r < 3 ? R_ItoC(r, 0) : 0.0, r < 3 ? R_ItoC(r, 1) : 0.0, r < 3 ? R_ItoC(r, 2) : 0.0,
                           r < 3 ? p_IinC(r) : 1.0};
    emit_seq(out, row, 4);
  }
  out << YAML::EndSeq;
  out << YAML::Key << "timeshift_cam_imu" << YAML::Value << e.dt_StoI;
  out << YAML::Key << "rostopic" << YAML::Value << "/cam0/image_raw";
  out << YAML::EndMap << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

TruthWriter::TruthWriter(const std::filesystem::path& dir)
    : poses_(dir / "groundtruth.txt", std::ios::binary), states_(dir / "groundtruth_state.csv", std::ios::binary) {
  if (!poses_ || !states_) throw std::runtime_error("cannot create the ground-truth files in " + dir.string());
  poses_ << "# t x y z qx qy qz qw  (IMU pose in the world, lic-sim ground truth)\n";
  states_ << "#t_ns,v_x,v_y,v_z,bg_x,bg_y,bg_z,ba_x,ba_y,ba_z,w_x,w_y,w_z,a_x,a_y,a_z\n";
}

void TruthWriter::write(std::int64_t t_ns, const ImuTruthSample& sample) {
  tools::StampedPose pose;
  pose.t = nanoseconds_to_seconds(t_ns);
  pose.p_IinG = sample.state.p_IinG;
  pose.q_ItoG = Eigen::Quaterniond(sample.state.R_ItoG).normalized();
  tools::write_tum_line(poses_, pose);
  char line[512];
  const auto& x = sample.state;
  std::snprintf(line, sizeof line,
                "%lld,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n",
                static_cast<long long>(t_ns), x.v_IinG.x(), x.v_IinG.y(), x.v_IinG.z(), sample.b_g.x(), sample.b_g.y(),
                sample.b_g.z(), sample.b_a.x(), sample.b_a.y(), sample.b_a.z(), x.w_IinI.x(), x.w_IinI.y(),
                x.w_IinI.z(), x.a_IinG.x(), x.a_IinG.y(), x.a_IinG.z());
  states_ << line;
}

void TruthWriter::close() {
  poses_.close();
  states_.close();
  if (poses_.fail() || states_.fail()) throw std::runtime_error("error writing the ground-truth files");
}

void write_configuration_files(const Scenario& scenario, const std::filesystem::path& dir) {
  write_text(dir / "estimator.yaml", estimator_config_yaml(scenario));
  write_text(dir / "calibration_true.yaml", true_calibration_yaml(scenario));
  if (scenario.config.camera) write_text(dir / "camchain.yaml", camchain_yaml(scenario));
}

RunSummary write_recording(const Scenario& scenario, const std::filesystem::path& dir, const ProgressCallback& progress) {
  std::filesystem::create_directories(dir);
  const SimConfig& c = scenario.config;
  recording::Manifest manifest;
  manifest.source = "simulation";
  manifest.start_monotonic_ns = scenario.time.host_start_ns;
  manifest.monotonic_to_realtime_ns = scenario.time.monotonic_to_realtime_ns;
  if (c.lidar) {
    recording::LidarStream l;
    l.model = model_name(c.lidar_options.model);
    manifest.lidar = l;
  }
  recording::ImuStream imu;
  imu.rate_hz = c.imu_rate_hz;
  imu.baud = c.imu_baud;
  manifest.imu = imu;
  if (c.camera) {
    recording::CameraStream cam;
    cam.width = scenario.truth.intrinsics.width;
    cam.height = scenario.truth.intrinsics.height;
    cam.rate_hz = c.camera_rate_hz;
    cam.calibration = "camchain.yaml";
    manifest.cameras.push_back(cam);
  }
  manifest.extra["simulation"] = simulation_node(scenario);
  write_configuration_files(scenario, dir);

  std::unique_ptr<recording::UdpPcapWriter> lidar;
  if (c.lidar) lidar = std::make_unique<recording::UdpPcapWriter>(dir / "lidar.pcap", manifest.monotonic_to_realtime_ns);
  recording::SerialCaptureWriter imu_writer(dir / "imu.pcap", manifest.monotonic_to_realtime_ns);
  std::unique_ptr<recording::EurocImageWriter> camera;
  if (c.camera) {
    camera = std::make_unique<recording::EurocImageWriter>(
        dir / "cam0", c.camera_pgm ? licd::camera::ImageFormat::Pgm : licd::camera::ImageFormat::Png);
  }
  TruthWriter truth(dir);

  Simulation sim(scenario, [&truth](std::int64_t t_ns, const ImuTruthSample& s) { truth.write(t_ns, s); });
  WireEvent e;
  RunSummary summary;
  double last_report = -1.0;
  while (sim.next(e)) {
    switch (e.kind) {
      case WireEvent::Kind::LidarData: lidar->write(e.arrival_ns, kLidarData, kLidarDataDst, e.bytes); break;
      case WireEvent::Kind::LidarPosition: lidar->write(e.arrival_ns, kLidarPosition, kLidarPositionDst, e.bytes); break;
      case WireEvent::Kind::ImuBytes: imu_writer.write(e.arrival_ns, e.bytes); break;
      case WireEvent::Kind::CameraImage:
        if (!camera->write(e.stamp_ns, e.image)) ++summary.write_rejected;
        break;
    }
    if (progress && sim.progress() - last_report >= 0.002) {
      last_report = sim.progress();
      progress(last_report);
    }
  }
  if (lidar) {
    lidar->close();
    summary.write_rejected += lidar->stats().rejected;
  }
  imu_writer.close();
  summary.write_rejected += imu_writer.stats().rejected;
  if (camera) camera->close();
  truth.close();
  manifest.dropped["write_rejected"] = summary.write_rejected;
  recording::write_manifest(dir, manifest);
  summary.counts = sim.counts();
  summary.simulated_s = scenario.motion.duration_s;
  if (progress) progress(1.0);
  return summary;
}

}  // namespace licd::sim
