// The only place the EuRoC and bag code touch OpenCV and libpng: image encode/decode (PNG, PGM,
// and JPEG from bags).
// PNGs are decoded with libpng's simplified API, which reports errors in the png_image (never
// on stderr, unlike OpenCV's PNG reader with libpng's default handler), after check_png_bytes
// has refused damaged files and sizes from the header.
#include <png.h>

#include <fstream>
#include <iterator>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "licd/drivers/camera/euroc.hpp"
#include "licd/drivers/camera/image_decode.hpp"
#include "licd/drivers/camera/image_check.hpp"
#include "gray_mat.hpp"

namespace licd::camera {
namespace {

constexpr std::uintmax_t kMaxImageFileBytes = 256u << 20;  // beyond any image of kMaxImageSide

// Gray 8-bit pixels of a PNG whose structure check_png_bytes accepted; empty on a decoder error.
GrayImage decode_png(std::span<const std::uint8_t> bytes, std::string& error) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_memory(&png, bytes.data(), bytes.size()) == 0) {
    error = png.message;
    return {};
  }
  png.format = PNG_FORMAT_GRAY;
  auto pixels = std::make_shared<std::vector<std::uint8_t>>(PNG_IMAGE_SIZE(png));
  if (png_image_finish_read(&png, nullptr, pixels->data(), 0, nullptr) == 0) {
    error = png.message;
    png_image_free(&png);
    return {};
  }
  GrayImage image;
  image.width = static_cast<int>(png.width);
  image.height = static_cast<int>(png.height);
  image.stride = image.width;
  image.pixels = std::move(pixels);
  return image;
}

GrayImage decode_with_opencv(std::span<const std::uint8_t> bytes) {
  cv::Mat mat;
  try {
    const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<std::uint8_t*>(bytes.data()));
    mat = cv::imdecode(raw, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception&) {
    return {};
  }
  if (mat.empty() || mat.type() != CV_8UC1) return {};
  return gray_image_from_mat(mat);
}

}  // namespace

bool write_gray_image(const std::filesystem::path& file, const GrayImage& image) {
  if (!gray_image_valid(image)) return false;
  try {
    return cv::imwrite(file.string(), gray_image_as_mat(image));
  } catch (const cv::Exception&) {
    return false;
  }
}

DecodedImage decode_gray_image(std::span<const std::uint8_t> bytes, std::string_view filename,
                               ExpectedImageSize expected) {
  DecodedImage out;
  out.check = check_image_bytes(bytes, filename, expected);
  if (!out.check.ok()) return out;
  // check_image_bytes accepted the bytes as the format the name says; a PNG starts with 0x89.
  const bool png = bytes[0] == 0x89;
  std::string error;
  out.image = png ? decode_png(bytes, error) : decode_with_opencv(bytes);
  if (out.image.empty()) {
    out.check.damage = ImageDamage::kCorrupt;
    out.check.detail = error.empty() ? std::string("the decoder failed") : "the decoder failed: " + error;
  } else if (out.image.width != out.check.width || out.image.height != out.check.height) {
    // The decoder read the header otherwise than the check did (PGM comments, found by
    // fuzz_image_check): the size that was checked is the one that counts.
    out.check.damage = ImageDamage::kCorrupt;
    out.check.detail = "the decoder read " + std::to_string(out.image.width) + "x" + std::to_string(out.image.height) +
                       " pixels, the header declares " + std::to_string(out.check.width) + "x" +
                       std::to_string(out.check.height);
    out.image = {};
  }
  return out;
}

DecodedImage read_gray_image_checked(const std::filesystem::path& file, ExpectedImageSize expected) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  DecodedImage out;
  if (ec || size > kMaxImageFileBytes) {
    out.check.damage = ImageDamage::kCorrupt;
    out.check.detail = ec ? "cannot read: " + ec.message() : std::to_string(size) + " bytes: too large";
    return out;
  }
  std::ifstream in(file, std::ios::binary);
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  return decode_gray_image(bytes, file.filename().string(), expected);
}

GrayImage read_gray_image(const std::filesystem::path& file) { return read_gray_image_checked(file).image; }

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
