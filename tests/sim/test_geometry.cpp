// Ray-plane and ray-polygon geometry, conservative bundle culling, world builders.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "licd/sim/random.hpp"
#include "licd/sim/raycast.hpp"
#include "licd/sim/world.hpp"

namespace licd::sim {
namespace {

TextureStyle plain_style() {
  TextureStyle s;
  s.plain = true;
  s.texel_size_m = 0.05;
  return s;
}

TEST(RayPlane, HitsAtTheAnalyticDistance) {
  const Eigen::Vector3d n = Eigen::Vector3d(1, 2, 2).normalized();
  const double d = 3.0;
  const Ray ray{{0.5, -0.2, 0.1}, Eigen::Vector3d(0.3, 0.9, 0.4).normalized()};
  const auto t = intersect_plane(ray, n, d, 0.0);
  ASSERT_TRUE(t.has_value());
  const Eigen::Vector3d p = ray.origin_inG + *t * ray.dir_inG;
  EXPECT_NEAR(n.dot(p), d, 1e-12);
}

TEST(RayPlane, ParallelAndBehindMiss) {
  const Eigen::Vector3d n(0, 0, 1);
  EXPECT_FALSE(intersect_plane({{0, 0, 1}, {1, 0, 0}}, n, 0.0, 0.0).has_value());
  EXPECT_FALSE(intersect_plane({{0, 0, 1}, {0, 0, 1}}, n, 0.0, 0.0).has_value());  // behind
  EXPECT_TRUE(intersect_plane({{0, 0, 1}, {0, 0, -1}}, n, 0.0, 0.0).has_value());
}

TEST(PointInOutline, ConcaveLShape) {
  const std::vector<Eigen::Vector2d> L = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  EXPECT_TRUE(point_in_outline(L, {0.5, 0.5}));
  EXPECT_TRUE(point_in_outline(L, {0.5, 1.5}));
  EXPECT_TRUE(point_in_outline(L, {1.5, 0.5}));
  EXPECT_FALSE(point_in_outline(L, {1.5, 1.5}));  // the notch
  EXPECT_FALSE(point_in_outline(L, {-0.1, 0.5}));
  EXPECT_TRUE(point_in_outline(L, {1.0, 1.5}));   // on an edge: inclusive
}

TEST(RayPolygon, TriangleInsideOutsideAndNearest) {
  std::vector<Polygon> polys;
  Polygon tri;
  tri.vertices_inG = {{0, 0, 2}, {1, 0, 2}, {0, 1, 2}};
  polys.push_back(tri);
  polys.push_back(make_rectangle({-5, -5, 5}, {10, 0, 0}, {0, 10, 0}, 0.5));  // far plane
  const World world("test", polys, plain_style(), 1);
  // Inside the triangle: hits it at z = 2.
  auto hit = cast_all(world, {{0.2, 0.2, 0}, {0, 0, 1}}, 0.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->polygon, 0U);
  EXPECT_NEAR(hit->t, 2.0, 1e-12);
  // Outside the hypotenuse: passes to the far plane.
  hit = cast_all(world, {{0.6, 0.6, 0}, {0, 0, 1}}, 0.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->polygon, 1U);
  EXPECT_NEAR(hit->t, 5.0, 1e-12);
  // Oblique ray: the hit point lies on the plane and inside the polygon.
  const Ray oblique{{0, 0, 0}, Eigen::Vector3d(0.1, 0.15, 1.0).normalized()};
  hit = cast_all(world, oblique, 0.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->polygon, 0U);
  EXPECT_NEAR((oblique.origin_inG + hit->t * oblique.dir_inG).z(), 2.0, 1e-12);
  // Texture coordinates reconstruct the hit point.
  const PolygonGeometry& g = world.geometry(0);
  const Eigen::Vector3d p = g.origin_inG + hit->u * g.u_inG + hit->v * g.v_inG;
  EXPECT_LT((p - (oblique.origin_inG + hit->t * oblique.dir_inG)).norm(), 1e-12);
}

TEST(World, RejectsDegeneratePolygons) {
  Polygon line;
  line.vertices_inG = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  EXPECT_THROW(World("w", {line}, plain_style(), 1), std::invalid_argument);
  Polygon warped;
  warped.vertices_inG = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.1}, {0, 1, 0}};
  EXPECT_THROW(World("w", {warped}, plain_style(), 1), std::invalid_argument);
}

