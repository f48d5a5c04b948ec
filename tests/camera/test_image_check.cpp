// Damaged image files are classified from their bytes before decoding, and nothing reaches
// stderr: real EuRoC PNGs (written by the dataset's own tools), cut, bit-flipped, emptied and
// re-headed as 20000 x 20000 pixels.
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../recording/temp_dir.hpp"
#include "licd/drivers/camera/euroc.hpp"
#include "licd/drivers/camera/image_check.hpp"

namespace licd::camera {
namespace {

using Bytes = std::vector<std::uint8_t>;

std::filesystem::path euroc_cam0() {
  return std::filesystem::path(LICD_SHARED_DATA_DIR) / "real" / "euroc_V1_01_micro" / "mav0" / "cam0";
}

Bytes read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_file(const std::filesystem::path& p, const Bytes& bytes) {
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                           static_cast<std::streamsize>(bytes.size()));
}

// The first real EuRoC image (752 x 480, 8-bit gray), or empty without the shared data.
Bytes real_png() {
  const auto dir = euroc_cam0() / "data";
  if (!std::filesystem::exists(dir)) return {};
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files.empty() ? Bytes{} : read_file(files.front());
}

void put_be32(Bytes& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (24 - 8 * i));
}

// Recomputes the CRC of the chunk starting at `at` (length field offset).
void fix_crc(Bytes& b, std::size_t at) {
  const std::uint32_t length = (std::uint32_t{b[at]} << 24) | (std::uint32_t{b[at + 1]} << 16) |
                               (std::uint32_t{b[at + 2]} << 8) | b[at + 3];
  put_be32(b, at + 8 + length, static_cast<std::uint32_t>(::crc32(0L, b.data() + at + 4, length + 4)));
}

constexpr std::size_t kIhdr = 8;        // the IHDR chunk follows the signature
constexpr std::size_t kFirstIdat = 33;  // after IHDR (EuRoC images have no other chunk first)

#define REQUIRE_REAL_PNG(bytes)                                                  \
  if ((bytes).empty()) GTEST_SKIP() << "shared data absent: " << euroc_cam0();  \
  ASSERT_EQ(std::string((bytes).begin() + kFirstIdat + 4, (bytes).begin() + kFirstIdat + 8), "IDAT")

TEST(ImageCheck, ARealEurocPngPassesAndDecodesAt752x480) {
  const Bytes png = real_png();
  REQUIRE_REAL_PNG(png);
  const ImageCheck check = check_png_bytes(png, {752, 480});
  EXPECT_TRUE(check.ok()) << check.detail;
  EXPECT_EQ(check.width, 752);
  testing::internal::CaptureStderr();
  const DecodedImage decoded = decode_gray_image(png, "x.png", {752, 480});
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  ASSERT_TRUE(decoded.check.ok()) << decoded.check.detail;
  EXPECT_EQ(decoded.image.width, 752);
  EXPECT_EQ(decoded.image.height, 480);
}

TEST(ImageCheck, EachDamageHasItsClassAndNothingReachesStderr) {
  const Bytes png = real_png();
  REQUIRE_REAL_PNG(png);
  Bytes truncated(png.begin(), png.begin() + static_cast<std::ptrdiff_t>(png.size() / 2));
  Bytes flipped = png;
  flipped[png.size() / 2] ^= 0x40;  // inside IDAT: its CRC no longer matches
  Bytes bad_zlib = png;
  bad_zlib[kFirstIdat + 8] ^= 0xFF;  // the zlib header, CRC recomputed: only the decoder can tell
  fix_crc(bad_zlib, kFirstIdat);
  const struct {
    const char* name;
    Bytes bytes;
    ImageDamage damage;
  } cases[] = {
      {"zero bytes", {}, ImageDamage::kZeroBytes},
      {"truncated", truncated, ImageDamage::kTruncated},
      {"cut in the signature", Bytes(png.begin(), png.begin() + 5), ImageDamage::kTruncated},
      {"bit flip", flipped, ImageDamage::kCorrupt},
      {"bad zlib stream", bad_zlib, ImageDamage::kCorrupt},
      {"not a png", Bytes{'P', '5', ' ', '1'}, ImageDamage::kCorrupt},
  };
  for (const auto& c : cases) {
    testing::internal::CaptureStderr();
    const DecodedImage decoded = decode_gray_image(c.bytes, "frame.png", {752, 480});
    const std::string stderr_text = testing::internal::GetCapturedStderr();
    EXPECT_EQ(decoded.check.damage, c.damage) << c.name << ": " << decoded.check.detail;
    EXPECT_TRUE(decoded.image.empty()) << c.name;
    EXPECT_FALSE(decoded.check.detail.empty()) << c.name;
    EXPECT_EQ(stderr_text, "") << c.name;  // no bare "libpng error" lines
  }
}

