// Camera point measurement model and the MSCKF / SLAM point updates: Jacobians against numerical
// differentiation, the nullspace projection's independence from the landmark, and updates on
// a synthetic window that reduce the clone errors.
#include <cstdio>
#include <random>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "licd/core/estimator/camera_measurement.hpp"
#include "licd/core/estimator/clone_ops.hpp"
#include "licd/core/estimator/point_updates.hpp"
#include "licd/core/estimator/visual_update.hpp"
#include "licd/core/so3.hpp"
#include "test_helpers.hpp"

namespace licd::estimator {
namespace {

SensorCalibration make_camera(std::mt19937& rng) {
  SensorCalibration cam;
  // Camera looking along the IMU x axis, slightly rotated and offset.
  Eigen::Matrix3d R_CtoI_nominal;
  R_CtoI_nominal << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  cam.R_StoI = R_CtoI_nominal * so3::exp(test::random_vector(rng, 0.05));
  cam.p_IinS = test::random_vector(rng, 0.1);
  cam.dt_StoI = 0.003;
  return cam;
}

TEST(CameraModelJacobians, MatchNumericalDifferentiation) {
  std::mt19937 rng(41);
  for (int trial = 0; trial < 10; ++trial) {
    const SensorCalibration cam = make_camera(rng);
    const Pose clone{so3::exp(test::random_vector(rng, 0.3)), test::random_vector(rng, 1.0)};
    const Eigen::Vector3d w = test::random_vector(rng, 1.0), v = test::random_vector(rng, 2.0);
    // A feature ~5 m in front of the camera.
    const CameraPoseInG C = camera_pose(clone, cam);
    const Eigen::Vector3d p_FinG =
        C.R_CtoG * (Eigen::Vector3d(0.3, -0.2, 5.0) + test::random_vector(rng, 0.5)) + C.p_CinG;
    const PointProjection J = project_point(p_FinG, clone, w, v, cam);
    ASSERT_GT(J.depth, 0.0);
    // Error vector: [p_FinG(3), clone theta(3), clone p(3), R_CtoI(3), p_IinC(3), dt(1)].
    auto f = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
      SensorCalibration c = cam;
      c.R_StoI = test::perturb(cam.R_StoI, d.segment<3>(9));
      c.p_IinS = cam.p_IinS + d.segment<3>(12);
      Pose pose{test::perturb(clone.R_ItoG, d.segment<3>(3)), clone.p_IinG + d.segment<3>(6)};
      // A time-offset error moves the true camera pose along the trajectory.
      pose.R_ItoG = pose.R_ItoG * so3::exp(w * d(15));
      pose.p_IinG += v * d(15);
      return project_point(p_FinG + d.head<3>(), pose, w, v, c).uv;
    };
    const Eigen::MatrixXd Jn = test::numerical_jacobian(f, 16);
    EXPECT_LT((Jn.leftCols(3) - J.d_p_FinG).norm(), 1e-7);
    EXPECT_LT((Jn.middleCols(3, 6) - J.d_clone).norm(), 1e-7);
    EXPECT_LT((Jn.middleCols(9, 3) - J.d_R_CtoI).norm(), 1e-7);
    EXPECT_LT((Jn.middleCols(12, 3) - J.d_p_IinC).norm(), 1e-7);
    EXPECT_LT((Jn.col(15) - J.d_dt).norm(), 1e-7);
  }
}

// A window of camera clones moving sideways past a field of landmarks, with the true poses kept.
struct Scenario {
  State state;
  std::vector<Pose> truth;
  std::vector<Eigen::Vector3d> landmarks;
  FeatureDatabase db;
};

Scenario make_scenario(std::mt19937& rng, int clones, double pose_sigma, bool online_calib) {
  Scenario sc;
  State& s = sc.state;
  s.camera_calib = make_camera(rng);
  int n = kImuErrorSize;
  if (online_calib) {
    s.camera_calib.rotation = {n, 3};
    s.camera_calib.translation = {n + 3, 3};
    s.camera_calib.time_offset = {n + 6, 1};
    n += 7;
  }
  s.P = Eigen::MatrixXd::Identity(n, n) * 1e-8;
  std::normal_distribution<double> g(0.0, 1.0);
  for (int k = 0; k < clones; ++k) {
    const Pose truth{so3::exp(Eigen::Vector3d(0.0, 0.0, 0.03 * k)),
                     Eigen::Vector3d(0.0, 0.25 * k, 0.02 * k)};
    sc.truth.push_back(truth);
    s.imu.R_ItoG = truth.R_ItoG;
    s.imu.p_IinG = truth.p_IinG;
    s.imu_fej = s.imu;
    s.time = 0.1 * k + s.camera_calib.dt_StoI;
    augment_clone(s, s.camera_clones, s.camera_calib, 0.1 * k, Eigen::Vector3d::Zero(),
                  TimeOffsetModel::kCloneJacobian);
  }
  // Independent pose uncertainty per clone (rotation: pose_sigma / 10 rad, position:
  // pose_sigma m); estimates drawn from it.
  Eigen::Matrix<double, 6, 1> sigma;
  sigma << Eigen::Vector3d::Constant(0.1 * pose_sigma), Eigen::Vector3d::Constant(pose_sigma);
  for (auto& [t, c] : s.camera_clones) {
    s.P.block(c.var.index, c.var.index, 6, 6) = sigma.array().square().matrix().asDiagonal();
    Eigen::Matrix<double, 6, 1> e;
    for (int i = 0; i < 6; ++i) e(i) = g(rng) * sigma(i);
    c.pose.R_ItoG = c.pose.R_ItoG * so3::exp(e.head<3>());
    c.pose.p_IinG += e.tail<3>();
    c.pose_fej = c.pose;
  }
  // Landmarks 4-8 m ahead (along +x of G, where the camera looks).
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int j = 0; j < 40; ++j) {
    sc.landmarks.emplace_back(6.0 + 2.0 * u(rng), 1.0 + 2.5 * u(rng), 1.5 * u(rng));
  }
  for (std::size_t j = 0; j < sc.landmarks.size(); ++j) {
    for (int k = 0; k < clones; ++k) {
      const PointProjection p =
          project_point(sc.landmarks[j], sc.truth[static_cast<std::size_t>(k)],
                        Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), s.camera_calib);
      FeatureObservation obs;
      obs.t = 0.1 * k;
      obs.uv_norm = p.uv + Eigen::Vector2d(g(rng), g(rng)) / 460.0;
      sc.db.add(j, obs);
    }
  }
  return sc;
}

