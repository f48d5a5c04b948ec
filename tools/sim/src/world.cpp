#include "licd/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "licd/core/config/map_reader.hpp"
#include "licd/sim/random.hpp"

namespace licd::sim {
namespace {

constexpr double kPlanarityTolerance = 1e-3;  // m

Eigen::Vector3d newell_normal(const std::vector<Eigen::Vector3d>& v) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Eigen::Vector3d& a = v[i];
    const Eigen::Vector3d& b = v[(i + 1) % v.size()];
    n += Eigen::Vector3d((a.y() - b.y()) * (a.z() + b.z()), (a.z() - b.z()) * (a.x() + b.x()),
                         (a.x() - b.x()) * (a.y() + b.y()));
  }
  return n;  // |n| = 2 * area
}

double shoelace_area(const std::vector<Eigen::Vector2d>& p) {
  double twice = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d& a = p[i];
    const Eigen::Vector2d& b = p[(i + 1) % p.size()];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * std::abs(twice);
}

Eigen::Matrix2d rot2(double yaw) {
  Eigen::Matrix2d R;
  R << std::cos(yaw), -std::sin(yaw), std::sin(yaw), std::cos(yaw);
  return R;
}

// Distance from a point to an axis-aligned box (centred at the origin, half sizes h).
double box_distance(const Eigen::Vector3d& q, const Eigen::Vector3d& h) {
  return (q.cwiseAbs() - h).cwiseMax(0.0).norm();
}

// Trajectory positions, thinned to one every 5 cm of travel (enough for clearance checks).
std::vector<Eigen::Vector3d> thin(const std::vector<Eigen::Vector3d>& positions) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& p : positions) {
    if (out.empty() || (p - out.back()).norm() > 0.05) out.push_back(p);
  }
  if (out.empty()) out.push_back(Eigen::Vector3d::Zero());
  return out;
}

struct Bounds {
  Eigen::Vector3d lo, hi;
};

Bounds bounds_of(const std::vector<Eigen::Vector3d>& p) {
  Bounds b{p.front(), p.front()};
  for (const auto& x : p) {
    b.lo = b.lo.cwiseMin(x);
    b.hi = b.hi.cwiseMax(x);
  }
  return b;
}

// A yawed cuboid keeps `clearance` from every trajectory position.
bool box_is_clear(const std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& center, const Eigen::Vector3d& size,
                  double yaw, double clearance) {
  const Eigen::Matrix2d R_GtoB = rot2(yaw).transpose();
  for (const auto& p : path) {
    Eigen::Vector3d q;
    q.head<2>() = R_GtoB * (p - center).head<2>();
    q.z() = p.z() - center.z();
    if (box_distance(q, 0.5 * size) < clearance) return false;
  }
  return true;
}

double segment_point_distance(const Eigen::Vector3d& corner, const Eigen::Vector3d& eu, const Eigen::Vector3d& ev,
                              const Eigen::Vector3d& p) {
  // Distance from p to the parallelogram corner + [0,1] eu + [0,1] ev (rectangles: eu ⟂ ev).
  const Eigen::Vector3d d = p - corner;
  const double s = std::clamp(d.dot(eu) / eu.squaredNorm(), 0.0, 1.0);
  const double t = std::clamp(d.dot(ev) / ev.squaredNorm(), 0.0, 1.0);
  return (d - s * eu - t * ev).norm();
}

}  // namespace

Polygon make_rectangle(const Eigen::Vector3d& corner, const Eigen::Vector3d& edge_u, const Eigen::Vector3d& edge_v,
                       double albedo) {
  Polygon p;
  p.vertices_inG = {corner, corner + edge_u, corner + edge_u + edge_v, corner + edge_v};
  p.albedo = albedo;
  return p;
}

