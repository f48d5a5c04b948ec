#include "licd/core/lidar/plane_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include <nanoflann.hpp>

#include "licd/core/estimator/ekf_update.hpp"

namespace licd::lidar {
namespace {

struct CloudAdaptor {
  const std::vector<Eigen::Vector3d>& pts;
  std::size_t kdtree_get_point_count() const { return pts.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t dim) const { return pts[i](static_cast<Eigen::Index>(dim)); }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, CloudAdaptor>,
                                                   CloudAdaptor, 3, std::size_t>;

// The newest frame's planar points with a kd-tree and the used flags of Algorithm 1.
class Frame {
 public:
  Frame(const PlanarPoints& planar, const TrackingOptions& o)
      : planar_(planar), o_(o), adaptor_{planar.p_inL}, tree_(3, adaptor_, nanoflann::KDTreeSingleIndexAdaptorParams(10)),
        used_(planar.size(), 0) {
    if (planar.size() > 0) tree_.buildIndex();
  }

  // Nearest planar point to q; -1 if none within the match distance.
  int nearest(const Eigen::Vector3d& q) const {
    if (planar_.size() == 0) return -1;
    std::size_t idx = 0;
    double d2 = 0.0;
    tree_.knnSearch(q.data(), 1, &idx, &d2);
    return d2 < o_.max_match_distance_m * o_.max_match_distance_m ? static_cast<int>(idx) : -1;
  }

  // k (same ring) and l (adjacent ring), the nearest to j at least min_patch_side away; m (if
  // asked) a second adjacent-ring point, to check a seed's planarity.
  bool patch(int j, int& k, int& l, int* m = nullptr) {
    const Eigen::Vector3d& pj = planar_.p_inL[static_cast<std::size_t>(j)];
    const int ring_j = planar_.ring[static_cast<std::size_t>(j)];
    hits_.clear();
    const double r = o_.max_match_distance_m;
    tree_.radiusSearch(pj.data(), r * r, hits_, nanoflann::SearchParams(32, 0.0f, true));
    k = l = -1;
    if (m != nullptr) *m = -1;
    const double min2 = o_.min_patch_side_m * o_.min_patch_side_m;
    for (const auto& [idx, d2] : hits_) {
      if (d2 < min2) continue;
      const int ring = planar_.ring[idx];
      const int i = static_cast<int>(idx);
      if (k < 0 && ring == ring_j) {
        k = i;
      } else if (std::abs(ring - ring_j) == 1) {
        if (l < 0) {
          l = i;
        } else if (m != nullptr && *m < 0) {
          *m = i;
        }
      }
      if (k >= 0 && l >= 0 && (m == nullptr || *m >= 0)) return true;
    }
    return false;
  }

  const Eigen::Vector3d& point(int i) const { return planar_.p_inL[static_cast<std::size_t>(i)]; }
  bool used(int i) const { return used_[static_cast<std::size_t>(i)] != 0; }
  void use(int i) { used_[static_cast<std::size_t>(i)] = 1; }
  std::size_t size() const { return planar_.size(); }

