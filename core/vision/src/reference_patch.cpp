#include "reference_patch.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <Eigen/Dense>

namespace licd::vision::detail {

namespace {

// Bilinear sample of an 8-bit image; the caller keeps (x, y) at least 1 px inside.
float sample(const cv::Mat& image, float x, float y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const float ax = x - static_cast<float>(x0), ay = y - static_cast<float>(y0);
  const std::uint8_t* r0 = image.ptr<std::uint8_t>(y0) + x0;
  const std::uint8_t* r1 = image.ptr<std::uint8_t>(y0 + 1) + x0;
  return (1 - ay) * ((1 - ax) * r0[0] + ax * r0[1]) + ay * ((1 - ax) * r1[0] + ax * r1[1]);
}

// The warped patch and a 1 px gradient margin lie inside the image (its corners suffice:
// an affine map keeps the window convex).
bool fits(const cv::Mat& image, const PatchWarp& w, int half) {
  const float h = static_cast<float>(half), margin = 2;
  for (const float sx : {-h, h}) {
    for (const float sy : {-h, h}) {
      const Eigen::Vector2f q = w.A * Eigen::Vector2f(sx, sy);
      const float x = w.centre.x + q.x(), y = w.centre.y + q.y();
      if (!(x >= margin && y >= margin && x < static_cast<float>(image.cols) - margin &&
            y < static_cast<float>(image.rows) - margin))
        return false;
    }
  }
  return true;
}

// Samples the warped (2 half + 1)^2 window, mean removed.
void sample_window(const cv::Mat& image, const PatchWarp& w, int half, std::vector<float>& out) {
  out.clear();
  double sum = 0;
  for (int dy = -half; dy <= half; ++dy) {
    for (int dx = -half; dx <= half; ++dx) {
      const Eigen::Vector2f q =
          w.A * Eigen::Vector2f(static_cast<float>(dx), static_cast<float>(dy));
      out.push_back(sample(image, w.centre.x + q.x(), w.centre.y + q.y()));
      sum += out.back();
    }
  }
  const auto mean = static_cast<float>(sum / static_cast<double>(out.size()));
  for (float& v : out) v -= mean;
}

// The patch deformation stays a moderate scale change and shear: singular values of A in
// (0.5, 2), from det = s1 s2 and |A|_F^2 = s1^2 + s2^2.
bool plausible(const Eigen::Matrix2f& A) {
  const float det = A.determinant(), f2 = A.squaredNorm();
  const float root = std::sqrt(std::max(0.0F, f2 * f2 - 4 * det * det));
  const float s_max = std::sqrt(0.5F * (f2 + root)), s_min = std::sqrt(std::max(0.0F, 0.5F * (f2 - root)));
  return det > 0 && s_min > 0.5F && s_max < 2.0F;
}

}  // namespace

std::optional<ReferencePatch> ReferencePatch::take(const cv::Mat& image, const cv::Point2f& pixel,
                                                   const PatchAlignOptions& options) {
  const int half = options.half_window;
  const PatchWarp at{pixel, Eigen::Matrix2f::Identity()};
  if (!fits(image, at, half)) return std::nullopt;
  ReferencePatch patch;
  patch.half_ = half;
  sample_window(image, at, half, patch.values_);
  for (const float v : patch.values_) patch.template_energy_ += static_cast<double>(v) * v;
  Eigen::Matrix<float, 6, 6> H = Eigen::Matrix<float, 6, 6>::Zero();
  for (int dy = -half; dy <= half; ++dy) {
    for (int dx = -half; dx <= half; ++dx) {
      const float x = pixel.x + static_cast<float>(dx), y = pixel.y + static_cast<float>(dy);
      const float gx = 0.5F * (sample(image, x + 1, y) - sample(image, x - 1, y));
      const float gy = 0.5F * (sample(image, x, y + 1) - sample(image, x, y - 1));
      const auto fx = static_cast<float>(dx), fy = static_cast<float>(dy);
      // d/dp of the warp x' = (1 + p0) x + p2 y + p4, y' = p1 x + (1 + p3) y + p5.
      Vector6f sd;
      sd << gx * fx, gy * fx, gx * fy, gy * fy, gx, gy;
      patch.steepest_.push_back(sd);
      H += sd * sd.transpose();
      patch.sd_sum_ += sd;
      patch.sd_t_ += sd * patch.values_[patch.steepest_.size() - 1];
    }
  }
  // Like KLT's minimum-eigenvalue test: a patch without texture in every direction of the
  // warp cannot anchor it.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<float, 6, 6>> eig(H);
  if (!(eig.eigenvalues()(0) > 1e-4F * eig.eigenvalues()(5))) return std::nullopt;
  patch.h_inv_ = H.inverse();
  return patch;
}

// One pass over the warped window: its moments and the Gauss-Newton right-hand side with bias
// and gain compensation (window v scaled to the template's contrast after removing its mean,
// so an exposure change does not pull the alignment). The template is zero-mean, so with
// g = gain and m = mean of v: b = sum SD_i (g (v_i - m) - T_i)
//                               = g (sum SD_i v_i - m sum SD_i) - sum SD_i T_i.
ReferencePatch::Residual ReferencePatch::residual(const cv::Mat& image, const PatchWarp& w) const {
  Vector6f sd_v = Vector6f::Zero();
  double sum = 0, sum_sq = 0, sum_vt = 0;
  std::size_t i = 0;
  for (int dy = -half_; dy <= half_; ++dy) {
    const Eigen::Vector2f row = w.A.col(1) * static_cast<float>(dy);
    for (int dx = -half_; dx <= half_; ++dx, ++i) {
      const Eigen::Vector2f q = row + w.A.col(0) * static_cast<float>(dx);
      const float v = sample(image, w.centre.x + q.x(), w.centre.y + q.y());
      sd_v += steepest_[i] * v;
      sum += v;
      sum_sq += static_cast<double>(v) * v;
      sum_vt += static_cast<double>(v) * values_[i];
    }
  }
  const double n = static_cast<double>(values_.size()), mean = sum / n;
  const double energy = sum_sq - n * mean * mean;  // of the zero-mean window
  Residual r;
  if (!(energy > 0)) return r;
  const auto gain = static_cast<float>(std::sqrt(template_energy_ / energy));
  r.b = gain * (sd_v - static_cast<float>(mean) * sd_sum_) - sd_t_;
  r.zncc = static_cast<float>(sum_vt / std::sqrt(energy * template_energy_));
  return r;
}

std::optional<PatchWarp> ReferencePatch::align(const cv::Mat& image, const PatchWarp& guess,
                                               const PatchAlignOptions& options) const {
  PatchWarp w = guess;
  const auto h = static_cast<float>(half_);
  for (int it = 0; it < options.max_iterations; ++it) {
    if (!fits(image, w, half_)) return std::nullopt;
    const Residual r = residual(image, w);
    const Vector6f dp = h_inv_ * r.b;
    // Largest motion of a window pixel the step would cause: below epsilon, w is the answer
    // (and the window just sampled at w is the one to compare).
    const float step = std::abs(dp(4)) + std::abs(dp(5)) + h * dp.head<4>().cwiseAbs().sum();
    if (step < static_cast<float>(options.epsilon_px)) {
      if (!(r.zncc > static_cast<float>(options.min_zncc))) return std::nullopt;
      return w;
    }
    // Inverse composition W <- W o W(dp)^-1 (affine maps as 3x3 matrices).
    Eigen::Matrix3f M = Eigen::Matrix3f::Identity(), D = Eigen::Matrix3f::Identity();
    M.topLeftCorner<2, 2>() = w.A;
    M(0, 2) = w.centre.x;
    M(1, 2) = w.centre.y;
    D << 1 + dp(0), dp(2), dp(4), dp(1), 1 + dp(3), dp(5), 0, 0, 1;
    const Eigen::Matrix3f N = M * D.inverse();
    w.A = N.topLeftCorner<2, 2>();
    w.centre = cv::Point2f(N(0, 2), N(1, 2));
    const cv::Point2f shift = w.centre - guess.centre;
    if (!(shift.dot(shift) <= options.max_shift_px * options.max_shift_px)) return std::nullopt;
    if (!plausible(w.A)) return std::nullopt;
  }
  return std::nullopt;  // did not converge
}

}  // namespace licd::vision::detail