void add_box(std::vector<Polygon>& polygons, const Eigen::Vector3d& center_inG, const Eigen::Vector3d& size,
             double yaw, double albedo, bool with_bottom) {
  const Eigen::Vector3d ex(std::cos(yaw) * size.x(), std::sin(yaw) * size.x(), 0.0);
  const Eigen::Vector3d ey(-std::sin(yaw) * size.y(), std::cos(yaw) * size.y(), 0.0);
  const Eigen::Vector3d ez(0.0, 0.0, size.z());
  const Eigen::Vector3d c0 = center_inG - 0.5 * (ex + ey + ez);  // bottom corner
  polygons.push_back(make_rectangle(c0, ex, ez, albedo));
  polygons.push_back(make_rectangle(c0 + ey, ex, ez, albedo));
  polygons.push_back(make_rectangle(c0, ey, ez, albedo));
  polygons.push_back(make_rectangle(c0 + ex, ey, ez, albedo));
  polygons.push_back(make_rectangle(c0 + ez, ex, ey, albedo));
  if (with_bottom) polygons.push_back(make_rectangle(c0, ex, ey, albedo));
}

PolygonGeometry make_geometry(const Polygon& polygon) {
  const auto& v = polygon.vertices_inG;
  if (v.size() < 3) throw std::invalid_argument("polygon has fewer than 3 vertices");
  for (const auto& x : v) {
    if (!x.allFinite()) throw std::invalid_argument("polygon has a non-finite vertex");
  }
  const Eigen::Vector3d n_raw = newell_normal(v);
  if (n_raw.norm() < 1e-9) throw std::invalid_argument("polygon has zero area");
  PolygonGeometry g;
  g.n_inG = n_raw.normalized();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& x : v) mean += x;
  mean /= static_cast<double>(v.size());
  g.d = g.n_inG.dot(mean);
  for (const auto& x : v) {
    if (std::abs(g.n_inG.dot(x) - g.d) > kPlanarityTolerance) {
      throw std::invalid_argument("polygon is not planar (1 mm tolerance)");
    }
  }
  // In-plane axes: u along the first edge of non-zero length.
  Eigen::Vector3d u = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < v.size() && u.norm() < 1e-9; ++i) u = v[(i + 1) % v.size()] - v[i];
  u -= u.dot(g.n_inG) * g.n_inG;
  g.u_inG = u.normalized();
  g.v_inG = g.n_inG.cross(g.u_inG);
  // 2D outline and its bounding box; the texture origin is the box corner, on the plane.
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  std::vector<Eigen::Vector2d> outline;
  for (const auto& x : v) {
    const Eigen::Vector3d r = x - mean;
    outline.emplace_back(r.dot(g.u_inG), r.dot(g.v_inG));
    lo = lo.cwiseMin(outline.back());
    hi = hi.cwiseMax(outline.back());
  }
  const Eigen::Vector3d mean_on_plane = mean - (g.n_inG.dot(mean) - g.d) * g.n_inG;
  g.origin_inG = mean_on_plane + lo.x() * g.u_inG + lo.y() * g.v_inG;
  for (auto& q : outline) q -= lo;
  g.u_max = hi.x() - lo.x();
  g.v_max = hi.y() - lo.y();
  const double box_area = g.u_max * g.v_max;
  g.is_box_aligned = std::abs(shoelace_area(outline) - box_area) <= 1e-9 * std::max(1.0, box_area);
  g.outline = std::move(outline);
  g.center_inG = g.origin_inG + 0.5 * g.u_max * g.u_inG + 0.5 * g.v_max * g.v_inG;
  for (const auto& x : v) g.radius = std::max(g.radius, (x - g.center_inG).norm());
  return g;
}

World::World(std::string name, std::vector<Polygon> polygons, const TextureStyle& style, std::uint64_t seed)
    : name_(std::move(name)), polygons_(std::move(polygons)) {
  geometry_.reserve(polygons_.size());
  textures_.reserve(polygons_.size());
  const std::uint64_t texture_seed = derive_seed(seed, "texture");
  double texel_area = 0.0;  // m^2 of texture at the style's texel size
  for (std::size_t i = 0; i < polygons_.size(); ++i) {
    try {
      geometry_.push_back(make_geometry(polygons_[i]));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("world '" + name_ + "', polygon " + std::to_string(i) + ": " + e.what());
    }
    const double t = polygons_[i].texel_size_m > 0.0 ? polygons_[i].texel_size_m : style.texel_size_m;
    texel_area += (geometry_[i].u_max + t) * (geometry_[i].v_max + t) / (t * t);
  }
  // Memory budget: scale every texel up when the whole world would exceed it.
  const double scale = texel_area > kMaxWorldTexels ? std::sqrt(texel_area / kMaxWorldTexels) : 1.0;
  for (std::size_t i = 0; i < polygons_.size(); ++i) {
    TextureStyle s = style;
    s.texel_size_m *= scale;
    s.mean_gray = 255.0 * std::clamp(polygons_[i].albedo, 0.0, 1.0);
    s.plain = !polygons_[i].textured;
    if (polygons_[i].texel_size_m > 0.0) s.texel_size_m = polygons_[i].texel_size_m * scale;
    textures_.push_back(generate_texture(geometry_[i].u_max, geometry_[i].v_max, s, texture_seed + i));
  }
}

