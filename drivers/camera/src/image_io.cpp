// The only place the EuRoC and bag code touch OpenCV: image encode/decode (PNG, PGM, JPEG).
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "licd/drivers/camera/euroc.hpp"
#include "licd/drivers/camera/image_decode.hpp"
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

GrayImage decode_gray_image(std::span<const std::uint8_t> encoded) {
  if (encoded.empty()) return {};
  cv::Mat mat;
  try {
    // imdecode only reads the buffer; the cast satisfies its non-const Mat header.
    const cv::Mat buffer(1, static_cast<int>(encoded.size()), CV_8UC1, const_cast<std::uint8_t*>(encoded.data()));
    mat = cv::imdecode(buffer, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception&) {
    return {};
  }
  if (mat.empty() || mat.type() != CV_8UC1) return {};
  return gray_image_from_mat(mat);
}

GrayImage gray_from_color(int width, int height, std::size_t step, std::span<const std::uint8_t> pixels,
                          bool bgr) {
  if (width <= 0 || height <= 0 || step < static_cast<std::size_t>(width) * 3) return {};
  if (pixels.size() < step * static_cast<std::size_t>(height - 1) + static_cast<std::size_t>(width) * 3) return {};
  const cv::Mat color(height, width, CV_8UC3, const_cast<std::uint8_t*>(pixels.data()), step);
  cv::Mat gray;
  cv::cvtColor(color, gray, bgr ? cv::COLOR_BGR2GRAY : cv::COLOR_RGB2GRAY);
  return gray_image_from_mat(gray);
}

}  // namespace licd::camera
