// The Estimator facade with the LiDAR pipeline (issue 5, "Fusion"): IMU + simulated VLP-16
// sweeps of a box room along the synthetic trajectory, camera off. Sweeps wait for IMU data,
// are processed in time order and update the filter; the pose error stays small. Plus the
// diagnostics of sweeps before initialization and in the past.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "../lidar/lidar_sim.hpp"
#include "licd/core/estimator/estimator.hpp"
#include "licd/core/so3.hpp"
#include "synthetic_world.hpp"

namespace licd::estimator {
namespace {

// The synthetic world's trajectory seen through the sweep generator's Motion interface.
struct WorldMotion {
  const test::SyntheticWorld* world;
  Pose at(double t) const { return {world->R_ItoG(t), world->p_IinG(t)}; }
};

// A box around the synthetic trajectory (which stays within ~2.5 m of the origin).
std::vector<lidar::sim::Plane> box_room() {
  return {{{0, 0, 1}, -1.5}, {{0, 0, 1}, 2.5}, {{1, 0, 0}, -7.0}, {{1, 0, 0}, 6.0},
          {{0, 1, 0}, -5.0}, {{0, 1, 0}, 6.5}};
}

EstimatorConfig lidar_config(const SensorCalibration& calib) {
  EstimatorConfig c;
  c.camera.enabled = false;
  c.lidar.enabled = true;
  c.lidar.point_noise_m = 0.02;
  c.lidar.calibration.R_StoI = calib.R_StoI;
  c.lidar.calibration.p_IinS = calib.p_IinS;
  c.lidar.calibration.dt_StoI = calib.dt_StoI;
  return c;
}

struct LidarRun {
  int visual_updates = 0;
  int lidar_updates = 0, msckf_planes = 0, slam_planes_used = 0;
  double sum_sq_pos = 0.0, sum_sq_rot = 0.0, sum_nees_pos = 0.0;
  int count = 0;
  bool finite = true;
};

void accumulate(const FeedResult& res, const test::SyntheticWorld& world, LidarRun& r) {
  r.visual_updates += static_cast<int>(res.visual.size());
  for (const lidar::LidarUpdateStats& st : res.lidar) {
    r.lidar_updates += st.processed ? 1 : 0;
    r.msckf_planes += st.msckf_planes;
    r.slam_planes_used += st.slam_planes_used;
  }
  for (const PoseEstimate& e : res.updates) {
    const Eigen::Vector3d dp = world.p_IinG(e.t) - e.p_IinG;
    const Eigen::Vector3d dth = so3::log(e.R_ItoG.transpose() * world.R_ItoG(e.t));
    r.finite = r.finite && e.p_IinG.allFinite() && e.covariance.allFinite();
    r.sum_sq_pos += dp.squaredNorm();
    r.sum_sq_rot += dth.squaredNorm();
    r.sum_nees_pos += dp.dot(e.covariance.bottomRightCorner<3, 3>().ldlt().solve(dp));
    ++r.count;
  }
}

// Sensor outages inside [from, to): no sweeps (LiDAR unplugged), frames without features (dark).
struct Outages {
  double lidar_from = -1, lidar_to = -1, camera_from = -1, camera_to = -1;
};

// with_camera: camera frames at 10 Hz too, and sweeps delivered as the driver does, after their
// last firing (so camera frames inside a sweep arrive before it).
LidarRun run(Estimator& est, double duration, unsigned seed, bool with_camera = false,
             const Outages& out = {}, double score_from = 0.0) {
  std::mt19937 rng(seed);
  test::SyntheticWorld world(rng);
  const WorldMotion motion{&world};
  const lidar::sim::Extrinsics truth;
  const std::vector<lidar::sim::Plane> planes = box_room();
  lidar::sim::SweepOptions so;
  so.azimuth_steps = 900;  // 0.4 degree: half the points, keeps the test short
  so.range_noise_m = 0.01;
  const ImuNoise noise;
  const Eigen::Vector3d b_g(0.002, -0.001, 0.0015), b_a(0.02, -0.01, 0.015);
  const double imu_rate = 200.0;
  LidarRun r;
  int next_sweep = 0, next_frame = 0;
  const double sweep_delivery_s = with_camera ? 0.105 : 0.0;
  for (int k = 0; k <= static_cast<int>(duration * imu_rate); ++k) {
    const double t = k / imu_rate;
    // Ready sweeps are processed when the IMU reaches their end: results come from feed_imu.
    std::vector<FeedResult> results{est.feed_imu(world.imu(t, noise, imu_rate, rng, b_g, b_a))};
    // LiDAR stamps are t_imu - dt_LtoI; a sweep is fed as soon as it starts (it must wait).
    const double t_lidar = 0.05 + 0.1 * next_sweep;
    if (t_lidar + truth.calib.dt_StoI + sweep_delivery_s <= t) {
      ++next_sweep;
      if (t_lidar < out.lidar_from || t_lidar >= out.lidar_to)
        results.push_back(est.feed_lidar(lidar::sim::sweep(planes, motion, truth.calib, t_lidar, rng, so)));
    }
    const double t_cam = 0.013 + 0.1 * next_frame;
    if (with_camera && t_cam <= t) {
      ++next_frame;
      FeatureFrame frame = world.frame(t_cam, 1.0, rng);
      if (t_cam >= out.camera_from && t_cam < out.camera_to) frame.features.clear();  // dark
      results.push_back(est.feed_camera(frame));
    }
    for (const FeedResult& res : results) {
      if (t >= score_from) accumulate(res, world, r);
    }
  }
  return r;
}

TEST(EstimatorLidar, SweepsUpdateTheFilterAndKeepTheErrorSmall) {
  const lidar::sim::Extrinsics truth;
  Estimator est(lidar_config(truth.calib));
  const LidarRun r = run(est, 12.0, 11);
  ASSERT_TRUE(est.initialized());
  ASSERT_GT(r.count, 0);
  const double rmse_pos = std::sqrt(r.sum_sq_pos / r.count);
  const double rmse_rot = std::sqrt(r.sum_sq_rot / r.count);
  std::printf("LI synthetic room 12 s: %d lidar updates, %d MSCKF planes, %d SLAM plane uses, "
              "RMSE %.4f m %.3f deg, NEES pos %.2f\n",
              r.lidar_updates, r.msckf_planes, r.slam_planes_used, rmse_pos,
              rmse_rot * 180.0 / M_PI, r.sum_nees_pos / r.count);
  EXPECT_TRUE(r.finite);
  // ~10 s after initialization at 10 Hz.
  EXPECT_GT(r.lidar_updates, 80);
  EXPECT_GT(r.msckf_planes, 100);
  EXPECT_GT(r.slam_planes_used, 0);
  EXPECT_LT(rmse_pos, 0.05);  // measured 0.014 m (seed 11)
  EXPECT_LT(rmse_rot, 0.02);
  EXPECT_LE(est.state().lidar_clones.size(), 8u);
  EXPECT_EQ(est.diagnostic_count(Diagnostic::kNumericalFailure), 0u);
  EXPECT_EQ(est.diagnostic_count(Diagnostic::kSweepNoImu), 0u);
  // LiDAR-IMU calibration is estimated.
  EXPECT_TRUE(est.state().lidar_calib.rotation.active());
  EXPECT_TRUE(est.state().lidar_calib.time_offset.active());
}

// Fusion: the LiDAR unplugged for 3 s (IMU only) and back; then with the camera, the camera dark
// for 3 s while the LiDAR carries on, and the LiDAR out while the camera carries on.
TEST(EstimatorLidar, FilterCarriesOnThroughSensorOutages) {
  const lidar::sim::Extrinsics truth;
  {
    Estimator est(lidar_config(truth.calib));
    Outages out;
    out.lidar_from = 4.0;
    out.lidar_to = 7.0;
    const LidarRun after = run(est, 12.0, 11, false, out, 7.5);
    ASSERT_GT(after.count, 0);
    const double rmse_pos = std::sqrt(after.sum_sq_pos / after.count);
    std::printf("LI, LiDAR out 4-7 s: %d updates after it, RMSE %.4f m\n", after.lidar_updates, rmse_pos);
    EXPECT_TRUE(after.finite);
    EXPECT_GT(after.lidar_updates, 35);  // the sweeps after the outage are processed
    EXPECT_LT(rmse_pos, 0.15);
    EXPECT_EQ(est.diagnostic_count(Diagnostic::kNumericalFailure), 0u);
    EXPECT_LE(est.state().lidar_clones.size(), 8u);
  }
  {
    EstimatorConfig c = lidar_config(truth.calib);
    c.camera.enabled = true;
    Estimator est(c);
    Outages out;
    out.camera_from = 3.0;
    out.camera_to = 6.0;
    out.lidar_from = 7.0;
    out.lidar_to = 9.0;
    const LidarRun r = run(est, 12.0, 12, true, out);
    ASSERT_GT(r.count, 0);
    const double rmse_pos = std::sqrt(r.sum_sq_pos / r.count);
    std::printf("LIC, camera dark 3-6 s, LiDAR out 7-9 s: %d visual, %d LiDAR updates, RMSE %.4f m\n",
                r.visual_updates, r.lidar_updates, rmse_pos);
    EXPECT_TRUE(r.finite);
    EXPECT_GT(r.visual_updates, 50);
    EXPECT_GT(r.lidar_updates, 60);
    EXPECT_LT(rmse_pos, 0.1);
    EXPECT_EQ(est.diagnostic_count(Diagnostic::kNumericalFailure), 0u);
  }
}

TEST(EstimatorLidar, CameraFramesAndLateSweepsAreInterleavedInTimeOrder) {
  const lidar::sim::Extrinsics truth;
  EstimatorConfig c = lidar_config(truth.calib);
  c.camera.enabled = true;
  c.camera.focal_length_px = 458.0;
  c.camera.calibration.R_StoI << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  c.camera.calibration.p_IinS = Eigen::Vector3d(0.02, -0.01, 0.05);
  Estimator est(c);
  const LidarRun r = run(est, 10.0, 5, true);
  const double rmse_pos = std::sqrt(r.sum_sq_pos / std::max(1, r.count));
  std::printf("LIC synthetic room 10 s: %d lidar, %d visual updates, RMSE %.4f m\n", r.lidar_updates,
              r.visual_updates, rmse_pos);
  // Sweeps arrive 0.1 s after their start, behind the frames inside them: none may be dropped.
  EXPECT_EQ(est.diagnostic_count(Diagnostic::kSweepInPast), 0u);
  EXPECT_EQ(est.diagnostic_count(Diagnostic::kFrameInPast), 0u);
  EXPECT_GT(r.lidar_updates, 60);
  EXPECT_GT(r.visual_updates, 60);
  EXPECT_TRUE(r.finite);
  EXPECT_LT(rmse_pos, 0.05);
}

TEST(EstimatorLidar, SweepsBeforeInitAndInThePastAreCountedAndDropped) {
  const lidar::sim::Extrinsics truth;
  Estimator est(lidar_config(truth.calib));
  LidarSweep sweep;
  sweep.stamp.host_ns = seconds_to_nanoseconds(0.5);
  const FeedResult before = est.feed_lidar(sweep);
  ASSERT_EQ(before.diagnostics.size(), 1u);
  EXPECT_EQ(before.diagnostics[0], Diagnostic::kSweepBeforeInit);
  run(est, 4.0, 3);
  ASSERT_TRUE(est.initialized());
  const FeedResult past = est.feed_lidar(sweep);  // 0.5 s: long before the filter time
  ASSERT_EQ(past.diagnostics.size(), 1u);
  EXPECT_EQ(past.diagnostics[0], Diagnostic::kSweepInPast);
  EXPECT_TRUE(past.updates.empty());
  EXPECT_TRUE(est.state().is_finite());
}

TEST(EstimatorLidar, DisabledLidarIgnoresSweeps) {
  EstimatorConfig c;
  c.lidar.enabled = false;
  Estimator est(c);
  LidarSweep sweep;
  sweep.stamp.host_ns = seconds_to_nanoseconds(0.5);
  EXPECT_TRUE(est.feed_lidar(sweep).diagnostics.empty());
  EXPECT_EQ(est.diagnostic_count(Diagnostic::kSweepBeforeInit), 0u);
}

}  // namespace
}  // namespace licd::estimator