// The culled candidate set gives exactly the same nearest hit as testing every polygon.
TEST(Culling, ConservativeAgainstBruteForce) {
  std::vector<Eigen::Vector3d> path;
  for (int i = 0; i < 100; ++i) path.emplace_back(0.03 * i, 0.02 * i, 1.2);
  WorldOptions options;
  options.texture = plain_style();
  const World world = make_room_world(path, options, 7);
  ASSERT_GT(world.size(), 6U);
  Rng rng(3);
  std::vector<std::uint32_t> candidates;
  int checked = 0;
  for (int bundle = 0; bundle < 200; ++bundle) {
    Cone cone;
    cone.origin_inG = {rng.uniform(-1, 3), rng.uniform(-1, 3), rng.uniform(0.5, 2.0)};
    cone.axis_inG = Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian()).normalized();
    cone.half_angle = rng.uniform(0.01, 0.6);
    cone.origin_slack_m = 0.02;
    cull(world, cone, nullptr, candidates);
    EXPECT_LE(candidates.size(), world.size());
    for (int r = 0; r < 20; ++r) {
      // A direction inside the cone, from an origin within the slack.
      const Eigen::Vector3d jitter(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
      const Eigen::Vector3d perp = (jitter - jitter.dot(cone.axis_inG) * cone.axis_inG).normalized();
      const double angle = cone.half_angle * rng.uniform();
      const Ray ray{cone.origin_inG + 0.01 * jitter.normalized(),
                    (std::cos(angle) * cone.axis_inG + std::sin(angle) * perp).normalized()};
      const auto brute = cast_all(world, ray, 1e-6);
      const auto fast = cast(world, candidates, ray, 1e-6);
      ASSERT_EQ(brute.has_value(), fast.has_value());
      if (brute) {
        EXPECT_EQ(brute->polygon, fast->polygon);
        EXPECT_DOUBLE_EQ(brute->t, fast->t);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 3000);  // inside a closed room nearly every ray hits
}

TEST(RoomWorld, EnclosesTheTrajectoryAndKeepsClearance) {
  std::vector<Eigen::Vector3d> path;
  for (int i = 0; i < 400; ++i) {
    const double s = 0.05 * i;
    path.emplace_back(2.0 * std::sin(s), 1.5 * std::cos(0.7 * s), 1.0 + 0.3 * std::sin(1.3 * s));
  }
  WorldOptions options;
  options.texture = plain_style();
  const World world = make_room_world(path, options, 11);
  EXPECT_GT(world.size(), 6U + 8U);  // floor, ceiling, walls and interior structure
  Rng rng(5);
  for (const auto& p : path) {
    // Every direction from the trajectory hits something (closed room), never closer than
    // the clearance minus the sampling of the clearance check.
    const Ray ray{p, Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian()).normalized()};
    const auto hit = cast_all(world, ray, 0.0);
    ASSERT_TRUE(hit.has_value());
    EXPECT_GT(hit->t, options.clearance_m - 0.06);
  }
}

TEST(CorridorWorld, OnlyTwoNormalDirections) {
  std::vector<Eigen::Vector3d> path;
  for (int i = 0; i < 200; ++i) path.emplace_back(0.1 * i, 0.05 * i, 1.0);
  WorldOptions options;
  options.texture = plain_style();
  const World world = make_corridor_world(path, options, 3);
  const Eigen::Vector3d lateral = world.geometry(2).n_inG;
  for (std::size_t i = 0; i < world.size(); ++i) {
    const Eigen::Vector3d& n = world.geometry(i).n_inG;
    const bool vertical = std::abs(std::abs(n.z()) - 1.0) < 1e-9;
    const bool wall = std::abs(std::abs(n.dot(lateral)) - 1.0) < 1e-9;
    EXPECT_TRUE(vertical || wall) << "polygon " << i;
  }
}

TEST(WorldYaml, ExampleWorldsLoad) {
  TextureStyle style;
  style.texel_size_m = 0.05;
  const World hall = load_world_yaml(std::filesystem::path(LICD_SOURCE_DIR) / "config/worlds/hall.yaml", style, 1);
  EXPECT_EQ(hall.name(), "hall");
  EXPECT_EQ(hall.size(), 9U + 5U * 5U);  // 9 polygons, 5 boxes of 5 faces
  // From the middle of the hall every direction hits a surface.
  Rng rng(2);
  for (int i = 0; i < 200; ++i) {
    const Ray ray{{0, 0, 1.5}, Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian()).normalized()};
    EXPECT_TRUE(cast_all(hall, ray, 0.0).has_value());
  }
  const World corridor =
      load_world_yaml(std::filesystem::path(LICD_SOURCE_DIR) / "config/worlds/corridor.yaml", style, 1);
  EXPECT_EQ(corridor.size(), 4U);
}

