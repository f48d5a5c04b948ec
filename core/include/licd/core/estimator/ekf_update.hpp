#pragma once
// Generic EKF update machinery over a sparse set of state variables. Measurements are passed
// WHITENED (noise covariance I): callers divide residual and Jacobian rows by their noise
// standard deviation. Everything here is deterministic (Householder QR, LDLT).
#include <Eigen/Core>

#include "licd/core/estimator/covariance_ops.hpp"
#include "licd/core/estimator/state.hpp"

namespace licd::estimator {

// r = H dx + n, n ~ N(0, I), H over the sparse variables H.vars.
struct LinearizedMeasurement {
  Eigen::VectorXd r;
  SparseJacobian H;
  int rows() const { return static_cast<int>(r.size()); }
};

// Left-nullspace projection (Eq. (9)-(10)): with Householder QR of H_f (m x k, full column
// rank), keeps the last m - k rows of Q^T [H_x | r], removing the dependency on the landmark.
// The whitened noise stays white because Q is orthonormal. Returns false if m <= k.
bool nullspace_project(const Eigen::MatrixXd& H_f, Eigen::MatrixXd& H_x, Eigen::VectorXd& r);

// Measurement compression: when there are more rows than columns, replaces (H, r) by the
// n x n triangular factor of H's QR and the matching rows of Q^T r (same information).
void compress(Eigen::MatrixXd& H, Eigen::VectorXd& r);

// 95th percentile of the chi-square distribution with dof degrees of freedom (dof >= 1).
double chi2_quantile_95(int dof);

// r^T (H P H^T + I)^{-1} r. A tall H (more rows than columns) is compressed first and the
// residual outside its range added: the same value from an n x n solve.
double mahalanobis_squared(const State& state, const LinearizedMeasurement& m);
// Mahalanobis test at 95% (threshold scaled by multiplier).
bool passes_chi2(const State& state, const LinearizedMeasurement& m, double multiplier = 1.0);

// Stacks measurements over possibly different variable sets into one.
LinearizedMeasurement stack(const std::vector<LinearizedMeasurement>& parts);

// Standard EKF update: K = P H^T S^{-1}, x <- x [+] K r, P <- P - K S K^T; a tall H is
// compressed first (the same information).
void ekf_update(State& state, const LinearizedMeasurement& m);

// Iterated EKF step (Gauss-Newton on the prior and the measurement): with m linearized at
// `state`, replaces state by prior [+] K (r + H (state [-] prior)), K = P0 H^T S^-1, and P by
// P0 - K S K^T, P0 the prior's covariance. At state == prior it is ekf_update.
void iterated_ekf_update(State& state, const State& prior, const LinearizedMeasurement& m);

// a [-] b: the correction dx with apply_correction(b, dx) == a (a, b with the same variables).
Eigen::VectorXd state_difference(const State& a, const State& b);

// Largest position (m) and rotation (rad) entries of a correction of the IMU and the clones.
struct CorrectionSize {
  double position_m = 0.0;
  double rotation_rad = 0.0;
};
CorrectionSize correction_size(const State& state, const Eigen::VectorXd& dx);

// Applies an error-state correction dx (dimension() long) with the state's conventions:
// right perturbation for rotations, additive otherwise.
void apply_correction(State& state, const Eigen::VectorXd& dx);

}  // namespace licd::estimator
