// Plane geometry: the normal-based association test (Eq. (11)-(13)), plane initialization
// (Sec. III-D) and the point-to-plane measurement Jacobians against numerical differentiation.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "licd/core/estimator/covariance_ops.hpp"
#include "licd/core/estimator/landmark_ops.hpp"
#include "licd/core/lidar/plane_geometry.hpp"
#include "licd/core/lidar/plane_update.hpp"
#include "licd/core/so3.hpp"

namespace licd::lidar {
namespace {

using estimator::Clone;
using estimator::SensorCalibration;

Eigen::Vector3d noisy(const Eigen::Vector3d& p, std::mt19937& rng, double sigma) {
  std::normal_distribution<double> n(0.0, sigma);
  return p + Eigen::Vector3d(n(rng), n(rng), n(rng));
}

// The paper's motivating case: a floor (z = -1.2 in L) and a wall x = 3 meeting at its foot.
TEST(NormalTest, SeparatesTheFloorFromTheFootOfTheWall) {
  std::mt19937 rng(7);
  const double sigma = 0.02;
  const Eigen::Matrix3d P_rot = std::pow(0.01, 2) * Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d R_LbtoLa = so3::exp(Eigen::Vector3d(0.01, -0.02, 0.1));
  const double chi2 = 5.991;  // chi2(2) at 95%
  int floor_pass = 0, wall_pass = 0, distance_ok = 0;
  const int trials = 200;
  for (int t = 0; t < trials; ++t) {
    // Floor triangle near the wall in L_a.
    const Triangle floor_a{noisy({2.6, 0.0, -1.2}, rng, sigma), noisy({2.7, 0.3, -1.2}, rng, sigma),
                           noisy({2.4, 0.25, -1.2}, rng, sigma)};
    // In L_b (points given in L_b, true geometry rotated by R_LbtoLa^T): floor again, and the
    // foot of the wall within 0.4 m of the floor triangle.
    const Triangle floor_b_inA{Eigen::Vector3d(2.5, 0.1, -1.2), Eigen::Vector3d(2.8, 0.1, -1.2),
                               Eigen::Vector3d(2.6, 0.4, -1.2)};
    const Triangle wall_b_inA{Eigen::Vector3d(3.0, 0.0, -1.1), Eigen::Vector3d(3.0, 0.3, -1.15),
                              Eigen::Vector3d(3.0, 0.15, -0.85)};
    Triangle floor_b, wall_b;
    for (int i = 0; i < 3; ++i) {
      floor_b[static_cast<std::size_t>(i)] = noisy(R_LbtoLa.transpose() * floor_b_inA[static_cast<std::size_t>(i)], rng, sigma);
      wall_b[static_cast<std::size_t>(i)] = noisy(R_LbtoLa.transpose() * wall_b_inA[static_cast<std::size_t>(i)], rng, sigma);
    }
    // A pure distance threshold (0.6 m between the query i = floor_a[0] and j, k, l, and
    // among j, k, l) accepts the wall patch.
    double max_d = 0.0;
    for (const auto& q : wall_b_inA) {
      max_d = std::max(max_d, (Eigen::Vector3d(2.6, 0.0, -1.2) - q).norm());
      for (const auto& r : wall_b_inA) max_d = std::max(max_d, (r - q).norm());
    }
    distance_ok += max_d < 0.6 ? 1 : 0;
    floor_pass += normal_test(floor_a, floor_b, R_LbtoLa, P_rot, sigma, chi2).pass ? 1 : 0;
    wall_pass += normal_test(floor_a, wall_b, R_LbtoLa, P_rot, sigma, chi2).pass ? 1 : 0;
  }
  EXPECT_EQ(distance_ok, trials);
  EXPECT_GT(floor_pass, 0.9 * trials);  // consistent: about 95% of the true matches pass
  EXPECT_EQ(wall_pass, 0);
}

TEST(NormalTest, RelativeRotationUncertaintyWidensTheGate) {
  const Triangle a{Eigen::Vector3d(2, 0, -1), Eigen::Vector3d(2.3, 0, -1), Eigen::Vector3d(2, 0.3, -1)};
  // The same plane seen through a relative rotation that is off by 3 degrees.
  const Eigen::Matrix3d R_err = so3::exp(Eigen::Vector3d(0.05, 0, 0));
  Triangle b;
  for (int i = 0; i < 3; ++i) b[static_cast<std::size_t>(i)] = R_err * a[static_cast<std::size_t>(i)];
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  EXPECT_FALSE(normal_test(a, b, I, 1e-6 * I, 0.002, 5.991).pass);
  EXPECT_TRUE(normal_test(a, b, I, std::pow(0.05, 2) * I, 0.002, 5.991).pass);
}

TEST(RelativeRotationCovariance, MatchesSampledRelativeRotations) {
  // Two clones and the extrinsic rotation with a correlated covariance; the formula must match
  // the Monte-Carlo covariance of Log(R_hat^T R) of the relative LiDAR rotation.
  estimator::State state;
  Clone a, b;
  a.pose.R_ItoG = so3::exp(Eigen::Vector3d(0.1, 0.2, 0.3));
  b.pose.R_ItoG = so3::exp(Eigen::Vector3d(-0.2, 0.1, 0.9));
  state.lidar_calib.R_StoI = so3::exp(Eigen::Vector3d(0.3, -0.1, 0.2));
  const int n = state.dimension();
  state.P.conservativeResize(n + 15, n + 15);
  state.P.setZero();
  std::mt19937 rng(11);
  Eigen::MatrixXd L = Eigen::MatrixXd::Random(15, 15) * 0.01;
  state.P.bottomRightCorner(15, 15) = L * L.transpose();
  a.var = {n, 6};
  b.var = {n + 6, 6};
  state.lidar_calib.rotation = {n + 12, 3};
  const Eigen::Matrix3d P_formula = relative_rotation_covariance(state, a, b);
  const Eigen::LLT<Eigen::MatrixXd> llt(state.P.bottomRightCorner(15, 15));
  const Eigen::Matrix3d R_ItoL = state.lidar_calib.R_ItoS();
  const Eigen::Matrix3d R_hat = R_ItoL * a.pose.R_ItoG.transpose() * b.pose.R_ItoG * state.lidar_calib.R_StoI;
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Matrix3d P_mc = Eigen::Matrix3d::Zero();
  const int samples = 20000;
  for (int s = 0; s < samples; ++s) {
    Eigen::VectorXd z(15);
    for (int i = 0; i < 15; ++i) z(i) = g(rng);
    const Eigen::VectorXd e = llt.matrixL() * z;
    const Eigen::Matrix3d Ra = a.pose.R_ItoG * so3::exp(e.segment<3>(0));
    const Eigen::Matrix3d Rb = b.pose.R_ItoG * so3::exp(e.segment<3>(6));
    const Eigen::Matrix3d Rl = state.lidar_calib.R_StoI * so3::exp(e.segment<3>(12));
    const Eigen::Vector3d d = so3::log(R_hat.transpose() * Rl.transpose() * Ra.transpose() * Rb * Rl);
    P_mc += d * d.transpose() / samples;
  }
  EXPECT_LT((P_formula - P_mc).norm(), 0.05 * P_mc.norm());
}

TEST(PlaneFit, GaussNewtonConvergesFromTheLinearGuess) {
  std::mt19937 rng(8);
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  const double d = 2.5;
  const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
  std::uniform_real_distribution<double> U(-3, 3);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 200; ++i) pts.push_back(noisy(n * d + U(rng) * u + 0.3 * U(rng) * v, rng, 0.03));
  const auto fit = fit_plane(pts);
  ASSERT_TRUE(fit.has_value());
  EXPECT_LT(fit->iterations, 10);  // stopped on a vanishing step
  EXPECT_LE(fit->rms, fit->rms_linear + 1e-12);
  // Stationary: the gradient of Eq. (15) vanishes at the refined plane.
  Eigen::Vector3d grad = Eigen::Vector3d::Zero();
  for (const auto& p : pts) grad += point_to_plane_jacobian(fit->pi, p).transpose() * point_to_plane_distance(fit->pi, p);
  EXPECT_LT(grad.norm(), 1e-9);
  EXPECT_LT((fit->pi - n * d).norm(), 0.03);
  EXPECT_NEAR(fit->rms, 0.03, 0.006);
}

// A 15 cm triangle seen 2-4 m away over six frames (3 cm noise): the linear guess must be the
// patch's plane (the uncentred 4x4 eigenvector favoured distant planes and started
// Gauss-Newton on a wrong one, 1-7 m RMS, for 3 of 24 such patches).
TEST(PlaneFit, SmallDistantPatchesFitTheirPlane) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> along(2.0, 4.0);  // farther, noise may tilt the
  for (int trial = 0; trial < 200; ++trial) {                // plane through the sensor
    const Eigen::Vector3d n = trial % 2 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d t1 = Eigen::Vector3d::UnitX(), t2 = n.cross(t1);
    const Eigen::Vector3d center = 1.5 * n + along(rng) * t1;
    std::vector<Eigen::Vector3d> pts;
    for (int frame = 0; frame < 6; ++frame) {
      for (const Eigen::Vector2d& uv : {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.15, 0.02),
                                       Eigen::Vector2d(0.03, 0.12)}) {
        pts.push_back(noisy(center + uv.x() * t1 + uv.y() * t2, rng, 0.0) +
                      std::normal_distribution<double>(0.0, 0.03)(rng) * n);
      }
    }
    const auto fit = fit_plane(pts);
    ASSERT_TRUE(fit.has_value());
    EXPECT_LT(fit->rms_linear, 0.05) << trial;
    EXPECT_LT(fit->rms, 0.05) << trial;
  }
}