World make_room_world(const std::vector<Eigen::Vector3d>& positions_inG, const WorldOptions& options,
                      std::uint64_t seed) {
  const std::vector<Eigen::Vector3d> path = thin(positions_inG);
  const Bounds b = bounds_of(path);
  Eigen::Vector3d lo = b.lo - Eigen::Vector3d(options.wall_margin_m, options.wall_margin_m, options.floor_margin_m);
  Eigen::Vector3d hi = b.hi + Eigen::Vector3d(options.wall_margin_m, options.wall_margin_m, options.ceiling_margin_m);
  // At least a 6 x 6 x 2.8 m room.
  const Eigen::Vector3d min_size(6.0, 6.0, 2.8);
  const Eigen::Vector3d grow = (min_size - (hi - lo)).cwiseMax(0.0);
  lo.head<2>() -= 0.5 * grow.head<2>();
  hi.head<2>() += 0.5 * grow.head<2>();
  hi.z() += grow.z();
  const Eigen::Vector3d size = hi - lo;

  std::vector<Polygon> polygons;
  const Eigen::Vector3d ex(size.x(), 0, 0), ey(0, size.y(), 0), ez(0, 0, size.z());
  polygons.push_back(make_rectangle(lo, ex, ey, 0.45));       // floor
  polygons.push_back(make_rectangle(lo + ez, ex, ey, 0.75));  // ceiling
  polygons.push_back(make_rectangle(lo, ex, ez, 0.6));        // walls
  polygons.push_back(make_rectangle(lo + ey, ex, ez, 0.55));
  polygons.push_back(make_rectangle(lo, ey, ez, 0.65));
  polygons.push_back(make_rectangle(lo + ex, ey, ez, 0.5));

  Rng rng(derive_seed(seed, "world-layout"));
  const double inset = 0.3;
  auto random_xy = [&]() {
    return Eigen::Vector2d(rng.uniform(lo.x() + inset, hi.x() - inset), rng.uniform(lo.y() + inset, hi.y() - inset));
  };
  const int kTries = 40;
  // Pillars, floor to ceiling.
  for (int placed = 0, tries = 0; placed < 4 && tries < kTries * 4; ++tries) {
    const double w = rng.uniform(0.3, 0.6);
    const double yaw = rng.uniform(0.0, 1.5707963);
    const Eigen::Vector2d xy = random_xy();
    const Eigen::Vector3d c(xy.x(), xy.y(), lo.z() + 0.5 * size.z());
    const Eigen::Vector3d s(w, w, size.z());
    if (!box_is_clear(path, c, s, yaw, options.clearance_m)) continue;
    add_box(polygons, c, s, yaw, rng.uniform(0.35, 0.8), false);
    polygons.resize(polygons.size() - 1);  // no top face: it would lie in the ceiling
    ++placed;
  }
  // Boxes on the floor at random yaw: many non-parallel normals.
  for (int placed = 0, tries = 0; placed < 6 && tries < kTries * 6; ++tries) {
    const Eigen::Vector3d s(rng.uniform(0.4, 1.4), rng.uniform(0.4, 1.4), rng.uniform(0.3, 1.3));
    const double yaw = rng.uniform(0.0, 3.14159265);
    const Eigen::Vector2d xy = random_xy();
    const Eigen::Vector3d c(xy.x(), xy.y(), lo.z() + 0.5 * s.z());
    if (!box_is_clear(path, c, s, yaw, options.clearance_m)) continue;
    add_box(polygons, c, s, yaw, rng.uniform(0.3, 0.8), false);
    ++placed;
  }
  // Tilted panels leaning against the walls (30-60 degrees from the floor).
  for (int placed = 0, tries = 0; placed < 4 && tries < kTries * 4; ++tries) {
    const int wall = static_cast<int>(rng.below(4));
    const double width = rng.uniform(1.0, 2.5);
    const double tilt = rng.uniform(0.52, 1.05);
    const double height = std::min(rng.uniform(1.0, 2.2), size.z() - 0.1);
    const double depth = height / std::tan(tilt);
    // Wall frame: along (tangent), out of the wall into the room (inward), base point.
    Eigen::Vector3d along, inward, base;
    const bool x_wall = wall < 2;
    const double span = x_wall ? size.y() : size.x();
    if (span < width + 0.2) continue;
    const double offset = rng.uniform(0.1, span - width - 0.1);
    switch (wall) {
      case 0: along = {0, 1, 0}; inward = {1, 0, 0}; base = {lo.x(), lo.y() + offset, lo.z()}; break;
      case 1: along = {0, 1, 0}; inward = {-1, 0, 0}; base = {hi.x(), lo.y() + offset, lo.z()}; break;
      case 2: along = {1, 0, 0}; inward = {0, 1, 0}; base = {lo.x() + offset, lo.y(), lo.z()}; break;
      default: along = {1, 0, 0}; inward = {0, -1, 0}; base = {lo.x() + offset, hi.y(), lo.z()}; break;
    }
    const Eigen::Vector3d foot = base + depth * inward;
    const Eigen::Vector3d eu = width * along;
    const Eigen::Vector3d ev = base + Eigen::Vector3d(0, 0, height) - foot;
    bool clear = true;
    for (const auto& p : path) {
      if (segment_point_distance(foot, eu, ev, p) < options.clearance_m) {
        clear = false;
        break;
      }
    }
    if (!clear) continue;
    polygons.push_back(make_rectangle(foot, eu, ev, rng.uniform(0.35, 0.8)));
    ++placed;
  }
  return World("room", std::move(polygons), options.texture, seed);
}

