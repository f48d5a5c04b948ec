// MSCKF planes in a corridor: a small patch's fitted normal leans by its fit noise, so H^T H of
// parallel patches is biased along their common tangent (errors in variables) and claims the
// translation along the corridor's axis, which no parallel plane measures. With the true
// normals that information is zero; drop_normal_noise_directions must remove it and keep the
// translation the planes do measure (docs/lidar.md, corridor).
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include "licd/core/estimator/ekf_update.hpp"
#include "licd/core/lidar/plane_update.hpp"

namespace licd::lidar {
namespace {

using estimator::LinearizedMeasurement;
using estimator::State;

struct Patch {
  Eigen::Vector3d n_inG;  // unit normal
  double d;               // n . p = d
  Eigen::Vector3d center;
};

// Clones every 0.15 s moving 0.3 m/s along the corridor axis x, identity orientation and
// extrinsics, each clone 1 cm / 0.6 mrad uncertain.
struct Corridor {
  State state;
  std::vector<PlaneTrack> tracks;
  std::vector<Patch> patches;
  static constexpr int kClones = 6;

  // room: the floor patches become patches of an end wall at x = 9 m (normal x).
  explicit Corridor(unsigned seed, bool room = false) {
    state.P = 1e-4 * Eigen::MatrixXd::Identity(6 * kClones, 6 * kClones);
    for (int k = 0; k < kClones; ++k) {
      estimator::Clone c;
      c.pose.p_IinG = Eigen::Vector3d(0.045 * k, 0.0, 0.0);
      c.pose_fej = c.pose;
      c.t_imu = 0.15 * k;
      c.var = {6 * k, 6};
      state.lidar_clones[0.15 * k] = c;
    }
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> along(2.0, 8.0), across(-0.8, 0.8);
    std::normal_distribution<double> noise(0.0, 0.03);
    const Eigen::Vector3d ex = Eigen::Vector3d::UnitX(), ey = Eigen::Vector3d::UnitY(),
                          ez = Eigen::Vector3d::UnitZ();
    for (int i = 0; i < 24; ++i) {  // walls at y = -1.5, 1.5, floor z = -1, ceiling z = 1.5
      Patch p;
      const int wall = i % 4;
      const bool end_wall = room && wall == 2;
      p.n_inG = end_wall ? ex : wall < 2 ? ey : ez;
      p.d = end_wall ? 9.0 : wall == 0 ? -1.5 : wall == 1 ? 1.5 : wall == 2 ? -1.0 : 1.5;
      const Eigen::Vector3d t1 = end_wall ? ey : ex, t2 = p.n_inG.cross(t1);
      p.center = end_wall ? Eigen::Vector3d(9.0, across(rng), across(rng))
                          : Eigen::Vector3d(p.d * p.n_inG + along(rng) * ex + across(rng) * t2);
      PlaneTrack tr;
      tr.id = static_cast<std::uint64_t>(i);
      for (const auto& [t, c] : state.lidar_clones) {
        std::vector<Eigen::Vector3d> pts;
        for (const Eigen::Vector2d& uv : {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.15, 0.02),
                                         Eigen::Vector2d(0.03, 0.12)}) {  // a 15 cm triangle
          const Eigen::Vector3d q = p.center + uv.x() * t1 + uv.y() * t2 + noise(rng) * p.n_inG;
          pts.push_back(q - c.pose.p_IinG);  // identity rotation, L = I
        }
        tr.points[t] = pts;
      }
      tracks.push_back(tr);
      patches.push_back(p);
    }
  }