TEST(PlaneFit, RejectsDegenerateInput) {
  EXPECT_FALSE(fit_plane({Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0)}).has_value());
  // A plane through the sensor origin has no closest point.
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 20; ++i) pts.push_back(Eigen::Vector3d(i * 0.1, (i % 5) * 0.2, 0.0));
  EXPECT_FALSE(fit_plane(pts).has_value());
}

// ---- SLAM plane anchor change and the unobservable global yaw (FEJ) ----

// Global yaw phi about G's z, for a clone linearized at pose: R Exp(R^T e_z phi), p + e_z x p phi.
Eigen::Matrix<double, 6, 1> yaw_direction(const estimator::Pose& pose) {
  Eigen::Matrix<double, 6, 1> v;
  v << pose.R_ItoG.transpose() * Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ().cross(pose.p_IinG);
  return v;
}

// A filter whose only uncertainty is the global yaw (the propagation and every FEJ measurement
// keep it unobservable, at the clones' first estimates). The clones were corrected by 0.3 m and
// 1 degree since cloning (the corridor's start, where the axis is unobservable until the camera
// triangulates). A plane anchored in clone a, moved to clone b, must stay certain: it is
// expressed in a clone frame, and a global yaw moves both frames together. With the Jacobians at
// the current estimates it gains variance, which the next updates turn into yaw information that
// the data never had: a corridor's SLAM planes move anchor every window for their whole life.
TEST(PlaneAnchorChange, KeepsTheGlobalYawUnobservableWithFej) {
  for (const bool use_fej : {true, false}) {
    estimator::State state;
    state.lidar_calib.R_StoI = so3::exp(Eigen::Vector3d(0.02, -0.03, 0.05));
    state.lidar_calib.p_IinS = Eigen::Vector3d(0.05, -0.1, 0.08);
    Clone a, b;
    a.pose.R_ItoG = so3::exp(Eigen::Vector3d(0.01, 0.02, 0.3));
    a.pose.p_IinG = Eigen::Vector3d(2.0, 0.5, 1.0);
    b.pose.R_ItoG = so3::exp(Eigen::Vector3d(0.0, -0.01, 0.4));
    b.pose.p_IinG = Eigen::Vector3d(3.1, 0.6, 1.05);
    a.pose_fej = a.pose;
    b.pose_fej.R_ItoG = b.pose.R_ItoG * so3::exp(Eigen::Vector3d(0.0, 0.0, std::numbers::pi / 180));
    b.pose_fej.p_IinG = b.pose.p_IinG + Eigen::Vector3d(0.3, 0.0, 0.0);
    const int n = state.dimension();
    a.var = {n, 6};
    b.var = {n + 6, 6};
    estimator::PlaneLandmark plane;
    plane.pi_inA = Eigen::Vector3d(0.3, 1.9, -0.2);  // a wall about 2 m away
    plane.anchor_time = 1.0;
    plane.var = {n + 12, 3};
    Eigen::VectorXd N = Eigen::VectorXd::Zero(n + 15);  // the yaw direction, plane unchanged
    N.segment<6>(n) = yaw_direction(a.pose_fej);
    N.segment<6>(n + 6) = yaw_direction(b.pose_fej);
    state.P = 0.01 * N * N.transpose();  // 0.1 rad of global yaw, nothing else uncertain
    state.lidar_clones[1.0] = a;
    state.lidar_clones[2.0] = b;
    state.slam_planes[7] = plane;
    ASSERT_TRUE(estimator::change_plane_anchor(state, 7, 2.0, use_fej));
    const estimator::PlaneLandmark& moved = state.slam_planes.at(7);
    const double sigma_plane = std::sqrt(std::abs(
        estimator::covariance_block(state, {moved.var}, {moved.var}).trace()));
    // The measurement Jacobians (FEJ) see no yaw either: for each observing clone the
    // relative plane change along N is zero.
    const PlaneInFrame T = plane_in_frame(moved.pi_inA, state.lidar_clones.at(2.0),
                                          state.lidar_clones.at(1.0), state.lidar_calib, true);
    const double measured_yaw = (T.d_clone_a * N.segment<6>(n + 6) + T.d_clone_x * N.segment<6>(n)).norm();
    EXPECT_LT(measured_yaw, 1e-9);
    if (use_fej) {
      EXPECT_LT(sigma_plane, 1e-7) << "the plane must not learn a global yaw";
    } else {
      EXPECT_GT(sigma_plane, 1e-3) << "current-estimate Jacobians: the plane gains yaw variance";
    }
    std::printf("anchor change %s: plane sigma along the global yaw %.3g m\n", use_fej ? "FEJ" : "current",
                sigma_plane);
  }
}