// Mean error of the clone positions relative to the first clone: the camera observes relative
// motion; the common offset of the window is unobservable.
double mean_relative_position_error(const Scenario& sc) {
  const Eigen::Vector3d e0 = sc.state.camera_clones.begin()->second.pose.p_IinG - sc.truth[0].p_IinG;
  double e = 0.0;
  int k = 0;
  for (const auto& [t, c] : sc.state.camera_clones) {
    e += (c.pose.p_IinG - sc.truth[static_cast<std::size_t>(k++)].p_IinG - e0).norm();
  }
  return e / (k - 1);
}

TEST(MsckfProjection, ResidualIsIndependentOfTheLandmark) {
  std::mt19937 rng(42);
  Scenario sc = make_scenario(rng, 6, 0.0, true);
  const FeatureTrack& track = *sc.db.find(3);
  MeasurementOptions opt;
  opt.use_fej = false;
  // Projections of the exact-state residual for landmark estimates off by up to 5 cm:
  // the Jacobian's left nullspace annihilates the landmark error to first order.
  for (double offset : {0.0, 0.01, 0.05}) {
    const Eigen::Vector3d f_hat = sc.landmarks[3] + Eigen::Vector3d(offset, -offset, offset);
    auto lin = linearize_track(sc.state, track, f_hat, f_hat, opt);
    ASSERT_TRUE(lin.has_value());
    Eigen::MatrixXd H_x = lin->H_x.H;
    Eigen::VectorXd r = lin->r;
    Eigen::MatrixXd H_f_proj = lin->H_f;
    Eigen::VectorXd unprojected = r;
    ASSERT_TRUE(nullspace_project(lin->H_f, H_x, r));
    EXPECT_EQ(r.size(), 2 * 6 - 3);
    // N^T H_f == 0 for the model's own Jacobian.
    Eigen::MatrixXd dummy = H_f_proj;
    Eigen::VectorXd zero = Eigen::VectorXd::Zero(H_f_proj.rows());
    ASSERT_TRUE(nullspace_project(lin->H_f, dummy, zero));
    EXPECT_LT(dummy.norm(), 1e-9 * lin->H_f.norm());
    if (offset > 0.0) {
      // Whitened units: the landmark error shows in the raw residual, not in the projected one.
      EXPECT_GT(unprojected.norm(), 1.0);
      EXPECT_LT(r.norm(), 3.0 * std::sqrt(static_cast<double>(r.size())) + 0.05 * unprojected.norm());
    }
  }
}