  // The stacked MSCKF measurement with each plane at `fitted` ones or at the truth.
  std::pair<LinearizedMeasurement, LinearizedMeasurement> stacked(bool fitted) const {
    std::vector<LinearizedMeasurement> all, noise;
    for (std::size_t i = 0; i < tracks.size(); ++i) {
      const double t_a = tracks[i].first_time();
      const Eigen::Vector3d p_AinG = state.lidar_clones.at(t_a).pose.p_IinG;
      Eigen::Vector3d pi = patches[i].n_inG * (patches[i].d - patches[i].n_inG.dot(p_AinG));
      if (fitted) {
        const auto fit = fit_track_plane(state, tracks[i]);
        EXPECT_TRUE(fit.has_value());
        if (!fit) continue;
        pi = fit->pi;
      }
      const auto m = msckf_plane_measurement(state, tracks[i], pi, PlaneLinearizationOptions{}, true);
      EXPECT_TRUE(m.has_value());
      if (!m) continue;
      all.push_back(m->m);
      noise.push_back(m->normal_noise);
    }
    std::vector<LinearizedMeasurement> joint = all;
    joint.insert(joint.end(), noise.begin(), noise.end());
    const LinearizedMeasurement s = estimator::stack(joint);
    int rows = 0;
    for (const auto& p : all) rows += p.rows();
    const Eigen::Index rest = s.rows() - rows;
    return {LinearizedMeasurement{s.r.head(rows), {s.H.H.topRows(rows), s.H.vars}},
            LinearizedMeasurement{s.r.tail(rest), {s.H.H.bottomRows(rest), s.H.vars}}};
  }
};

// Clone k moved by axis * t_k (a velocity error), in state coordinates.
Eigen::VectorXd velocity_direction(const State& state, const Eigen::Vector3d& axis) {
  Eigen::VectorXd d = Eigen::VectorXd::Zero(state.dimension());
  double norm2 = 0.0;
  for (const auto& [t, c] : state.lidar_clones) {
    d.segment<3>(c.var.index + 3) = axis * t;
    norm2 += t * t;
  }
  return d / std::sqrt(norm2);
}

// Sigma along d after the update m, from a prior of 1 cm / 0.6 mrad per clone plus 1 m/s of
// velocity along d (the corridor's unobservable axis velocity).
double posterior_sigma(const State& state, const LinearizedMeasurement& m, const Eigen::VectorXd& d) {
  const Eigen::Index n = state.dimension();
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m.rows(), n);
  int col = 0;
  for (const estimator::VarBlock& v : m.H.vars) {
    H.middleCols(v.index, v.size) = m.H.H.middleCols(col, v.size);
    col += v.size;
  }
  const Eigen::MatrixXd P = state.P + d * d.transpose();
  const Eigen::MatrixXd info = P.inverse() + H.transpose() * H;
  return std::sqrt(d.dot(info.ldlt().solve(d)));
}

TEST(MsckfPlaneNormalNoise, ParallelPatchesClaimNoTranslationAlongTheirAxis) {
  const Eigen::Vector3d ex = Eigen::Vector3d::UnitX(), ey = Eigen::Vector3d::UnitY();
  for (unsigned seed : {1u, 2u, 3u}) {
    const Corridor c(seed);
    const Eigen::VectorXd axis = velocity_direction(c.state, ex), lateral = velocity_direction(c.state, ey);
    const auto truth = c.stacked(false);
    auto [m, noise] = c.stacked(true);
    const double axis_true = posterior_sigma(c.state, truth.first, axis);
    const double axis_fitted = posterior_sigma(c.state, m, axis);
    const double lateral_fitted = posterior_sigma(c.state, m, lateral);
    const int dropped = drop_normal_noise_directions(m, noise, 3.0);
    const double axis_dropped = posterior_sigma(c.state, m, axis);
    const double lateral_dropped = posterior_sigma(c.state, m, lateral);
    std::printf("axis velocity sigma (prior 1 m/s): true normals %.3f, fitted %.3f, %d directions "
                "dropped %.3f; lateral %.4f -> %.4f\n",
                axis_true, axis_fitted, dropped, axis_dropped, lateral_fitted, lateral_dropped);
    EXPECT_GT(axis_true, 0.99) << "parallel true planes see nothing along x";
    EXPECT_LT(axis_fitted, 0.5) << "fitted normals claim the axis";
    // Partly: directions mixing the axis with measured ones keep some of it (docs/lidar.md).
    EXPECT_GT(axis_dropped, 1.4 * axis_fitted);
    EXPECT_LT(lateral_dropped, 1.1 * lateral_fitted) << "the measured translation is kept";
  }
}

// With an end wall (normal x) the axis is measured: nothing of it is explained by the noise.
TEST(MsckfPlaneNormalNoise, KeepsMeasuredDirections) {
  const Corridor c(4, true);
  const Eigen::VectorXd axis = velocity_direction(c.state, Eigen::Vector3d::UnitX());
  auto [m, noise] = c.stacked(true);
  const double before = posterior_sigma(c.state, m, axis);
  drop_normal_noise_directions(m, noise, 3.0);
  const double after = posterior_sigma(c.state, m, axis);
  std::printf("room: axis velocity sigma %.4f -> %.4f\n", before, after);
  EXPECT_LT(before, 0.1);
  EXPECT_LT(after, 1.1 * before);
}

}  // namespace
}  // namespace licd::lidar
