#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "../recording/temp_dir.hpp"
#include "licd/drivers/camera/euroc.hpp"

namespace licd::camera {
namespace {

GrayImage gradient(int width, int height, int stride, std::uint8_t seed) {
  auto pixels = std::make_shared<std::vector<std::uint8_t>>(static_cast<std::size_t>(stride * height), 0xAB);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      (*pixels)[static_cast<std::size_t>(v * stride + u)] = static_cast<std::uint8_t>(seed + u + 3 * v);
    }
  }
  return GrayImage{width, height, stride, pixels};
}

void expect_same_pixels(const GrayImage& a, const GrayImage& b) {
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  for (int v = 0; v < a.height; ++v) {
    for (int u = 0; u < a.width; ++u) ASSERT_EQ(a.at(u, v), b.at(u, v)) << u << "," << v;
  }
}

void write_text(const std::filesystem::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
}

TEST(EurocWriter, RoundTripsThroughTheReaderWithStrides) {
  TempDir dir;
  const auto cam = dir.path() / "cam0";
  const GrayImage a = gradient(64, 48, 64, 0);
  const GrayImage b = gradient(63, 21, 80, 50);  // padded rows must not leak into the PNG
  {
    EurocWriter writer(cam);
    EXPECT_TRUE(writer.write(1'000'000'000, a));
    EXPECT_TRUE(writer.write(1'050'000'000, b));
    EXPECT_FALSE(writer.write(1'050'000'000, a));  // stamps name files: must increase
    EXPECT_FALSE(writer.write(1'100'000'000, GrayImage{}));
    EXPECT_EQ(writer.stats().frames, 2u);
    EXPECT_EQ(writer.stats().rejected, 2u);
    writer.close();
  }
  std::ifstream csv(cam / "data.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "#timestamp [ns],filename");
  EXPECT_TRUE(std::filesystem::exists(cam / "data" / "1000000000.png"));

  EurocReader reader(cam, 3);
  ASSERT_EQ(reader.size(), 2u);
  EXPECT_EQ(reader.peek_stamp(), 1'000'000'000);
  auto first = reader.next();
  ASSERT_TRUE(first);
  EXPECT_EQ(first->stamp.sensor_ns, 1'000'000'000);
  EXPECT_EQ(first->stamp.host_ns, 1'000'000'000);
  EXPECT_EQ(first->camera_id, 3);
  EXPECT_EQ(first->sequence, 0u);
  expect_same_pixels(first->image, a);
  auto second = reader.next();
  ASSERT_TRUE(second);
  EXPECT_EQ(second->sequence, 1u);
  expect_same_pixels(second->image, b);
  EXPECT_FALSE(reader.next());
  EXPECT_EQ(reader.stats().frames, 2u);
}

TEST(EurocWriter, PgmHoldsTheSamePixelsAsPng) {
  TempDir dir;
  const GrayImage a = gradient(63, 21, 80, 50);
  for (const auto format : {ImageFormat::Png, ImageFormat::Pgm}) {
    const auto cam = dir.path() / (format == ImageFormat::Pgm ? "pgm" : "png");
    {
      EurocWriter writer(cam, format);
      ASSERT_TRUE(writer.write(7, a));
      writer.close();
    }
    const std::string name = format == ImageFormat::Pgm ? "7.pgm" : "7.png";
    std::ifstream image(cam / "data" / name, std::ios::binary);
    std::string magic(2, ' ');
    image.read(magic.data(), 2);
    EXPECT_EQ(magic, format == ImageFormat::Pgm ? "P5" : "\x89P") << name;
    EurocReader reader(cam);
    auto frame = reader.next();
    ASSERT_TRUE(frame) << name;
    expect_same_pixels(frame->image, a);
  }
}

TEST(EurocCsv, CountsBadRowsAndSortsOutOfOrderOnes) {
  EurocReaderStats stats;
  const auto entries = parse_euroc_csv(
      "#timestamp [ns],filename\r\n"
      "300,c.png\r\n"
      "100, a.png ,extra\n"
      "\n"
      "abc,x.png\n"        // bad stamp
      "-5,x.png\n"         // negative stamp
      "400\n"              // no filename
      "500,\n"             // empty filename
      "600,../../etc/passwd\n"  // escapes the directory
      "99999999999999999999999,big.png\n"  // overflows int64
      "200,b.png\n"
      "200,dup.png\n",
      stats);
  ASSERT_EQ(entries.size(), 3u);
  EXPECT_EQ(entries[0].stamp_ns, 100);
  EXPECT_EQ(entries[0].filename, "a.png");
  EXPECT_EQ(entries[1].filename, "b.png");  // the first of two equal stamps is kept
  EXPECT_EQ(entries[2].stamp_ns, 300);
  EXPECT_EQ(stats.rows, 10u);
  EXPECT_EQ(stats.bad_rows, 6u);
  EXPECT_EQ(stats.out_of_order, 2u);  // 100 after 300, 200 after 200
}

TEST(EurocReader, CountsMissingAndCorruptImagesAndKeepsGoing) {
  TempDir dir;
  const auto cam = dir.path() / "cam0";
  {
    EurocWriter writer(cam);
    ASSERT_TRUE(writer.write(10, gradient(8, 8, 8, 1)));
    ASSERT_TRUE(writer.write(40, gradient(8, 8, 8, 4)));
  }
  write_text(cam / "data" / "20.png", "\x89PNG\r\n\x1a\n this is not really a png");
  write_text(cam / "data.csv", "#timestamp [ns],filename\n10,10.png\n20,20.png\n30,30.png\nbad row\n40,40.png\n");
  EurocReader reader(cam);
  std::vector<std::int64_t> stamps;
  while (auto frame = reader.next()) stamps.push_back(frame->stamp.sensor_ns);
  EXPECT_EQ(stamps, (std::vector<std::int64_t>{10, 40}));
  EXPECT_EQ(reader.stats().corrupt_images, 1u);
  EXPECT_EQ(reader.stats().missing_images, 1u);
  EXPECT_EQ(reader.stats().bad_rows, 1u);
}

TEST(EurocReader, MissingCsvIsAClearError) {
  TempDir dir;
  EXPECT_THROW(EurocReader reader(dir.path()), std::runtime_error);
}

TEST(EurocWriter, RefusesAnImageWhoseBufferIsTooSmall) {
  TempDir dir;
  EurocWriter writer(dir.path() / "cam0");
  GrayImage lying = gradient(8, 8, 8, 0);
  lying.height = 9;  // claims one row more than the buffer holds
  EXPECT_FALSE(writer.write(1, lying));
  EXPECT_EQ(writer.stats().rejected, 1u);
}

}  // namespace
}  // namespace licd::camera