TEST(MsckfUpdate, ReducesCloneErrors) {
  std::mt19937 rng(43);
  Scenario sc = make_scenario(rng, 8, 0.02, false);
  const double before = mean_relative_position_error(sc);
  std::vector<const FeatureTrack*> tracks;
  for (const auto& [id, t] : sc.db.tracks()) tracks.push_back(&t);
  PointUpdateOptions opt;
  opt.measurement.use_fej = false;
  const PointUpdateStats stats = msckf_update(sc.state, tracks, opt);
  const double after = mean_relative_position_error(sc);
  EXPECT_EQ(stats.candidates, 40) << stats.rejected_triangulation << " " << stats.rejected_chi2;
  EXPECT_GE(stats.used, 36) << stats.rejected_triangulation << " " << stats.rejected_chi2;  // 95% gate
  // Without IMU constraints the scale along the baseline rests on the clone priors, so the
  // camera alone removes only part of the relative error.
  EXPECT_LT(after, 0.7 * before) << before << " -> " << after;
  EXPECT_TRUE(sc.state.is_finite());
  // Relative motion is what the camera sees: the covariance shrank.
  const Clone& last = sc.state.camera_clones.rbegin()->second;
  EXPECT_LT(sc.state.P(last.var.index + 3, last.var.index + 3), 0.02 * 0.02);
}

// Clone errors of 5 cm / 0.3 degrees: the update's first correction is large, so it is
// relinearized (at most max_iterations times) and ends no worse than one EKF update (here
// without an IMU to tie the clones together; the corridor's start-up in docs/lidar.md is the
// case it is for); small errors take one plain EKF update.
TEST(MsckfUpdate, IteratesWhenTheCorrectionIsLarge) {
  double plain = 0.0, iterated = 0.0;
  int runs = 0, iterating = 0;
  for (unsigned seed = 60; seed < 70; ++seed) {
    std::mt19937 rng(seed);
    const Scenario start = make_scenario(rng, 8, 0.05, false);
    std::vector<const FeatureTrack*> tracks;
    for (const auto& [id, t] : start.db.tracks()) tracks.push_back(&t);
    PointUpdateOptions once;
    once.max_iterations = 1;
    Scenario a = start;
    if (msckf_update(a.state, tracks, once).iterations == 0) continue;  // nothing triangulated
    Scenario b = start;
    const PointUpdateStats stats = msckf_update(b.state, tracks, PointUpdateOptions{});
    EXPECT_LE(stats.iterations, PointUpdateOptions{}.max_iterations);
    EXPECT_TRUE(b.state.is_finite());
    iterating += stats.iterations > 1 ? 1 : 0;
    plain += mean_relative_position_error(a);
    iterated += mean_relative_position_error(b);
    ++runs;
  }
  std::printf("%d updates, %d iterated; relative clone error: plain %.4f m, iterated %.4f m\n", runs,
              iterating, plain / runs, iterated / runs);
  ASSERT_GE(runs, 3);
  EXPECT_GE(iterating, runs / 2);
  EXPECT_LT(iterated, 1.05 * plain);
  std::mt19937 rng(55);
  Scenario small = make_scenario(rng, 8, 0.002, false);
  std::vector<const FeatureTrack*> tracks;
  for (const auto& [id, t] : small.db.tracks()) tracks.push_back(&t);
  EXPECT_EQ(msckf_update(small.state, tracks, PointUpdateOptions{}).iterations, 1);
}

