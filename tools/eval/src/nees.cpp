#include "licd/eval/nees.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <ostream>
#include <limits>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "line_parsing.hpp"
#include "licd/eval/metrics.hpp"

namespace licd::eval {

namespace {

constexpr std::size_t kCovarianceFields = 37;  // t + 36 entries
constexpr double kSymmetryTolerance = 1e-6;  // relative to the largest entry

// Reason the covariance cannot be a covariance, empty when it can. Singular or indefinite
// blocks are not rejected here: a filter may report an exactly known pose (zero covariance)
// at its first update; nees() counts those as singular instead of failing the whole file.
std::string check_covariance(const Matrix6d& P) {
  const double scale = std::max(P.cwiseAbs().maxCoeff(), 1e-300);
  if ((P - P.transpose()).cwiseAbs().maxCoeff() > kSymmetryTolerance * scale) {
    return "covariance is not symmetric";
  }
  if (P.diagonal().minCoeff() < 0.0) return "negative variance on the diagonal";
  return {};
}

}  // namespace

CovarianceReadResult parse_covariance(std::istream& in) {
  CovarianceReadResult result;
  const auto parse = [&](const std::vector<std::string_view>& fields) -> std::string {
    double v[kCovarianceFields];
    for (std::size_t k = 0; k < kCovarianceFields; ++k) {
      if (!detail::parse_finite(fields[k], v[k])) return "not a finite number";
    }
    StampedCovariance entry;
    entry.t = v[0];
    for (int k = 0; k < 36; ++k) entry.P(k / 6, k % 6) = v[k + 1];
    if (std::string why = check_covariance(entry.P); !why.empty()) return why;
    entry.P = 0.5 * (entry.P + entry.P.transpose()).eval();
    result.covariances.push_back(entry);
    return {};
  };
  detail::read_records(in, kCovarianceFields, "37 numbers 't c00 ... c55'",
                       {result.lines_rejected, result.first_error}, parse);
  return result;
}

CovarianceReadResult read_covariance(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open covariance file " + path.string());
  return parse_covariance(in);
}

void write_covariance_line(std::ostream& out, double t, const Matrix6d& P) {
  const auto flags = out.flags();
  const auto precision = out.precision();
  out << std::fixed << std::setprecision(9) << t << std::scientific << std::setprecision(17);
  for (int k = 0; k < 36; ++k) out << ' ' << P(k / 6, k % 6);
  out << '\n';
  out.flags(flags);
  out.precision(precision);
}

Matrix6d align_covariance(const Alignment& S, const Matrix6d& P) {
  // Aligned error (dtheta_inI, s R dp_inG): the Jacobian is blockdiag(I, s R).
  Matrix6d J = Matrix6d::Identity();
  J.bottomRightCorner<3, 3>() = S.s * S.R;
  return J * P * J.transpose();
}

double nees_3dof(const Eigen::Vector3d& e, const Eigen::Matrix3d& P) {
  const Eigen::LLT<Eigen::Matrix3d> llt(P);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::quiet_NaN();
  return e.dot(llt.solve(e));
}

namespace {

// Index of the covariance with stamp within tolerance of t, starting the search at *cursor
// (both sequences are increasing in time). Returns -1 when there is none.
std::ptrdiff_t find_covariance(const std::vector<StampedCovariance>& covariances, double t,
                               double tolerance, std::size_t* cursor) {
  while (*cursor < covariances.size() && covariances[*cursor].t < t - tolerance) ++*cursor;
  if (*cursor < covariances.size() && std::abs(covariances[*cursor].t - t) <= tolerance) {
    return static_cast<std::ptrdiff_t>(*cursor);
  }
  return -1;
}

Eigen::Vector3d sqrt_diagonal(const Eigen::Matrix3d& P) {
  return P.diagonal().cwiseMax(0.0).cwiseSqrt();
}

}  // namespace

NeesSeries nees(const Association& pairs, const std::vector<StampedCovariance>& covariances,
                const Alignment& S, double stamp_tolerance_s) {
  NeesSeries series;
  const PoseErrors errors = pose_errors(apply_alignment(S, pairs.est), pairs.gt);
  std::size_t cursor = 0;
  for (std::size_t i = 0; i < errors.t.size(); ++i) {
    const std::ptrdiff_t k = find_covariance(covariances, errors.t[i], stamp_tolerance_s, &cursor);
    if (k < 0) {
      ++series.unmatched;
      continue;
    }
    const Matrix6d P = align_covariance(S, covariances[static_cast<std::size_t>(k)].P);
    const double nees_ori = nees_3dof(errors.dtheta_inI[i], P.topLeftCorner<3, 3>());
    const double nees_pos = nees_3dof(errors.dp_inG[i], P.bottomRightCorner<3, 3>());
    if (!std::isfinite(nees_ori) || !std::isfinite(nees_pos)) {
      ++series.singular;
      continue;
    }
    series.t.push_back(errors.t[i]);
    series.orientation.push_back(nees_ori);
    series.position.push_back(nees_pos);
    series.sigma_dtheta_inI.push_back(sqrt_diagonal(P.topLeftCorner<3, 3>()));
    series.sigma_dp_inG.push_back(sqrt_diagonal(P.bottomRightCorner<3, 3>()));
    series.dtheta_inI.push_back(errors.dtheta_inI[i]);
    series.dp_inG.push_back(errors.dp_inG[i]);
  }
  series.mean_orientation = mean(series.orientation);
  series.mean_position = mean(series.position);
  return series;
}

}  // namespace licd::eval
