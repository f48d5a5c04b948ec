#pragma once
// Image files checked before decoding: a damaged frame is classified (zero bytes, truncated,
// corrupt, wrong size) from its bytes alone, and a PNG declaring 20000 x 20000 pixels is
// refused from its 24-byte header instead of being decoded (hundreds of MB). No OpenCV here.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace licd::camera {

enum class ImageDamage : std::uint8_t {
  kNone,
  kZeroBytes,  // an empty file
  kTruncated,  // ends before its format's end (PNG: before IEND; PGM: before the last pixel)
  kCorrupt,    // not the format its name says, a bad chunk CRC, or the decoder failed
  kWrongSize,  // width x height differ from the expected size (or exceed kMaxImageSide)
};
const char* to_string(ImageDamage damage);

// Without an expected size, larger sides are refused: no global-shutter camera licd drives
// comes near, and 8192 x 8192 gray is 64 MB.
inline constexpr int kMaxImageSide = 8192;

struct ExpectedImageSize {
  int width = 0, height = 0;  // 0: any size up to kMaxImageSide
};

struct ImageCheck {
  ImageDamage damage = ImageDamage::kNone;
  int width = 0, height = 0;  // from the header, when it was read
  std::string detail;         // what is wrong, for the log
  bool ok() const { return damage == ImageDamage::kNone; }
};

// PNG: signature, IHDR (the first 24 bytes give the size), every chunk's length and CRC,
// up to IEND. PGM (binary P5): header, size, pixel bytes present.
ImageCheck check_png_bytes(std::span<const std::uint8_t> bytes, ExpectedImageSize expected = {});
ImageCheck check_pgm_bytes(std::span<const std::uint8_t> bytes, ExpectedImageSize expected = {});
// By the file name's extension (.png, .pgm; anything else: corrupt).
ImageCheck check_image_bytes(std::span<const std::uint8_t> bytes, std::string_view filename,
                             ExpectedImageSize expected = {});

}  // namespace licd::camera
