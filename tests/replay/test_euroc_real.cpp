// The real EuRoC V1_01 slice (../shared/data/real/euroc_V1_01_micro): 4.7 s of real images
// and IMU while the MAV stands on the floor, with Vicon ground truth. What it can show
// (docs/datasets.md): static initialization on a real IMU, the KLT front end on real images,
// and that nothing moves while the vehicle stands. It cannot show tracking in motion.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "licd/core/estimator/estimator.hpp"
#include "licd/drivers/recording/replay_source.hpp"
#include "licd/pipeline/camera_front_end.hpp"
#include "licd/pipeline/recording_pipeline.hpp"
#include "licd/tools/groundtruth_io.hpp"
#include "licd/vision/klt_tracker.hpp"

namespace {

namespace fs = std::filesystem;
using licd::recording::Event;
using licd::recording::ReplaySource;

const fs::path kSlice = fs::path(LICD_SHARED_DATA_DIR) / "real" / "euroc_V1_01_micro";
constexpr double kRadToDeg = 180.0 / M_PI;

#define SKIP_WITHOUT_SLICE()                                                                  \
  if (!fs::is_directory(kSlice / "mav0")) {                                                   \
    GTEST_SKIP() << "the real EuRoC slice is absent: " << kSlice.string() << " (shared data)"; \
  }

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The slice's IMU runs on for 140 s of flight after the last image: stop at the images' end.
class UntilSource final : public ReplaySource {
 public:
  UntilSource(std::unique_ptr<ReplaySource> inner, std::int64_t end_ns) : inner_(std::move(inner)), end_ns_(end_ns) {}
  std::optional<Event> next() override {
    auto e = inner_->next();
    if (!e || e->arrival_ns > end_ns_) return std::nullopt;
    return e;
  }
  const licd::recording::ReaderStats& stats() const override { return inner_->stats(); }
  const licd::recording::SourceContents& contents() const override { return inner_->contents(); }