 private:
  const PlanarPoints& planar_;
  const TrackingOptions& o_;
  CloudAdaptor adaptor_;
  KdTree tree_;
  std::vector<char> used_;
  std::vector<std::pair<std::size_t, double>> hits_;
};

double distance_to_plane(const Triangle& t, const Eigen::Vector3d& p) {
  const auto n = triangle_normal(t);
  return n ? std::abs(n->dot(p - t[0])) : std::numeric_limits<double>::infinity();
}

bool within(const std::vector<Eigen::Vector3d>& pts, double max_d) {
  for (std::size_t a = 0; a < pts.size(); ++a) {
    for (std::size_t b = a + 1; b < pts.size(); ++b) {
      if ((pts[a] - pts[b]).squaredNorm() > max_d * max_d) return false;
    }
  }
  return true;
}

Eigen::Matrix3d lidar_frame_pose_rotation(const estimator::Clone& c, const estimator::State& state) {
  return c.pose.R_ItoG * state.lidar_calib.R_StoI;
}

// The SLAM plane of a track seen from clone b: point-to-plane distances of new points.
struct SlamPlaneGate {
  bool active = false;
  RelativePose T_BtoA{Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()};
  Eigen::Vector3d n_inA = Eigen::Vector3d::UnitZ();
  double d_A = 0.0;
  double max_distance = 0.0;
  bool accepts(const Triangle& tri) const {
    if (!active) return true;
    for (const Eigen::Vector3d& p : tri) {
      if (std::abs(n_inA.dot(T_BtoA.apply(p)) - d_A) > max_distance) return false;
    }
    return true;
  }
};

SlamPlaneGate slam_plane_gate(const estimator::State& state, const PlaneTrack& tr, const estimator::Clone& b,
                              const TrackingOptions& o) {
  SlamPlaneGate g;
  if (!tr.slam) return g;
  const auto plane = state.slam_planes.find(tr.id);
  if (plane == state.slam_planes.end()) return g;
  const auto a = state.lidar_clones.find(plane->second.anchor_time);
  if (a == state.lidar_clones.end()) return g;
  g.active = true;
  g.T_BtoA = relative_lidar_pose(a->second.pose, b.pose, state.lidar_calib);
  g.d_A = plane->second.pi_inA.norm();
  g.n_inA = plane->second.pi_inA / g.d_A;
  // Plus 3 sigma of the newest clone's position relative to the anchor along the normal: the
  // prediction itself is uncertain (large after a gap in the LiDAR data).
  const Eigen::Vector3d n_inG = lidar_frame_pose_rotation(a->second, state) * g.n_inA;
  const int ia = a->second.var.index + 3, ib = b.var.index + 3;
  const Eigen::Matrix3d P_rel = state.P.block<3, 3>(ib, ib) + state.P.block<3, 3>(ia, ia) -
                                state.P.block<3, 3>(ib, ia) - state.P.block<3, 3>(ia, ib);
  const double var_rel = std::max(0.0, n_inG.dot(P_rel * n_inG));
  g.max_distance = std::sqrt(std::pow(o.slam_point_gate_sigma * o.point_sigma_m, 2) + 9.0 * var_rel);
  return g;
}

}  // namespace

void PlaneTracker::clear() {
  tracks_.clear();
  lost_.clear();
  has_frame_ = false;
}

void PlaneTracker::drop_frame(double t) {
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    it->second.points.erase(t);
    it = it->second.points.empty() ? tracks_.erase(it) : std::next(it);
  }
}

TrackingStats PlaneTracker::track(const estimator::State& state, double t_new,
                                  const PlanarPoints& planar) {
  TrackingStats stats;
  lost_.clear();
  const auto b = state.lidar_clones.find(t_new);
  Frame frame(planar, options_);
  const bool continuable = b != state.lidar_clones.end() && has_frame_ &&
                           state.lidar_clones.count(last_frame_) > 0 && last_frame_ < t_new;
  if (continuable) {
    const estimator::Clone& a = state.lidar_clones.at(last_frame_);
    const RelativePose T_AtoB = relative_lidar_pose(b->second.pose, a.pose, state.lidar_calib);
    const Eigen::Matrix3d P_rot = relative_rotation_covariance(state, a, b->second);
    const double chi2 = options_.normal_chi2_multiplier * estimator::chi2_quantile_95(2);
    // Longest tracks first: they carry the most information and SLAM planes keep their points.
    std::vector<PlaneTrack*> order;
    for (auto& [id, tr] : tracks_) {
      if (tr.last_time == last_frame_) order.push_back(&tr);
    }
    std::stable_sort(order.begin(), order.end(), [](const PlaneTrack* x, const PlaneTrack* y) {
      return x->slam != y->slam ? x->slam : x->frames() > y->frames();
    });
    for (PlaneTrack* tr : order) {
      const std::vector<Eigen::Vector3d>& prev = tr->points.at(last_frame_);
      const SlamPlaneGate gate = slam_plane_gate(state, *tr, b->second, options_);
      std::vector<Eigen::Vector3d> matched;
      Triangle first{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
      const int queries = std::min<int>(options_.max_queries_per_track, static_cast<int>(prev.size()));
      for (int q = 0; q < queries; ++q) {
        // Spread the queries over the track's points of the previous frame.
        const Eigen::Vector3d p_i = T_AtoB.apply(prev[static_cast<std::size_t>(q) * prev.size() / static_cast<std::size_t>(queries)]);
        ++stats.queries;
        const int j = frame.nearest(p_i);
        int k = -1, l = -1;
        if (j < 0 || !frame.patch(j, k, l) ||
            !within({p_i, frame.point(j), frame.point(k), frame.point(l)}, options_.max_match_distance_m)) {
          ++stats.rejected_distance;
          continue;
        }
        if (frame.used(j) || frame.used(k) || frame.used(l)) {
          ++stats.rejected_used;
          continue;
        }
        const Triangle tri{frame.point(j), frame.point(k), frame.point(l)};
        if (distance_to_plane(tri, p_i) > options_.max_plane_distance_m) {
          ++stats.rejected_plane_distance;
          continue;
        }
        if (!gate.accepts(tri)) {
          ++stats.rejected_slam_plane;
          continue;
        }
        // Sec. III-C: the normals of the track's last triangle and of the candidate agree.
        const NormalTest test = normal_test(tr->last_triangle, tri, T_AtoB.R_XtoA.transpose(), P_rot,
                                            options_.point_sigma_m, chi2);
        if (!test.pass) {
          ++stats.rejected_normal;
          continue;
        }
        for (int idx : {j, k, l}) frame.use(idx);
        if (matched.empty()) first = tri;
        matched.insert(matched.end(), tri.begin(), tri.end());
        ++stats.matched;
      }
      if (matched.empty()) continue;
      tr->points[t_new] = std::move(matched);
      tr->last_triangle = first;
      tr->last_time = t_new;
      stats.tracked_points += static_cast<int>(tr->points[t_new].size());
      ++stats.tracks_continued;
    }
  }
  // Tracks not continued into the newest frame are finished.
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    if (it->second.last_time != t_new) {
      lost_.push_back(std::move(it->second));
      it = tracks_.erase(it);
      ++stats.tracks_lost;
    } else {
      ++it;
    }
  }
  // Seeds: unused planar points of the newest frame with a patch of their own, spread over
  // the scan (planar points are in ring-region order).
  const int room = std::min(options_.max_new_tracks_per_frame,
                            options_.max_tracks - static_cast<int>(tracks_.size()));
  if (b != state.lidar_clones.end() && room > 0 && frame.size() > 0) {
    const std::size_t stride = std::max<std::size_t>(1, frame.size() / static_cast<std::size_t>(room));
    for (std::size_t s = 0; s < frame.size() && stats.tracks_new < room; s += stride) {
      const int j = static_cast<int>(s);
      int k = -1, l = -1, m = -1;
      if (frame.used(j) || !frame.patch(j, k, l, &m) || frame.used(k) || frame.used(l)) continue;
      const Triangle tri{frame.point(j), frame.point(k), frame.point(l)};
      // A seed has no earlier normal to agree with: a fourth point must lie on its plane.
      if (!within({tri[0], tri[1], tri[2], frame.point(m)}, options_.max_match_distance_m) ||
          !triangle_normal(tri, 1e-4) ||
          distance_to_plane(tri, frame.point(m)) > options_.max_plane_distance_m) {
        continue;
      }
      for (int idx : {j, k, l}) frame.use(idx);
      PlaneTrack tr;
      tr.id = next_id_++;
      tr.points[t_new] = {tri[0], tri[1], tri[2]};
      tr.last_triangle = tri;
      tr.last_time = t_new;
      tracks_[tr.id] = std::move(tr);
      ++stats.tracks_new;
      stats.tracked_points += 3;
    }
  }
  if (b != state.lidar_clones.end()) {
    last_frame_ = t_new;
    has_frame_ = true;
  }
  return stats;
}

}  // namespace licd::lidar
