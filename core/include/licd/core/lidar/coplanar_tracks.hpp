#pragma once
// Finished MSCKF tracks that lie on one plane are fitted and used as one plane.
//
// A small patch's fitted normal leans by its fit noise (degrees for a 15 cm triangle at 3 cm
// point noise), and its MSCKF rows claim translation along the plane's tangents in proportion:
// H^T H of a plane fitted to its own points is biased by the fit covariance (errors in
// variables). For one plane that is harmless; parallel patches - a corridor's walls, floor and
// ceiling - claim the translation along their common tangent, the corridor's axis, which no
// plane measures. Fitted together, the patches of one wall have a normal good to the wall's
// extent, and the false information falls with its square (docs/lidar.md, corridor).
#include <cstddef>
#include <vector>

#include "licd/core/estimator/state.hpp"
#include "licd/core/lidar/plane_geometry.hpp"
#include "licd/core/lidar/plane_tracker.hpp"

namespace licd::lidar {

struct CoplanarOptions {
  double point_sigma_m = 0.03;
  double max_plane_rms_m = 0.1;  // fits with a larger point RMS are rejected
  // A track joins a group when fitting them together adds less than this to the chi-square of
  // the separate fits (3 dof: one plane's parameters fewer); 0 keeps every track on its own.
  double merge_chi2 = 11.34;     // chi2(3), 99 %
  double max_angle_deg = 45.0;   // only groups this close in normal are tried
};

struct PlaneGroup {
  PlaneTrack track;                  // the members' observations, frame by frame
  PlaneFit fit;                      // in the oldest frame of `track`
  std::vector<std::size_t> members;  // indices into the input tracks
};

struct CoplanarGroups {
  std::vector<PlaneGroup> groups;
  int rejected_fit = 0;  // tracks without a plane fit within max_plane_rms_m
};

// Greedy, in input order (longest tracks first): each track joins the group it adds the least
// chi-square to, below merge_chi2, or starts its own. Fits use the current estimates.
CoplanarGroups group_coplanar_tracks(const estimator::State& state, const std::vector<PlaneTrack>& tracks,
                                     const CoplanarOptions& options);

// Sum of the squared whitened point-to-plane distances of a fit.
double fit_chi2(const PlaneFit& fit, double point_sigma_m);

// The observations of a and b, frame by frame (a's id).
PlaneTrack merge_tracks(const PlaneTrack& a, const PlaneTrack& b);

}  // namespace licd::lidar
