// MSCKF planes in a corridor: a small patch's fitted normal leans by its fit noise, so H^T H of
// parallel patches is biased along their common tangent (errors in variables) and claims the
// translation along the corridor's axis, which no parallel plane measures. Fitted together the
// patches of one wall (coplanar_tracks.hpp) claim far less, and removing the directions the
// normals do not span (plane_degeneracy.hpp) leaves exactly none, as with the true normals,
// while the translation the planes do measure is kept (docs/lidar.md, corridor).
#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include "licd/core/estimator/ekf_update.hpp"
#include "licd/core/lidar/coplanar_tracks.hpp"
#include "licd/core/lidar/plane_degeneracy.hpp"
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

  // The true plane of patch i, as a closest point in its track's oldest frame.
  Eigen::Vector3d true_plane(std::size_t i) const {
    const Eigen::Vector3d p_AinG = state.lidar_clones.at(tracks[i].first_time()).pose.p_IinG;
    return patches[i].n_inG * (patches[i].d - patches[i].n_inG.dot(p_AinG));
  }

  // The stacked MSCKF measurement of every patch on its own, at its fitted plane or the truth.
  LinearizedMeasurement stacked(bool fitted) const {
    std::vector<LinearizedMeasurement> all;
    for (std::size_t i = 0; i < tracks.size(); ++i) {
      Eigen::Vector3d pi = true_plane(i);
      if (fitted) {
        const auto fit = fit_track_plane(state, tracks[i]);
        EXPECT_TRUE(fit.has_value());
        if (!fit) continue;
        pi = fit->pi;
      }
      const auto m = msckf_plane_measurement(state, tracks[i], pi, PlaneLinearizationOptions{});
      EXPECT_TRUE(m.has_value());
      if (m) all.push_back(*m);
    }
    return estimator::stack(all);
  }

  // The same with the patches grouped into planes first; also returns the groups' normals.
  std::pair<LinearizedMeasurement, std::vector<WeightedNormal>> grouped() const {
    const CoplanarGroups g = group_coplanar_tracks(state, tracks, CoplanarOptions{});
    std::vector<LinearizedMeasurement> all;
    std::vector<WeightedNormal> normals;
    for (const PlaneGroup& group : g.groups) {
      const auto m = msckf_plane_measurement(state, group.track, group.fit.pi, PlaneLinearizationOptions{});
      EXPECT_TRUE(m.has_value());
      if (m) all.push_back(*m);
      normals.emplace_back(plane_normal_in_global(state, group.fit.pi, group.track.first_time()),
                           group.fit.normal_information_m2 / (0.03 * 0.03));
    }
    return {estimator::stack(all), normals};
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

TEST(CoplanarTracks, GroupsThePatchesOfEachWall) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const Corridor c(seed);
    const CoplanarGroups g = group_coplanar_tracks(c.state, c.tracks, CoplanarOptions{});
    EXPECT_EQ(g.rejected_fit, 0);
    // Two walls, floor and ceiling; the 99 % test may leave a patch on its own now and then.
    EXPECT_GE(g.groups.size(), 4u);
    EXPECT_LE(g.groups.size(), 6u);
    std::size_t merged = 0;
    for (const PlaneGroup& group : g.groups) {
      std::set<std::size_t> walls;
      for (std::size_t i : group.members) walls.insert(i % 4);
      EXPECT_EQ(walls.size(), 1u) << "a group holds one wall's patches only";
      if (group.members.size() < 4) continue;
      merged += group.members.size();
      // Fitted over metres instead of 15 cm: the normal is good to a fraction of a degree.
      const Eigen::Vector3d n = plane_normal_in_global(c.state, group.fit.pi, group.track.first_time());
      const double angle = std::acos(std::min(1.0, std::abs(n.dot(c.patches[group.members[0]].n_inG))));
      EXPECT_LT(angle, 1.0 * M_PI / 180.0);
    }
    EXPECT_GE(merged, 22u) << "nearly every patch joins its wall";
  }
  // Off: every patch on its own.
  const Corridor c(4);
  CoplanarOptions off;
  off.merge_chi2 = 0.0;
  EXPECT_EQ(group_coplanar_tracks(c.state, c.tracks, off).groups.size(), c.tracks.size());
}

TEST(CoplanarTracks, KeepsParallelPlanesApart) {
  // Copies of three patches of the wall at y = 1.5 m, 10 cm in front of them (a panel on the
  // wall). A copy and its original, at one place, can never be one plane. (Small patches
  // elsewhere on the wall can: a plane through patches that happen to lie along a line may
  // turn about it, so the test is about the pairs.)
  for (unsigned seed : {5u, 6u, 7u, 8u}) {
    Corridor c(seed);
    const std::size_t originals = c.tracks.size();
    const std::vector<std::size_t> copied = {1, 9, 17};
    for (std::size_t i : copied) {
      PlaneTrack panel = c.tracks[i];
      panel.id = 100 + i;
      for (auto& [t, pts] : panel.points) {
        for (Eigen::Vector3d& p : pts) p.y() -= 0.10;
      }
      c.tracks.push_back(panel);
    }
    const CoplanarGroups g = group_coplanar_tracks(c.state, c.tracks, CoplanarOptions{});
    for (const PlaneGroup& group : g.groups) {
      const std::set<std::size_t> members(group.members.begin(), group.members.end());
      for (std::size_t k = 0; k < copied.size(); ++k) {
        EXPECT_FALSE(members.count(copied[k]) && members.count(originals + k))
            << "seed " << seed << ": patch " << copied[k] << " and its copy 10 cm in front in one plane";
      }
    }
  }
}

