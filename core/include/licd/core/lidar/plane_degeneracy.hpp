#pragma once
// Translations that a scan's planes cannot measure (the paper's parallel-planes case, Sec. V).
//
// A point-to-plane residual measures a clone's translation only along the plane's normal, so
// planes whose normals all lie in one plane (a corridor's walls, floor and ceiling) say nothing
// along the common tangent. Their estimated normals lean by their noise, though, and together
// claim that direction (errors in variables: the false information grows with the spread of
// the normals' errors, and nothing in the filter bounds it). The directions are found from the
// scan's normals and removed from the clones' translation columns of its plane updates, as the
// true Jacobians would have them; the rotations, the calibration and the planes are untouched.
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "licd/core/estimator/ekf_update.hpp"
#include "licd/core/estimator/state.hpp"

namespace licd::lidar {

// Unit normal in G and the information of its direction (1 / rad^2) of each plane a scan
// measures: a wall fitted over metres, or a SLAM plane, counts more than a 15 cm patch.
using WeightedNormal = std::pair<Eigen::Vector3d, double>;

// Directions a (unit, in G) along which every normal is zero within its noise: eigenvectors of
// M = sum_i w_i n_i n_i^T whose eigenvalue, the chi-square of n_i . a = 0 over the planes, is
// below its 99 % quantile. None when the normals span space; the common tangent of parallel
// planes; both tangents of one plane. (An absolute test: a well-known floor does not make a
// wall's normal "small".)
std::vector<Eigen::Vector3d> unmeasured_translations(const std::vector<WeightedNormal>& normals_inG);

// Removes the directions (unit, in G) from the position columns of every LiDAR clone in m.
void remove_unmeasured_translations(estimator::LinearizedMeasurement& m, const estimator::State& state,
                                    const std::vector<Eigen::Vector3d>& directions_inG);

}  // namespace licd::lidar
