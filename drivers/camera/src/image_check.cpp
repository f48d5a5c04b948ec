#include "licd/drivers/camera/image_check.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstring>

namespace licd::camera {
namespace {

constexpr std::array<std::uint8_t, 8> kPngSignature = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
constexpr std::size_t kChunkOverhead = 12;    // length, type, CRC
constexpr std::uint32_t kMaxChunkLength = 0x7FFFFFFFu;  // PNG spec: 2^31 - 1

std::uint32_t read_be32(const std::uint8_t* p) {
  return (static_cast<std::uint32_t>(p[0]) << 24) | (static_cast<std::uint32_t>(p[1]) << 16) |
         (static_cast<std::uint32_t>(p[2]) << 8) | static_cast<std::uint32_t>(p[3]);
}

ImageCheck damaged(ImageDamage damage, std::string detail) {
  ImageCheck c;
  c.damage = damage;
  c.detail = std::move(detail);
  return c;
}

// The declared size against the expected one; fills `check` and returns false when refused.
bool size_acceptable(ImageCheck& check, std::uint64_t width, std::uint64_t height,
                     ExpectedImageSize expected) {
  check.width = static_cast<int>(std::min<std::uint64_t>(width, 1u << 30));
  check.height = static_cast<int>(std::min<std::uint64_t>(height, 1u << 30));
  const std::string declared = std::to_string(width) + "x" + std::to_string(height);
  if (width == 0 || height == 0) {
    check.damage = ImageDamage::kCorrupt;
    check.detail = "declares " + declared + " pixels";
    return false;
  }
  if (expected.width > 0 && expected.height > 0) {
    if (width != static_cast<std::uint64_t>(expected.width) ||
        height != static_cast<std::uint64_t>(expected.height)) {
      check.damage = ImageDamage::kWrongSize;
      check.detail = "declares " + declared + " pixels, the camera is " +
                     std::to_string(expected.width) + "x" + std::to_string(expected.height);
      return false;
    }
  } else if (width > kMaxImageSide || height > kMaxImageSide) {
    check.damage = ImageDamage::kWrongSize;
    check.detail = "declares " + declared + " pixels (more than " + std::to_string(kMaxImageSide) +
                   " a side)";
    return false;
  }
  return true;
}

bool is_prefix_of_signature(std::span<const std::uint8_t> bytes) {
  return std::equal(bytes.begin(), bytes.end(), kPngSignature.begin());
}

// PGM header token: skips whitespace and # comments, reads an unsigned decimal.
bool pgm_number(std::span<const std::uint8_t> bytes, std::size_t& pos, std::uint64_t& value) {
  while (pos < bytes.size()) {
    if (bytes[pos] == '#') {
      while (pos < bytes.size() && bytes[pos] != '\n') ++pos;
    } else if (std::isspace(bytes[pos]) != 0) {
      ++pos;
    } else {
      break;
    }
  }
  if (pos >= bytes.size() || std::isdigit(bytes[pos]) == 0) return false;
  value = 0;
  while (pos < bytes.size() && std::isdigit(bytes[pos]) != 0) {
    value = value * 10 + static_cast<std::uint64_t>(bytes[pos] - '0');
    if (value > (1ull << 32)) return false;
    ++pos;
  }
  return true;
}

}  // namespace

const char* to_string(ImageDamage damage) {
  switch (damage) {
    case ImageDamage::kNone: return "ok";
    case ImageDamage::kZeroBytes: return "zero bytes";
    case ImageDamage::kTruncated: return "truncated";
    case ImageDamage::kCorrupt: return "corrupt";
    case ImageDamage::kWrongSize: return "wrong size";
  }
  return "?";
}

ImageCheck check_png_bytes(std::span<const std::uint8_t> bytes, ExpectedImageSize expected) {
  if (bytes.empty()) return damaged(ImageDamage::kZeroBytes, "empty file");
  if (bytes.size() < kPngSignature.size()) {
    return is_prefix_of_signature(bytes) ? damaged(ImageDamage::kTruncated, "ends inside the PNG signature")
                                         : damaged(ImageDamage::kCorrupt, "no PNG signature");
  }
  if (!is_prefix_of_signature(bytes.first(kPngSignature.size()))) {
    return damaged(ImageDamage::kCorrupt, "no PNG signature");
  }
  ImageCheck check;
  bool idat = false;
  std::size_t pos = kPngSignature.size();
  for (int chunk = 0;; ++chunk) {
    if (bytes.size() - pos < kChunkOverhead) {
      return damaged(ImageDamage::kTruncated, "ends at byte " + std::to_string(bytes.size()) +
                                                  " before the IEND chunk");
    }
    const std::uint8_t* p = bytes.data() + pos;
    const std::uint32_t length = read_be32(p);
    char type[5] = {0, 0, 0, 0, 0};
    std::memcpy(type, p + 4, 4);
    if (length > kMaxChunkLength) {
      return damaged(ImageDamage::kCorrupt, "chunk length " + std::to_string(length) + " at byte " +
                                                std::to_string(pos));
    }
    if (chunk == 0 && (std::strcmp(type, "IHDR") != 0 || length != 13)) {
      return damaged(ImageDamage::kCorrupt, "the first chunk is not a 13-byte IHDR");
    }
    // The size is checked from the header alone (before the chunk is known to be complete),
    // so only its width and height need to be there.
    if (chunk == 0 && bytes.size() - pos < 16) {
      return damaged(ImageDamage::kTruncated, "ends at byte " + std::to_string(bytes.size()) + " inside the IHDR chunk");
    }
    if (chunk == 0 && !size_acceptable(check, read_be32(p + 8), read_be32(p + 12), expected)) {
      return check;  // refused from the header: nothing else is read, nothing allocated
    }
    if (bytes.size() - pos - kChunkOverhead < length) {
      return damaged(ImageDamage::kTruncated, std::string("ends inside the ") + type + " chunk at byte " +
                                                  std::to_string(pos) + " (" + std::to_string(bytes.size()) +
                                                  " bytes)");
    }
    const std::uint32_t stored_crc = read_be32(p + 8 + length);
    const auto computed = static_cast<std::uint32_t>(::crc32(0L, p + 4, static_cast<uInt>(length + 4)));
    if (stored_crc != computed) {
      return damaged(ImageDamage::kCorrupt, std::string("CRC error in the ") + type + " chunk at byte " +
                                                std::to_string(pos));
    }
    if (std::strcmp(type, "IDAT") == 0) idat = true;
    if (std::strcmp(type, "IEND") == 0) {
      if (!idat) return damaged(ImageDamage::kCorrupt, "no IDAT chunk");
      return check;
    }
    pos += kChunkOverhead + length;
  }
}

ImageCheck check_pgm_bytes(std::span<const std::uint8_t> bytes, ExpectedImageSize expected) {
  if (bytes.empty()) return damaged(ImageDamage::kZeroBytes, "empty file");
  if (bytes.size() < 2 || bytes[0] != 'P' || bytes[1] != '5') {
    return damaged(bytes.size() < 2 && bytes[0] == 'P' ? ImageDamage::kTruncated : ImageDamage::kCorrupt,
                   "no binary PGM (P5) header");
  }
  std::size_t pos = 2;
  std::uint64_t width = 0, height = 0, maxval = 0;
  if (!pgm_number(bytes, pos, width) || !pgm_number(bytes, pos, height) || !pgm_number(bytes, pos, maxval)) {
    return damaged(pos >= bytes.size() ? ImageDamage::kTruncated : ImageDamage::kCorrupt, "bad PGM header");
  }
  if (maxval == 0 || maxval > 65535 || pos >= bytes.size() || std::isspace(bytes[pos]) == 0) {
    return damaged(pos >= bytes.size() ? ImageDamage::kTruncated : ImageDamage::kCorrupt, "bad PGM header");
  }
  ++pos;  // the single whitespace before the pixels
  ImageCheck check;
  if (!size_acceptable(check, width, height, expected)) return check;
  const std::uint64_t needed = width * height * (maxval > 255 ? 2 : 1);
  if (bytes.size() - pos < needed) {
    return damaged(ImageDamage::kTruncated, std::to_string(bytes.size() - pos) + " of " +
                                                std::to_string(needed) + " pixel bytes");
  }
  return check;
}

ImageCheck check_image_bytes(std::span<const std::uint8_t> bytes, std::string_view filename,
                             ExpectedImageSize expected) {
  auto ends_with = [&](std::string_view suffix) {
    if (filename.size() < suffix.size()) return false;
    const auto tail = filename.substr(filename.size() - suffix.size());
    return std::equal(tail.begin(), tail.end(), suffix.begin(),
                      [](char a, char b) { return std::tolower(static_cast<unsigned char>(a)) == b; });
  };
  if (ends_with(".png")) return check_png_bytes(bytes, expected);
  if (ends_with(".pgm")) return check_pgm_bytes(bytes, expected);
  if (bytes.empty()) return damaged(ImageDamage::kZeroBytes, "empty file");
  return damaged(ImageDamage::kCorrupt, "neither .png nor .pgm");
}

}  // namespace licd::camera