TEST(UnmeasuredTranslations, FollowTheSpanOfTheNormals) {
  const Eigen::Vector3d ex = Eigen::Vector3d::UnitX(), ey = Eigen::Vector3d::UnitY(),
                        ez = Eigen::Vector3d::UnitZ();
  const double wall = 1e4;  // normal known to 0.01 rad
  EXPECT_TRUE(unmeasured_translations({{ex, wall}, {ey, wall}, {ez, wall}}).empty());
  const auto corridor = unmeasured_translations({{ey, wall}, {-ey, wall}, {ez, 1e6}, {-ez, wall}});
  ASSERT_EQ(corridor.size(), 1u);
  EXPECT_NEAR(std::abs(corridor[0].dot(ex)), 1.0, 1e-12);
  const auto floor = unmeasured_translations({{ez, 1e6}});
  ASSERT_EQ(floor.size(), 2u);
  for (const Eigen::Vector3d& a : floor) EXPECT_NEAR(a.dot(ez), 0.0, 1e-12);
  // A 15 cm patch (0.1 rad) leaning 5 degrees into the axis is noise: the axis stays unmeasured.
  const Eigen::Vector3d leaning = (ez + std::tan(5.0 * M_PI / 180.0) * ex).normalized();
  EXPECT_EQ(unmeasured_translations({{ey, wall}, {ez, 1e6}, {leaning, 100}}).size(), 1u);
  // A well-known floor does not hide a wall, nor a far end wall seen with 1 degree of noise.
  EXPECT_EQ(unmeasured_translations({{ez, 1e8}, {ey, wall}}).size(), 1u);
  EXPECT_TRUE(unmeasured_translations({{ez, 1e8}, {ey, wall}, {ex, 3e3}}).empty());
  EXPECT_TRUE(unmeasured_translations({}).empty());
}

TEST(CorridorPlanes, ClaimNoTranslationAlongTheAxis) {
  const Eigen::Vector3d ex = Eigen::Vector3d::UnitX(), ey = Eigen::Vector3d::UnitY();
  for (unsigned seed : {1u, 2u, 3u}) {
    const Corridor c(seed);
    const Eigen::VectorXd axis = velocity_direction(c.state, ex), lateral = velocity_direction(c.state, ey);
    const double axis_true = posterior_sigma(c.state, c.stacked(false), axis);
    const LinearizedMeasurement single = c.stacked(true);
    const double axis_single = posterior_sigma(c.state, single, axis);
    const double lateral_single = posterior_sigma(c.state, single, lateral);
    auto [merged, normals] = c.grouped();
    const double axis_merged = posterior_sigma(c.state, merged, axis);
    const auto unmeasured = unmeasured_translations(normals);
    ASSERT_EQ(unmeasured.size(), 1u);
    remove_unmeasured_translations(merged, c.state, unmeasured);
    const double axis_removed = posterior_sigma(c.state, merged, axis);
    const double lateral_removed = posterior_sigma(c.state, merged, lateral);
    std::printf("axis velocity sigma (prior 1 m/s): true normals %.3f, single patches %.3f, "
                "coplanar groups %.3f, unmeasured removed %.3f; lateral %.4f -> %.4f\n",
                axis_true, axis_single, axis_merged, axis_removed, lateral_single, lateral_removed);
    EXPECT_GT(axis_true, 0.99) << "parallel true planes see nothing along x";
    EXPECT_LT(axis_single, 0.5) << "fitted normals of single patches claim the axis";
    EXPECT_GT(axis_merged, 1.5 * axis_single) << "wall-sized fits claim less";
    EXPECT_GT(axis_removed, 0.99) << "and with the direction removed nothing";
    EXPECT_LT(lateral_removed, 1.1 * lateral_single) << "the measured translation is kept";
  }
}

// With an end wall (normal x) the axis is measured: no direction is removed.
TEST(CorridorPlanes, AnEndWallMeasuresTheAxis) {
  const Corridor c(4, true);
  const Eigen::VectorXd axis = velocity_direction(c.state, Eigen::Vector3d::UnitX());
  const auto [merged, normals] = c.grouped();
  EXPECT_TRUE(unmeasured_translations(normals).empty());
  const double sigma = posterior_sigma(c.state, merged, axis);
  std::printf("room: axis velocity sigma %.4f\n", sigma);
  EXPECT_LT(sigma, 0.1);
}

}  // namespace
}  // namespace licd::lidar