 private:
  std::unique_ptr<ReplaySource> inner_;
  std::int64_t end_ns_;
};

constexpr std::int64_t kLastImageNs = 1403715277962142976;  // the slice's last image (README)

// config/datasets/euroc.yaml on the slice's calibration; the filter starts as soon as it sees
// a still window (the slice ends before the take-off the dataset configuration waits for).
licd::estimator::EstimatorConfig euroc_config(const ReplaySource& source) {
  const auto cfg = licd::pipeline::estimator_config_for_source(
      read_text(fs::path(LICD_SOURCE_DIR) / "config" / "datasets" / "euroc.yaml"), source.contents());
  EXPECT_TRUE(cfg.ok) << cfg.error;
  licd::estimator::EstimatorConfig config = cfg.config;
  config.init.wait_for_motion = false;
  return config;
}

// Up (the negative gravity direction) in the IMU frame.
Eigen::Vector3d up_in_imu(const Eigen::Matrix3d& R_ItoG) { return R_ItoG.transpose() * Eigen::Vector3d::UnitZ(); }

TEST(EurocReal, StaticInitializationMatchesViconRollPitchAndTheStillGyro) {
  SKIP_WITHOUT_SLICE();
  auto source = licd::recording::open_replay_source(kSlice);
  licd::estimator::EstimatorConfig config = euroc_config(*source);
  config.camera.enabled = false;
  licd::estimator::Estimator estimator(config);
  std::int64_t first_ns = -1, init_ns = -1;
  Eigen::Vector3d sum_w = Eigen::Vector3d::Zero();
  int still_samples = 0;
  while (auto e = source->next()) {
    if (e->kind != Event::ImuDecoded) continue;
    if (first_ns < 0) first_ns = e->arrival_ns;
    if (e->arrival_ns <= kLastImageNs) {  // the whole stand, longer than the init window
      sum_w += e->imu.w_m;
      ++still_samples;
    }
    if (init_ns < 0) {
      estimator.feed_imu(e->imu);
      if (estimator.initialized()) init_ns = e->arrival_ns;
    }
  }
  ASSERT_GT(init_ns, 0) << "never initialized on the real standstill";
  const double time_to_init_s = static_cast<double>(init_ns - first_ns) * 1e-9;
  std::printf("time to initialize: %.3f s\n", time_to_init_s);
  EXPECT_LE(time_to_init_s, config.init.window_s + 0.1);

  // Roll and pitch against Vicon: the angle between the estimated and the Vicon "up" in the
  // IMU frame (yaw is unobservable and zero by definition). Vicon's z is up. Standing, the
  // specific force cannot tell tilt from accelerometer bias: the mean specific force of the
  // stand is 2.7 deg from Vicon's up, almost all of it along the IMU's y axis (0.46 m/s^2 of
  // horizontal bias; the full sequence's state_groundtruth_estimate0 puts the ADIS16448's y
  // bias near 0.55 m/s^2). So the bound is what a bias of that size allows, 3.5 deg; a wrong
  // axis or frame convention is off by tens of degrees.
  const auto gt = licd::tools::read_trajectory_file(kSlice / "mav0" / "state_groundtruth_estimate0" / "data.csv");
  ASSERT_FALSE(gt.poses.empty());
  const Eigen::Matrix3d R_ItoV = gt.poses.front().q_ItoG.toRotationMatrix();
  const Eigen::Matrix3d R_ItoG = estimator.state().imu.R_ItoG;
  const double tilt_error_deg = kRadToDeg * std::acos(std::clamp(up_in_imu(R_ItoG).dot(up_in_imu(R_ItoV)), -1.0, 1.0));
  std::printf("roll/pitch error against Vicon: %.3f deg\n", tilt_error_deg);
  EXPECT_LT(tilt_error_deg, 3.5);

  // Gyro bias: the init window's mean rate against the mean over the whole 4.7 s stand (Vicon:
  // no rotation). The rotors shake the IMU (0.017-0.043 rad/s per axis standing): 1 s means
  // scatter by about 1e-3 rad/s.
  const Eigen::Vector3d still_mean_w = sum_w / still_samples;
  const Eigen::Vector3d b_g = estimator.state().imu.b_g;
  std::printf("gyro bias %.5f %.5f %.5f rad/s, stand mean %.5f %.5f %.5f\n", b_g.x(), b_g.y(), b_g.z(),
              still_mean_w.x(), still_mean_w.y(), still_mean_w.z());
  EXPECT_LT((b_g - still_mean_w).norm(), 2.5e-3);
  EXPECT_GT(b_g.norm(), 0.05);  // the ADIS16448 of V1_01 has a bias of ~0.08 rad/s: estimated, not zero
}

TEST(EurocReal, KltFrontEndTracksRealImagesOverTheStand) {
  SKIP_WITHOUT_SLICE();
  auto source = licd::recording::open_replay_source(kSlice);
  licd::vision::set_vision_threads(1);
  licd::pipeline::CameraFrontEnd front_end(licd::pipeline::source_camera_intrinsics(source->contents()));
  std::vector<int> per_frame;
  std::map<licd::TrackId, int> observations;
  while (auto e = source->next()) {
    if (e->kind != Event::CameraImage) continue;
    const auto features = front_end.track(e->frame);
    ASSERT_TRUE(features.has_value());
    per_frame.push_back(static_cast<int>(features->features.size()));
    for (const auto& [id, uv] : features->features) ++observations[id];
  }
  ASSERT_EQ(per_frame.size(), 95u);
  std::vector<int> lengths;
  for (const auto& [id, n] : observations) lengths.push_back(n);
  std::sort(per_frame.begin(), per_frame.end());
  std::sort(lengths.begin(), lengths.end());
  const int median_features = per_frame[per_frame.size() / 2];
  const int median_length = lengths[lengths.size() / 2];
  std::printf("features per frame: min %d median %d; %zu tracks, median length %d frames, longest %d\n",
              per_frame.front(), median_features, lengths.size(), median_length, lengths.back());
  EXPECT_GE(per_frame.front(), 100);
  EXPECT_GE(median_features, 150);
  // The camera stands: a working tracker keeps most features for the whole 95 frames.
  EXPECT_GE(median_length, 50);
  EXPECT_EQ(lengths.back(), 95);
  EXPECT_EQ(front_end.rejected(), 0u);
}

TEST(EurocReal, NoFalseMotionWhileTheMavStands) {
  SKIP_WITHOUT_SLICE();
  auto source = std::make_unique<UntilSource>(licd::recording::open_replay_source(kSlice), kLastImageNs);
  const licd::estimator::EstimatorConfig config = euroc_config(*source);
  licd::pipeline::RecordingPipeline pipeline(config, std::move(source));
  std::vector<licd::estimator::PoseEstimate> poses;
  std::uint64_t visual_updates = 0;
  pipeline.run([&](const licd::estimator::FeedResult& r) {
    for (const auto& u : r.updates) poses.push_back(u);
    visual_updates += r.visual.size();
  });
  ASSERT_TRUE(pipeline.estimator().initialized());
  ASSERT_GE(poses.size(), 40u);
  EXPECT_GE(visual_updates, 40u);  // the camera did update the filter
  double max_dp = 0, max_dtheta = 0;
  for (const auto& p : poses) {
    max_dp = std::max(max_dp, (p.p_IinG - poses.front().p_IinG).norm());
    max_dtheta = std::max(max_dtheta, Eigen::AngleAxisd(poses.front().R_ItoG.transpose() * p.R_ItoG).angle());
  }
  std::printf("%zu updates over %.2f s: max drift %.2f mm, %.4f deg\n", poses.size(), poses.back().t - poses.front().t,
              1e3 * max_dp, kRadToDeg * max_dtheta);
  EXPECT_LT(max_dp, 0.01);
  EXPECT_LT(kRadToDeg * max_dtheta, 0.2);
}

}  // namespace
