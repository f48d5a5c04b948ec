// EKF update machinery: nullspace projection, compression, chi-square gating and the update
// itself against the information-form solution.
#include <random>

#include <gtest/gtest.h>

#include "licd/core/estimator/ekf_update.hpp"
#include "licd/core/so3.hpp"
#include "test_helpers.hpp"

namespace licd::estimator {
namespace {

Eigen::MatrixXd random_matrix(std::mt19937& rng, int r, int c) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd M(r, c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) M(i, j) = g(rng);
  return M;
}

TEST(Update, NullspaceProjectionRemovesTheLandmark) {
  std::mt19937 rng(21);
  const Eigen::MatrixXd H_f = random_matrix(rng, 10, 3);
  const Eigen::MatrixXd H_x0 = random_matrix(rng, 10, 12);
  const Eigen::VectorXd dx = random_matrix(rng, 12, 1);
  Eigen::VectorXd projected_first;
  for (int k = 0; k < 3; ++k) {
    const Eigen::VectorXd df = random_matrix(rng, 3, 1) * (k + 1);
    Eigen::MatrixXd H_x = H_x0;
    Eigen::VectorXd r = H_x0 * dx + H_f * df;
    ASSERT_TRUE(nullspace_project(H_f, H_x, r));
    ASSERT_EQ(r.size(), 7);
    EXPECT_LT((r - H_x * dx).norm(), 1e-12);  // r' = H_x' dx: no landmark left
    if (k == 0) projected_first = r;
    EXPECT_LT((r - projected_first).norm(), 1e-12);
  }
  Eigen::MatrixXd H_small = random_matrix(rng, 3, 4);
  Eigen::VectorXd r_small = Eigen::VectorXd::Zero(3);
  EXPECT_FALSE(nullspace_project(random_matrix(rng, 3, 3), H_small, r_small));
}

TEST(Update, CompressionKeepsTheInformation) {
  std::mt19937 rng(22);
  Eigen::MatrixXd H = random_matrix(rng, 400, 9);  // tall: the Cholesky path
  Eigen::VectorXd r = random_matrix(rng, 400, 1);
  const Eigen::MatrixXd info = H.transpose() * H;
  const Eigen::VectorXd b = H.transpose() * r;
  compress(H, r);
  ASSERT_EQ(H.rows(), 9);
  EXPECT_TRUE((H.transpose() * H).isApprox(info, 1e-10));
  EXPECT_TRUE((H.transpose() * r).isApprox(b, 1e-10));
}

TEST(Update, CompressionOfRankDeficientSystemsFallsBackToQr) {
  std::mt19937 rng(25);
  Eigen::MatrixXd H = random_matrix(rng, 60, 6);
  H.col(5) = H.col(4);  // unobservable combination
  Eigen::VectorXd r = random_matrix(rng, 60, 1);
  const Eigen::MatrixXd info = H.transpose() * H;
  const Eigen::VectorXd b = H.transpose() * r;
  compress(H, r);
  ASSERT_EQ(H.rows(), 6);
  EXPECT_TRUE(H.allFinite() && r.allFinite());
  EXPECT_TRUE((H.transpose() * H).isApprox(info, 1e-10));
  EXPECT_TRUE((H.transpose() * r).isApprox(b, 1e-10));
}

// A state with every kind of variable: IMU, both calibrations, clones of both sensors, a SLAM
// point and a SLAM plane.
State full_state(std::mt19937& rng) {
  State s;
  int n = kImuErrorSize;
  for (SensorCalibration* c : {&s.camera_calib, &s.lidar_calib}) {
    c->R_StoI = so3::exp(test::random_vector(rng, 1.0));
    c->p_IinS = test::random_vector(rng, 0.1);
    c->rotation = {n, 3};
    c->translation = {n + 3, 3};
    c->time_offset = {n + 6, 1};
    n += 7;
  }
  for (CloneMap* clones : {&s.camera_clones, &s.lidar_clones}) {
    for (double t : {0.1, 0.2}) {
      Clone c;
      c.pose = {so3::exp(test::random_vector(rng, 1.0)), test::random_vector(rng, 3.0)};
      c.var = {n, 6};
      n += 6;
      (*clones)[t] = c;
    }
  }
  s.slam_points[7].p_FinG = test::random_vector(rng, 5.0);
  s.slam_points[7].var = {n, 3};
  s.slam_planes[9].pi_inA = Eigen::Vector3d(0.5, -1.0, 2.0);
  s.slam_planes[9].anchor_time = 0.1;
  s.slam_planes[9].var = {n + 3, 3};
  s.P = Eigen::MatrixXd::Identity(n + 6, n + 6);
  s.imu.R_ItoG = so3::exp(test::random_vector(rng, 1.0));
  s.imu.p_IinG = test::random_vector(rng, 3.0);
  return s;
}

TEST(Update, StateDifferenceInvertsTheCorrection) {
  std::mt19937 rng(26);
  const State b = full_state(rng);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd dx = 0.3 * random_matrix(rng, b.dimension(), 1);
    State a = b;
    apply_correction(a, dx);
    EXPECT_LT((state_difference(a, b) - dx).norm(), 1e-9);
    EXPECT_LT(state_difference(b, b).norm(), 1e-12);
  }
}

