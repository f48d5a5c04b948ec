#pragma once
// Internal helper of the KLT tracker: a track's reference patch (taken where the track was
// anchored) and an affine Lucas-Kanade alignment of it to a later image (inverse
// compositional, Baker and Matthews 2004; the affine check against the first frame of Shi and
// Tomasi 1994). Frame-to-frame translational KLT lets a track wander off its surface point as
// the patch deforms with the viewpoint (docs/vio-tuning.md); aligning the first patch with an
// affine warp, started from the frame-to-frame result, keeps it on the point.
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace licd::vision::detail {

struct PatchAlignOptions {
  int half_window = 7;         // patch side 2 * half_window + 1 px
  int max_iterations = 10;
  double epsilon_px = 0.03;    // converged when no window pixel would move more than this
  double max_shift_px = 2.0;   // largest accepted correction of the frame-to-frame result
  double min_zncc = 0.85;      // zero-mean normalized cross-correlation after alignment
};

// Where the reference patch lies in an image: centre pixel and the affine map of the patch's
// offsets (identity at the anchor).
struct PatchWarp {
  cv::Point2f centre;
  Eigen::Matrix2f A = Eigen::Matrix2f::Identity();
};

class ReferencePatch {
 public:
  // Samples the patch around pixel (subpixel, bilinear); empty when it does not fit inside
  // image or lacks texture in some direction (ill-conditioned Gauss-Newton matrix).
  static std::optional<ReferencePatch> take(const cv::Mat& image, const cv::Point2f& pixel,
                                            const PatchAlignOptions& options);
  // The warp in image, its centre within options.max_shift_px of guess.centre, under which
  // the patch looks the same; nothing when the alignment diverges, leaves the image, the warp
  // degenerates, or the patch no longer matches (occlusion, too strong a viewpoint change).
  std::optional<PatchWarp> align(const cv::Mat& image, const PatchWarp& guess,
                                 const PatchAlignOptions& options) const;

 private:
  using Vector6f = Eigen::Matrix<float, 6, 1>;
  struct Residual {
    Vector6f b = Vector6f::Zero();  // Gauss-Newton right-hand side
    float zncc = 0;
  };
  Residual residual(const cv::Mat& image, const PatchWarp& w) const;
  int half_ = 0;
  std::vector<float> values_;         // zero-mean template, row-major
  double template_energy_ = 0;        // sum of values_ squared
  std::vector<Vector6f> steepest_;    // steepest-descent images (affine parameters)
  Vector6f sd_sum_ = Vector6f::Zero(), sd_t_ = Vector6f::Zero();  // sum SD_i, sum SD_i T_i
  Eigen::Matrix<float, 6, 6> h_inv_;  // inverse Gauss-Newton matrix
};

}  // namespace licd::vision::detail