World make_corridor_world(const std::vector<Eigen::Vector3d>& positions_inG, const WorldOptions& options,
                          std::uint64_t seed) {
  const std::vector<Eigen::Vector3d> path = thin(positions_inG);
  // Main horizontal direction by PCA of the positions.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : path) mean += p.head<2>();
  mean /= static_cast<double>(path.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : path) cov += (p.head<2>() - mean) * (p.head<2>() - mean).transpose();
  const double angle = 0.5 * std::atan2(2.0 * cov(0, 1), cov(0, 0) - cov(1, 1));
  const Eigen::Vector3d axis(std::cos(angle), std::sin(angle), 0.0);
  const Eigen::Vector3d lateral(-axis.y(), axis.x(), 0.0);
  double s_lo = 1e300, s_hi = -1e300, l_lo = 1e300, l_hi = -1e300, z_lo = 1e300, z_hi = -1e300;
  for (const auto& p : path) {
    const Eigen::Vector3d r = p - Eigen::Vector3d(mean.x(), mean.y(), 0.0);
    s_lo = std::min(s_lo, r.dot(axis));
    s_hi = std::max(s_hi, r.dot(axis));
    l_lo = std::min(l_lo, r.dot(lateral));
    l_hi = std::max(l_hi, r.dot(lateral));
    z_lo = std::min(z_lo, p.z());
    z_hi = std::max(z_hi, p.z());
  }
  const double side = std::max(0.8, 0.5 * options.wall_margin_m);
  l_lo -= side;
  l_hi += side;
  const double floor_z = z_lo - options.floor_margin_m;
  const double height = std::max(2.6, z_hi + options.ceiling_margin_m - floor_z);
  // Open ends beyond the VLP-16's 100 m range; 10 m segments keep texels fine near the path
  // and coarser far away.
  const double kBeyond = 110.0;
  const double kSegment = 10.0;
  const Eigen::Vector3d origin = Eigen::Vector3d(mean.x(), mean.y(), floor_z);
  const Eigen::Vector3d up(0, 0, height);
  const Eigen::Vector3d across = (l_hi - l_lo) * lateral;
  std::vector<Polygon> polygons;
  for (double s = s_lo - kBeyond; s < s_hi + kBeyond; s += kSegment) {
    const double len = std::min(kSegment, s_hi + kBeyond - s);
    const Eigen::Vector3d c0 = origin + s * axis + l_lo * lateral;
    const Eigen::Vector3d along = len * axis;
    const bool near = s + len > s_lo - 20.0 && s < s_hi + 20.0;
    const double texel = near ? 0.0 : 0.04;
    const std::size_t first = polygons.size();
    polygons.push_back(make_rectangle(c0, along, across, 0.45));            // floor
    polygons.push_back(make_rectangle(c0 + up, along, across, 0.75));       // ceiling
    polygons.push_back(make_rectangle(c0, along, up, 0.6));                 // wall
    polygons.push_back(make_rectangle(c0 + across, along, up, 0.55));       // wall
    for (std::size_t i = first; i < polygons.size(); ++i) polygons[i].texel_size_m = texel;
  }
  return World("corridor", std::move(polygons), options.texture, seed);
}