// A PNG declaring 20000 x 20000 pixels is refused from its 24-byte header: the rest of the
// file is never read (here it is the 752 x 480 image's data, which decoding would overrun).
TEST(ImageCheck, AHugeDeclaredSizeIsRefusedFromTheHeader) {
  Bytes png = real_png();
  REQUIRE_REAL_PNG(png);
  put_be32(png, kIhdr + 8, 20000);
  put_be32(png, kIhdr + 12, 20000);
  fix_crc(png, kIhdr);
  const ImageCheck configured = check_png_bytes(png, {752, 480});
  EXPECT_EQ(configured.damage, ImageDamage::kWrongSize);
  EXPECT_EQ(configured.width, 20000);
  EXPECT_NE(configured.detail.find("20000x20000"), std::string::npos) << configured.detail;
  // Without a configured size the cap applies.
  EXPECT_EQ(check_png_bytes(png).damage, ImageDamage::kWrongSize);
  // Only the header is needed: the first 24 bytes (+ IHDR's CRC) decide.
  EXPECT_EQ(check_png_bytes(Bytes(png.begin(), png.begin() + 24), {752, 480}).damage, ImageDamage::kWrongSize);
}

// Found by fuzz_image_check: a file cut inside the IHDR's width and height was read past its
// end. Every cut of the header is truncated, read only within the bytes given (ASan in fuzz/).
TEST(ImageCheck, AFileCutInsideTheHeaderIsTruncated) {
  const Bytes header = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R',
                        0, 0, 0x02, 0xf0, 0, 0, 0x01, 0xe0};  // 752 x 480
  for (std::size_t cut = 8 + 12; cut < header.size(); ++cut) {
    const std::vector<std::uint8_t> bytes(header.begin(), header.begin() + static_cast<std::ptrdiff_t>(cut));
    EXPECT_EQ(check_png_bytes(bytes, {752, 480}).damage, ImageDamage::kTruncated) << "cut at " << cut;
  }
}

TEST(ImageCheck, PgmHeaderAndPixelCount) {
  Bytes pgm = {'P', '5', '\n', '#', ' ', 'c', '\n', '4', ' ', '2', '\n', '2', '5', '5', '\n'};
  EXPECT_EQ(check_pgm_bytes(pgm).damage, ImageDamage::kTruncated);
  pgm.resize(pgm.size() + 8, 7);
  EXPECT_TRUE(check_pgm_bytes(pgm).ok());
  EXPECT_EQ(check_pgm_bytes(pgm, {4, 3}).damage, ImageDamage::kWrongSize);
  const DecodedImage decoded = decode_gray_image(pgm, "a.pgm", {4, 2});
  ASSERT_TRUE(decoded.check.ok()) << decoded.check.detail;
  EXPECT_EQ(decoded.image.at(3, 1), 7);
  EXPECT_EQ(check_image_bytes(pgm, "a.jpg").damage, ImageDamage::kCorrupt);
}

// The EuRoC reader counts each class, skips the damaged frames and replays the rest.
TEST(ImageCheck, EurocReaderCountsEachClassAndKeepsGoing) {
  const Bytes png = real_png();
  REQUIRE_REAL_PNG(png);
  TempDir dir;
  const auto cam = dir.path() / "cam0";
  std::filesystem::create_directories(cam / "data");
  Bytes huge = png;
  put_be32(huge, kIhdr + 8, 20000);
  put_be32(huge, kIhdr + 12, 20000);
  fix_crc(huge, kIhdr);
  Bytes flipped = png;
  flipped[png.size() / 3] ^= 0x01;
  write_file(cam / "data" / "10.png", png);
  write_file(cam / "data" / "20.png", {});
  write_file(cam / "data" / "30.png", Bytes(png.begin(), png.begin() + 1000));
  write_file(cam / "data" / "40.png", flipped);
  write_file(cam / "data" / "50.png", huge);
  write_file(cam / "data" / "60.png", png);
  std::ofstream(cam / "data.csv") << "#timestamp [ns],filename\n10,10.png\n20,20.png\n30,30.png\n40,40.png\n"
                                     "50,50.png\n60,60.png\n";
  EurocReader reader(cam);
  reader.set_expected_size({752, 480});
  std::vector<std::int64_t> stamps;
  testing::internal::CaptureStderr();
  while (auto frame = reader.next()) stamps.push_back(frame->stamp.sensor_ns);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  EXPECT_EQ(stamps, (std::vector<std::int64_t>{10, 60}));
  const EurocReaderStats& s = reader.stats();
  EXPECT_EQ(s.zero_byte_images, 1u);
  EXPECT_EQ(s.truncated_images, 1u);
  EXPECT_EQ(s.corrupt_images, 1u);
  EXPECT_EQ(s.wrong_size_images, 1u);
  EXPECT_NE(s.last_damage.find("50.png: wrong size"), std::string::npos) << s.last_damage;
}

}  // namespace
}  // namespace licd::camera