// Full-state Jacobian of a SLAM point's whitened residuals (as slam_update stacks them: the
// track's H_x plus H_f on the point's variable) against numerical differentiation through
// apply_correction, with online extrinsics and time offset, for both time-offset models.
TEST(SlamPoints, StateJacobianMatchesNumericalDifferentiation) {
  for (TimeOffsetModel model : {TimeOffsetModel::kCloneJacobian, TimeOffsetModel::kFeatureVelocity}) {
    std::mt19937 rng(45);
    Scenario sc = make_scenario(rng, 6, 0.01, true);
    for (auto& [t, c] : sc.state.camera_clones) {  // motion at cloning, for the velocity model
      c.w_inI = test::random_vector(rng, 0.5);
      c.v_IinG = test::random_vector(rng, 1.0);
    }
    PointUpdateOptions opt;
    opt.measurement.use_fej = false;
    opt.measurement.time_offset_model = model;
    ASSERT_TRUE(initialize_slam_point(sc.state, 7, *sc.db.find(7), opt));
    const FeatureTrack& track = *sc.db.find(7);
    const PointLandmark& point = sc.state.slam_points.at(7);
    const auto lin = linearize_track(sc.state, track, point.p_FinG, point.p_FinG, opt.measurement);
    ASSERT_TRUE(lin.has_value());
    const int n = sc.state.dimension();
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(lin->r.size(), n);
    int col = 0;
    for (const VarBlock& v : lin->H_x.vars) {
      H.middleCols(v.index, v.size) += lin->H_x.H.middleCols(col, v.size);
      col += v.size;
    }
    H.middleCols(point.var.index, 3) += lin->H_f;
    EXPECT_NE(H.col(sc.state.camera_calib.time_offset.index).norm() > 0.0,
              model == TimeOffsetModel::kCloneJacobian);  // clone model: dt enters via the clones
    auto residual = [&](const Eigen::VectorXd& dx) -> Eigen::VectorXd {
      State s = sc.state;
      apply_correction(s, dx);
      const PointLandmark& p = s.slam_points.at(7);
      return linearize_track(s, track, p.p_FinG, p.p_FinG, opt.measurement)->r;
    };
    // r = z - h(x): dr/dx = -H.
    const Eigen::MatrixXd Jn = test::numerical_jacobian(residual, n);
    EXPECT_LT((Jn + H).norm(), 1e-5 * H.norm()) << "model " << static_cast<int>(model);
  }
}

TEST(SlamPoints, InsertionGivesAccurateLandmarkWithCrossCovarianceThenUpdates) {
  std::mt19937 rng(44);
  Scenario sc = make_scenario(rng, 8, 0.01, false);
  PointUpdateOptions opt;
  opt.measurement.use_fej = false;
  const int n0 = sc.state.dimension();
  ASSERT_TRUE(initialize_slam_point(sc.state, 5, *sc.db.find(5), opt));
  ASSERT_EQ(sc.state.dimension(), n0 + 3);
  const PointLandmark& p = sc.state.slam_points.at(5);
  const Eigen::Matrix3d P_ff = sc.state.P.block(p.var.index, p.var.index, 3, 3);
  const Eigen::Vector3d err = p.p_FinG - sc.landmarks[5];
  // Consistent: error within 4 sigma (NEES of 3 dof well below 4^2 * 3).
  EXPECT_LT(err.dot(P_ff.ldlt().solve(err)), 48.0) << err.transpose();
  EXPECT_GT(sc.state.P.block(p.var.index, 0, 3, n0).norm(), 0.0);  // correlated with clones
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(sc.state.P);
  EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-12);
  // A SLAM update with the newest frame's observations.
  const PointUpdateStats s = slam_update(sc.state, sc.db, 0.1 * 7, opt);
  EXPECT_EQ(s.candidates, 1);
  EXPECT_EQ(s.used, 1);
  EXPECT_TRUE(sc.state.is_finite());
}

