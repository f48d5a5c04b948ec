// The only place the EuRoC code touches OpenCV: image encode/decode (PNG, PGM).
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "licd/drivers/camera/euroc.hpp"
#include "gray_mat.hpp"

namespace licd::camera {

bool write_gray_image(const std::filesystem::path& file, const GrayImage& image) {
  if (!gray_image_valid(image)) return false;
  try {
    return cv::imwrite(file.string(), gray_image_as_mat(image));
  } catch (const cv::Exception&) {
    return false;
  }
}

GrayImage read_gray_image(const std::filesystem::path& file) {
  cv::Mat mat;
  try {
    mat = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception&) {
    return {};
  }
  if (mat.empty() || mat.type() != CV_8UC1) return {};
  return gray_image_from_mat(mat);
}

}  // namespace licd::camera