// ---- Measurement Jacobians (Eq. (5)-(6)) against numerical differentiation ----

struct PlaneCase {
  Eigen::Vector3d pi_inA{0.4, -1.2, 2.1};
  Clone a, x;
  SensorCalibration calib;
  Eigen::Vector3d p_inX{1.5, 2.0, -0.7};
  PlaneCase() {
    a.pose.R_ItoG = so3::exp(Eigen::Vector3d(0.1, -0.2, 0.4));
    a.pose.p_IinG = Eigen::Vector3d(1, 2, 0.5);
    a.w_inI = Eigen::Vector3d(0.1, 0.3, -0.5);
    a.v_IinG = Eigen::Vector3d(1.0, -0.4, 0.2);
    a.var = {15, 6};
    x.pose.R_ItoG = so3::exp(Eigen::Vector3d(-0.2, 0.1, 1.0));
    x.pose.p_IinG = Eigen::Vector3d(1.6, 2.3, 0.4);
    x.w_inI = Eigen::Vector3d(-0.2, 0.1, 0.7);
    x.v_IinG = Eigen::Vector3d(0.8, 0.1, -0.1);
    x.var = {21, 6};
    a.pose_fej = a.pose;
    x.pose_fej = x.pose;
    calib.R_StoI = so3::exp(Eigen::Vector3d(0.05, 0.1, -0.3));
    calib.p_IinS = Eigen::Vector3d(0.1, -0.05, 0.2);
  }
  // h = n_x^T p - d_x from first principles: the plane moved into L_x through G.
  double h() const {
    const auto A = estimator::lidar_frame_pose(a.pose, calib);
    const auto X = estimator::lidar_frame_pose(x.pose, calib);
    const double dA = pi_inA.norm();
    const Eigen::Vector3d nG = A.R_LtoG * pi_inA / dA;
    const double dG = dA + nG.dot(A.p_LinG);
    const Eigen::Vector3d nX = X.R_LtoG.transpose() * nG;
    const double dX = dG - nG.dot(X.p_LinG);
    return nX.dot(p_inX) - dX;
  }
};