// A SLAM point lives for max_slam_updates updates (KLT drift, docs/vio-tuning.md): then it is
// marginalized, its observations leave the database, and the feature's next observation starts
// a new track (never re-using the observations the point consumed).
TEST(SlamPoints, RetiredAfterMaxUpdatesAndTheirTrackRestarts) {
  std::mt19937 rng(46);
  Scenario sc = make_scenario(rng, 8, 0.01, false);
  VisualUpdateOptions opt;
  opt.points.measurement.use_fej = false;
  opt.max_clones = 8;  // window not over-full: no MSCKF candidates, no new SLAM points
  opt.max_slam_updates = 3;
  const int n0 = sc.state.dimension();
  ASSERT_TRUE(initialize_slam_point(sc.state, 5, *sc.db.find(5), opt.points));
  sc.state.slam_points.at(5).updates = 1;
  const double t_last = 0.1 * 7;  // the newest clone's key
  VisualUpdateStats st = visual_update(sc.state, sc.db, t_last, opt);
  EXPECT_EQ(st.slam.used, 1);
  EXPECT_EQ(st.slam_retired, 0);
  ASSERT_EQ(sc.state.slam_points.count(5), 1u);
  EXPECT_EQ(sc.state.slam_points.at(5).updates, 2);
  // The same frame again (the bookkeeping is under test, not the estimate): third update.
  st = visual_update(sc.state, sc.db, t_last, opt);
  EXPECT_EQ(st.slam.used, 1);
  EXPECT_EQ(st.slam_retired, 1);
  EXPECT_EQ(st.slam_lost, 1);
  EXPECT_EQ(sc.state.slam_points.count(5), 0u);
  EXPECT_EQ(sc.state.dimension(), n0);
  EXPECT_EQ(sc.db.find(5), nullptr);
  EXPECT_TRUE(sc.state.is_finite());
  FeatureObservation next;
  next.t = 0.1 * 8;
  ASSERT_TRUE(sc.db.add(5, next));
  EXPECT_EQ(sc.db.find(5)->size(), 1u);
}

// A SLAM point whose observation fails the chi-square gate is retired at once: its track no
// longer follows one fixed point (a KLT slide, an occlusion edge), and keeping the point would
// let the next, equally wrong observations drag it and the poses (V1_01 seed 8,
// docs/vio-tuning.md). An honest observation keeps it.
TEST(SlamPoints, RetiredWhenAnObservationFailsTheGate) {
  std::mt19937 rng(47);
  Scenario sc = make_scenario(rng, 8, 0.01, false);
  VisualUpdateOptions opt;
  opt.points.measurement.use_fej = false;
  opt.max_clones = 8;  // window not over-full: no MSCKF candidates, no new SLAM points
  const int n0 = sc.state.dimension();
  ASSERT_TRUE(initialize_slam_point(sc.state, 5, *sc.db.find(5), opt.points));
  const double t_last = 0.1 * 7;  // the newest clone's key
  const auto copy_of_track5 = [&](double shift_px) {
    FeatureDatabase db;
    for (FeatureObservation obs : sc.db.find(5)->observations) {
      if (obs.t == t_last) obs.uv_norm.x() += shift_px / 460.0;
      EXPECT_TRUE(db.add(5, obs));
    }
    return db;
  };
  FeatureDatabase honest = copy_of_track5(0.0);
  VisualUpdateStats st = visual_update(sc.state, honest, t_last, opt);
  EXPECT_EQ(st.slam.used, 1);
  EXPECT_EQ(st.slam_lost, 0);
  ASSERT_EQ(sc.state.slam_points.count(5), 1u);
  EXPECT_FALSE(sc.state.slam_points.at(5).failed_gate);

  FeatureDatabase slid = copy_of_track5(25.0);  // 25 px off: far outside 95 % of 1 px noise
  st = visual_update(sc.state, slid, t_last, opt);
  EXPECT_EQ(st.slam.used, 0);
  EXPECT_EQ(st.slam.rejected_chi2, 1);
  EXPECT_EQ(st.slam_retired, 1);
  EXPECT_EQ(st.slam_lost, 1);
  EXPECT_EQ(sc.state.slam_points.count(5), 0u);
  EXPECT_EQ(sc.state.dimension(), n0);
  EXPECT_EQ(slid.find(5), nullptr);  // the feature's next observation starts a new track
  EXPECT_TRUE(sc.state.is_finite());
}

}  // namespace
}  // namespace licd::estimator