TEST(Update, IteratedUpdateAtThePriorIsTheEkfUpdate) {
  std::mt19937 rng(27);
  const State prior = full_state(rng);
  LinearizedMeasurement m;
  m.r = random_matrix(rng, 6, 1);
  m.H = {random_matrix(rng, 6, 9), {{kImuPos, 3}, {prior.lidar_clones.begin()->second.var.index, 6}}};
  State ekf = prior, iekf = prior;
  ekf_update(ekf, m);
  iterated_ekf_update(iekf, prior, m);
  EXPECT_LT(state_difference(iekf, ekf).norm(), 1e-12);
  EXPECT_LT((iekf.P - ekf.P).norm(), 1e-12);
  // From a state moved away from the prior by dx, a measurement linear in the state gives the
  // same posterior (Gauss-Newton takes one exact step): r(x) = r(prior) - H (x [-] prior).
  const Eigen::VectorXd dx = 0.05 * random_matrix(rng, prior.dimension(), 1);
  State moved = prior;
  apply_correction(moved, dx);
  LinearizedMeasurement at_moved = m;
  const Eigen::VectorXd diff = state_difference(moved, prior);
  at_moved.r -= m.H.H.leftCols(3) * diff.segment<3>(kImuPos) +
                m.H.H.rightCols(6) * diff.segment<6>(m.H.vars[1].index);
  iterated_ekf_update(moved, prior, at_moved);
  EXPECT_LT(state_difference(moved, ekf).norm(), 1e-9);
}

// The dense innovation form, which the tall path must reproduce: S = H P H^T + I.
struct DenseUpdate {
  double d2;
  Eigen::VectorXd dx;
  Eigen::MatrixXd P;
};
DenseUpdate dense_update(const State& s, const LinearizedMeasurement& m) {
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m.rows(), s.dimension());
  int col = 0;
  for (const VarBlock& v : m.H.vars) {
    H.middleCols(v.index, v.size) = m.H.H.middleCols(col, v.size);
    col += v.size;
  }
  const Eigen::MatrixXd S = H * s.P * H.transpose() + Eigen::MatrixXd::Identity(m.rows(), m.rows());
  const Eigen::MatrixXd K = s.P * H.transpose() * S.inverse();
  return {m.r.dot(S.inverse() * m.r), K * m.r, s.P - K * S * K.transpose()};
}

// Tall measurements (a SLAM plane inserted from hundreds of points) are compressed before the
// innovation covariance is formed: the same chi-square and the same update, well-conditioned
// (Cholesky compression) or rank-deficient (Householder: clone translations an update removed).
TEST(Update, TallMeasurementsGiveTheDenseChiSquareAndUpdate) {
  std::mt19937 rng(28);
  for (const bool rank_deficient : {false, true}) {
    State prior = full_state(rng);
    const Eigen::MatrixXd A = random_matrix(rng, prior.dimension(), prior.dimension());
    prior.P = 0.01 * A * A.transpose() + 0.001 * Eigen::MatrixXd::Identity(prior.dimension(), prior.dimension());
    LinearizedMeasurement m;
    m.r = 3.0 * random_matrix(rng, 200, 1);
    m.H = {random_matrix(rng, 200, 12),
           {{kImuPos, 3}, {prior.lidar_clones.begin()->second.var.index, 6}, {prior.slam_planes.at(9).var.index, 3}}};
    if (rank_deficient) m.H.H.col(5).setZero();
    const DenseUpdate want = dense_update(prior, m);
    EXPECT_NEAR(mahalanobis_squared(prior, m), want.d2, 1e-8 * want.d2) << "rank deficient " << rank_deficient;
    State got = prior;
    ekf_update(got, m);
    const State shifted = [&] {
      State x = prior;
      apply_correction(x, want.dx);
      return x;
    }();
    EXPECT_LT(state_difference(got, shifted).norm(), 1e-9) << "rank deficient " << rank_deficient;
    EXPECT_LT((got.P - want.P).norm(), 1e-9 * want.P.norm()) << "rank deficient " << rank_deficient;
  }
}