World load_world_yaml(const std::filesystem::path& path, const TextureStyle& style, std::uint64_t seed) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("world file " + path.string() + ": cannot be opened");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_world_yaml(text.str(), "world file " + path.string(), style, seed, path.stem().string());
}

namespace {

Polygon read_polygon(config::MapReader& p) {
  Polygon poly;
  for (const auto& v : p.number_lists<3>("vertices", -kMaxWorldCoordinate, kMaxWorldCoordinate, kMaxPolygonVertices)) {
    poly.vertices_inG.emplace_back(v[0], v[1], v[2]);
  }
  poly.albedo = p.number("albedo", 0.0, 1.0, poly.albedo);
  poly.textured = p.boolean("textured", poly.textured);
  return poly;
}

void read_box(config::MapReader& b, std::vector<Polygon>& polygons) {
  const auto center = b.numbers<3>("center", -kMaxWorldCoordinate, kMaxWorldCoordinate, std::nullopt);
  const auto size = b.numbers<3>("size", 1e-6, kMaxWorldCoordinate, std::nullopt);
  const double yaw = b.number("yaw", -1e3, 1e3, 0.0);
  const double albedo = b.number("albedo", 0.0, 1.0, 0.5);
  const bool bottom = b.boolean("bottom", false);
  add_box(polygons, Eigen::Vector3d(center[0], center[1], center[2]), Eigen::Vector3d(size[0], size[1], size[2]),
          yaw, albedo, bottom);
}

}  // namespace

World parse_world_yaml(const std::string& text, const std::string& where, const TextureStyle& style,
                       std::uint64_t seed, const std::string& default_name) {
  // The limits every configuration has (licd/core/config/map_reader.hpp), at a world's size.
  if (const auto problem = config::yaml_text_problem(text, config::kMaxWorldBytes)) {
    throw std::runtime_error(where + ": " + *problem);
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(where + ": " + e.what());
  }
  config::Issues issues;
  TextureStyle s = style;
  std::vector<Polygon> polygons;
  std::string name;
  {
    config::MapReader doc(root, "", issues);
    name = doc.string("name", default_name);
    config::MapReader texture = doc.child("texture");
    s.texel_size_m = texture.number("texel_size", 0.001, 10.0, s.texel_size_m);
    s.patches_per_m2 = texture.number("patches_per_m2", 0.0, 1000.0, s.patches_per_m2);
    doc.for_each("polygons", kMaxWorldPolygons, [&](config::MapReader& p) { polygons.push_back(read_polygon(p)); });
    doc.for_each("boxes", kMaxWorldPolygons, [&](config::MapReader& b) { read_box(b, polygons); });
  }  // unknown keys are reported here
  if (!issues.empty()) throw std::runtime_error(where + ": " + config::ConfigError(std::move(issues)).what());
  if (polygons.empty()) throw std::runtime_error(where + ": no polygons");
  if (polygons.size() > kMaxWorldPolygons) throw std::runtime_error(where + ": too many polygons");
  try {
    return World(name, std::move(polygons), s, seed);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(where + ": " + e.what());
  }
}

}  // namespace licd::sim