double h_model(const PlaneCase& s) {
  return point_to_plane_distance(plane_in_frame(s.pi_inA, s.a, s.x, s.calib, false).pi_inX, s.p_inX);
}

template <class Perturb>
Eigen::RowVectorXd numeric(const PlaneCase& s0, int dim, Perturb perturb) {
  const double eps = 1e-6;
  Eigen::RowVectorXd J(dim);
  for (int i = 0; i < dim; ++i) {
    PlaneCase sp = s0, sm = s0;
    perturb(sp, i, eps);
    perturb(sm, i, -eps);
    J(i) = (sp.h() - sm.h()) / (2 * eps);
  }
  return J;
}

TEST(PlaneMeasurement, ResidualMatchesFirstPrinciples) {
  const PlaneCase s;
  EXPECT_NEAR(h_model(s), s.h(), 1e-12);
  EXPECT_GT(std::abs(s.h()), 0.1);  // a non-trivial case
}

TEST(PlaneMeasurement, JacobiansMatchNumericalDifferentiation) {
  const PlaneCase s;
  const PlaneInFrame T = plane_in_frame(s.pi_inA, s.a, s.x, s.calib, false);
  const Eigen::RowVector3d g = point_to_plane_jacobian(T.pi_inX, s.p_inX);
  auto rot = [](Eigen::Matrix3d& R, int i, double e) { R = R * so3::exp(e * Eigen::Vector3d::Unit(i)); };
  const auto J_pi = numeric(s, 3, [](PlaneCase& t, int i, double e) { t.pi_inA(i) += e; });
  const auto J_ta = numeric(s, 3, [&](PlaneCase& t, int i, double e) { rot(t.a.pose.R_ItoG, i, e); });
  const auto J_pa = numeric(s, 3, [](PlaneCase& t, int i, double e) { t.a.pose.p_IinG(i) += e; });
  const auto J_tx = numeric(s, 3, [&](PlaneCase& t, int i, double e) { rot(t.x.pose.R_ItoG, i, e); });
  const auto J_px = numeric(s, 3, [](PlaneCase& t, int i, double e) { t.x.pose.p_IinG(i) += e; });
  const auto J_R = numeric(s, 3, [&](PlaneCase& t, int i, double e) { rot(t.calib.R_StoI, i, e); });
  const auto J_p = numeric(s, 3, [](PlaneCase& t, int i, double e) { t.calib.p_IinS(i) += e; });
  // Time offset: both clones move along their trajectories, R Exp(w d), p + v d.
  const auto J_dt = numeric(s, 1, [](PlaneCase& t, int, double e) {
    t.a.pose.R_ItoG = t.a.pose.R_ItoG * so3::exp(t.a.w_inI * e);
    t.a.pose.p_IinG += t.a.v_IinG * e;
    t.x.pose.R_ItoG = t.x.pose.R_ItoG * so3::exp(t.x.w_inI * e);
    t.x.pose.p_IinG += t.x.v_IinG * e;
  });
  const double tol = 1e-6;
  EXPECT_LT((g * T.d_pi - J_pi).norm(), tol);
  EXPECT_LT((g * T.d_clone_a.leftCols<3>() - J_ta).norm(), tol);
  EXPECT_LT((g * T.d_clone_a.rightCols<3>() - J_pa).norm(), tol);
  EXPECT_LT((g * T.d_clone_x.leftCols<3>() - J_tx).norm(), tol);
  EXPECT_LT((g * T.d_clone_x.rightCols<3>() - J_px).norm(), tol);
  EXPECT_LT((g * T.d_R_LtoI - J_R).norm(), tol);
  EXPECT_LT((g * T.d_p_IinL - J_p).norm(), tol);
  EXPECT_NEAR(g.dot(T.d_dt), J_dt(0), tol);
  EXPECT_GT(J_dt.norm(), 1e-2);  // the motion makes the time offset observable here
}