TEST(Update, ChiSquareQuantiles) {
  EXPECT_NEAR(chi2_quantile_95(1), 3.8415, 1e-4);
  EXPECT_NEAR(chi2_quantile_95(2), 5.9915, 1e-4);
  EXPECT_NEAR(chi2_quantile_95(10), 18.307, 1e-3);
}

TEST(Update, EkfUpdateMatchesInformationForm) {
  std::mt19937 rng(23);
  State s;
  s.P = test::random_covariance(rng, 21);
  s.camera_calib.rotation = {15, 3};
  s.camera_calib.translation = {18, 3};
  const Eigen::MatrixXd P0 = s.P;
  const State s0 = s;
  // Measurement of the IMU position and the camera translation.
  JacobianBuilder b(4);
  b.add(VarBlock{kImuPos, 3}, 0, random_matrix(rng, 4, 3));
  b.add(s.camera_calib.translation, 0, random_matrix(rng, 4, 3));
  LinearizedMeasurement m{random_matrix(rng, 4, 1), b.build()};
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(4, 21);
  H.middleCols(kImuPos, 3) = m.H.H.leftCols(3);
  H.middleCols(18, 3) = m.H.H.rightCols(3);
  const Eigen::MatrixXd P_post =
      (P0.inverse() + H.transpose() * H).inverse();
  const Eigen::VectorXd dx = P_post * H.transpose() * m.r;
  ekf_update(s, m);
  EXPECT_TRUE(s.P.isApprox(P_post, 1e-9));
  EXPECT_TRUE((s.imu.p_IinG - s0.imu.p_IinG).isApprox(dx.segment<3>(kImuPos), 1e-9));
  EXPECT_TRUE((s.camera_calib.p_IinS - s0.camera_calib.p_IinS).isApprox(dx.segment<3>(18), 1e-9));
  EXPECT_TRUE(so3::log(s.imu.R_ItoG).isApprox(dx.segment<3>(kImuTheta), 1e-6));
  EXPECT_TRUE(so3::log(s.camera_calib.R_StoI).isApprox(dx.segment<3>(15), 1e-6));
}

TEST(Update, GatingRejectsOutliersAndStacksSparseParts) {
  std::mt19937 rng(24);
  State s;
  s.P = Eigen::MatrixXd::Identity(15, 15) * 1e-4;
  JacobianBuilder b(3);
  b.add(VarBlock{kImuPos, 3}, 0, Eigen::Matrix3d::Identity() * 100.0);  // whitened: sigma 1 cm
  LinearizedMeasurement good{Eigen::Vector3d(0.5, -0.3, 0.2), b.build()};
  LinearizedMeasurement bad{Eigen::Vector3d(30.0, 0.0, 0.0), b.build()};
  EXPECT_TRUE(passes_chi2(s, good));
  EXPECT_FALSE(passes_chi2(s, bad));
  JacobianBuilder b2(2);
  b2.add(VarBlock{kImuVel, 3}, 0, random_matrix(rng, 2, 3));
  const LinearizedMeasurement both = stack({good, LinearizedMeasurement{Eigen::Vector2d(1, 2), b2.build()}});
  EXPECT_EQ(both.rows(), 5);
  EXPECT_EQ(both.H.cols(), 6);
  EXPECT_DOUBLE_EQ(both.H.H(0, 0), 100.0);
  EXPECT_DOUBLE_EQ(both.H.H(3, 0), 0.0);
}

}  // namespace
}  // namespace licd::estimator