TEST(WorldYaml, BadFilesAreRejectedWithTheReason) {
  const auto dir = std::filesystem::temp_directory_path();
  auto load = [&](const std::string& text) {
    const auto file = dir / "licd-sim-bad-world.yaml";
    std::ofstream(file) << text;
    try {
      load_world_yaml(file, plain_style(), 1);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(load("polygons: [{vertices: [[0,0,0],[1,0,0]]}]").find("fewer than 3"), std::string::npos);
  EXPECT_NE(load("polygons: [{vertices: [[0,0,0],[1,0,0],[1,1,0],[0,1,1]]}]").find("planar"), std::string::npos);
  EXPECT_NE(load("polygonz: []").find("unknown key"), std::string::npos);
  EXPECT_NE(load("boxes: [{center: [0,0,0], size: [1,-1,1]}]").find("boxes[0].size[1]: expected number in"),
            std::string::npos);
  EXPECT_NE(load("polygons: [{vertices: [[0,0,.nan],[1,0,0],[1,1,0]]}]").find("polygons[0].vertices[0][2]"),
            std::string::npos);
  EXPECT_NE(load("polygons: [{vertices: [[0,0,0],[1,0,0],[1,1,0]], albdo: 0.5}]").find("polygons[0].albdo: unknown key"),
            std::string::npos);
  EXPECT_NE(load("[1, 2").find("world file"), std::string::npos);
  EXPECT_NE(load("{}").find("no polygons"), std::string::npos);
  EXPECT_NE(load(std::string(100, '[') + std::string(100, ']')).find("nested too deeply"), std::string::npos);
  EXPECT_NE(load("polygons: [{vertices: [[0,0,0],[1e9,0,0],[1,1,0]]}]").find("polygons[0].vertices[1][0]: expected number in [-10000, 10000]"),
            std::string::npos);
  // A huge plane is accepted with coarser texels instead of gigabytes of texture.
  EXPECT_EQ(load("polygons: [{vertices: [[-9000,-9000,0],[9000,-9000,0],[9000,9000,0],[-9000,9000,0]]}]"), "accepted");
}

TEST(Texture, DeterministicAndHasContrast) {
  TextureStyle style;
  const Texture a = generate_texture(2.0, 1.0, style, 42);
  const Texture b = generate_texture(2.0, 1.0, style, 42);
  const Texture c = generate_texture(2.0, 1.0, style, 43);
  EXPECT_EQ(a.level(0).texels, b.level(0).texels);
  EXPECT_NE(a.level(0).texels, c.level(0).texels);
  int lo = 255, hi = 0;
  for (const auto t : a.level(0).texels) {
    lo = std::min<int>(lo, t);
    hi = std::max<int>(hi, t);
  }
  EXPECT_GT(hi - lo, 150);
  // Full mip chain down to one texel; a coarse footprint samples a blurred level.
  EXPECT_EQ(a.levels(), 1 + static_cast<int>(std::floor(std::log2(a.level(0).width))));
  EXPECT_EQ(a.level(a.levels() - 1).width, 1);
  double spread_fine = 0, spread_coarse = 0;
  for (int i = 0; i < 200; ++i) {
    const double u = 0.05 + 0.0093 * i;
    spread_fine += std::abs(a.sample(u, 0.5, 0.0) - a.sample(u + 0.004, 0.5, 0.0));
    spread_coarse += std::abs(a.sample(u, 0.5, 0.32) - a.sample(u + 0.004, 0.5, 0.32));
  }
  EXPECT_LT(spread_coarse, 0.5 * spread_fine);
}

}  // namespace
}  // namespace licd::sim