TEST(PlaneMeasurement, AnchorFrameObservationDependsOnThePlaneOnly) {
  const PlaneCase s;
  const PlaneInFrame T = plane_in_frame(s.pi_inA, s.a, s.a, s.calib, false);
  EXPECT_TRUE(T.same_clone);
  EXPECT_TRUE(T.pi_inX.isApprox(s.pi_inA));
  EXPECT_TRUE(T.d_pi.isIdentity());
  EXPECT_EQ(T.d_clone_a.norm() + T.d_R_LtoI.norm() + T.d_p_IinL.norm(), 0.0);
  // d h / d pi for a point in the anchor frame.
  const Eigen::Vector3d p(1, 2, 3);
  const double eps = 1e-6;
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d pp = s.pi_inA, pm = s.pi_inA;
    pp(i) += eps;
    pm(i) -= eps;
    EXPECT_NEAR(point_to_plane_jacobian(s.pi_inA, p)(i),
                (point_to_plane_distance(pp, p) - point_to_plane_distance(pm, p)) / (2 * eps), 1e-7);
  }
}

// Range noise is along the ray: a point's noise across the plane is sigma |cos(incidence)|,
// floored; the sample check: measured ranges of a plane at 70 degrees incidence.
TEST(PlaneMeasurement, RangeNoiseWeightFollowsTheIncidence) {
  PlaneLinearizationOptions o;
  o.range_noise = true;
  o.point_noise_m = 0.03;
  o.min_point_noise_m = 0.005;
  const Eigen::Vector3d n(0, 0, 1);  // the plane z = -2 seen from the origin
  const double head_on = point_weight(n, Eigen::Vector3d(0, 0, -2), o);
  EXPECT_NEAR(1.0 / head_on, std::hypot(0.03, 0.005), 1e-12);
  const double grazing = point_weight(n, Eigen::Vector3d(50, 0, -1e-6), o);
  EXPECT_NEAR(1.0 / grazing, 0.005, 1e-6);
  const double incidence = 70.0 * std::numbers::pi / 180.0;
  const Eigen::Vector3d u(std::sin(incidence), 0, -std::cos(incidence));
  const Eigen::Vector3d p = u * (2.0 / std::cos(incidence));
  std::mt19937 rng(5);
  std::normal_distribution<double> range_noise(0.0, 0.03);
  double sum2 = 0.0;
  const int samples = 20000;
  for (int i = 0; i < samples; ++i) {
    const Eigen::Vector3d measured = p + u * range_noise(rng);
    sum2 += std::pow(n.dot(measured) + 2.0, 2);
  }
  const double sampled = std::sqrt(sum2 / samples);
  const double modelled = std::sqrt(std::pow(1.0 / point_weight(n, p, o), 2) - 0.005 * 0.005);
  EXPECT_NEAR(sampled, modelled, 0.03 * modelled);
  o.range_noise = false;
  EXPECT_DOUBLE_EQ(point_weight(n, p, o), 1.0 / 0.03);
}

}  // namespace
}  // namespace licd::lidar
