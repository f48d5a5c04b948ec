#include "licd/core/estimator/visual_update.hpp"

#include "licd/core/cpu_timer.hpp"
#include "licd/core/estimator/clone_ops.hpp"
#include "licd/core/estimator/landmark_ops.hpp"

namespace licd::estimator {

namespace {

struct Candidates {
  std::vector<const FeatureTrack*> msckf;
  std::vector<TrackId> slam_new;
};

// Tracks that ended, and tracks reaching the clone about to leave the window: those spanning
// the whole window become SLAM points while there is room, the others MSCKF features.
Candidates select_candidates(const State& state, const FeatureDatabase& db, double t_frame,
                             const VisualUpdateOptions& options) {
  Candidates c;
  const int cam = options.points.measurement.camera_id;
  const bool window_full = static_cast<int>(state.camera_clones.size()) > options.max_clones;
  const double t_oldest = state.camera_clones.empty() ? t_frame : state.camera_clones.begin()->first;
  int slam_room = options.max_slam_points - static_cast<int>(state.slam_points.size());
  for (const auto& [id, track] : db.tracks()) {
    if (state.slam_points.count(id) != 0) continue;
    if (track.at(t_frame, cam) == nullptr) {
      c.msckf.push_back(&track);
    } else if (window_full && track.at(t_oldest, cam) != nullptr) {
      if (slam_room > 0 && static_cast<int>(track.size()) >= options.max_clones) {
        c.slam_new.push_back(id);
        --slam_room;
      } else {
        c.msckf.push_back(&track);
      }
    }
  }
  return c;
}

}  // namespace

VisualUpdateStats visual_update(State& state, FeatureDatabase& db, double t_frame,
                                const VisualUpdateOptions& options) {
  VisualUpdateStats stats;
  StageTimer timer;
  const int cam = options.points.measurement.camera_id;
  const Candidates c = select_candidates(state, db, t_frame, options);

  stats.msckf = msckf_update(state, c.msckf, options.points);
  std::vector<TrackId> used;
  for (const FeatureTrack* t : c.msckf) used.push_back(t->id);
  db.remove_tracks(used);
  stats.msckf_ms = timer.lap_ms();

  stats.slam = slam_update(state, db, t_frame, options.points);
  std::vector<std::uint64_t> lost;
  for (const auto& [id, point] : state.slam_points) {
    const FeatureTrack* track = db.find(id);
    if (track == nullptr || track->at(t_frame, cam) == nullptr) {
      lost.push_back(id);
    } else if (point.updates >= options.max_slam_updates || point.failed_gate) {
      // Its track restarts as a new one from the next frame on. A failed gate means the track
      // left the point (slide, occlusion edge): later observations would drag the point and
      // the poses after it, so it goes too (OpenVINS marginalizes such SLAM features as well).
      lost.push_back(id);
      ++stats.slam_retired;
    }
  }
  for (std::uint64_t id : lost) remove_point(state, id);
  db.remove_tracks(lost);
  stats.slam_lost = static_cast<int>(lost.size());

  for (TrackId id : c.slam_new) {
    const FeatureTrack* track = db.find(id);
    if (track != nullptr && initialize_slam_point(state, id, *track, options.points)) {
      ++stats.slam_inserted;
    } else {
      db.remove_tracks({id});
    }
  }
  stats.slam_ms = timer.lap_ms();

  while (static_cast<int>(state.camera_clones.size()) > options.max_clones) {
    const double t_oldest = state.camera_clones.begin()->first;
    marginalize_clone(state, state.camera_clones, t_oldest);
    db.remove_measurements_at(t_oldest);
    ++stats.clones_marginalized;
  }
  // Observations older than the window (e.g. of a rolled-back frame) can never be used.
  if (!state.camera_clones.empty()) {
    db.remove_measurements_older_than(state.camera_clones.begin()->first);
  }
  stats.marginalization_ms = timer.lap_ms();
  return stats;
}

}  // namespace licd::estimator
