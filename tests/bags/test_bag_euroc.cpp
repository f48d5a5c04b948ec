// The real EuRoC slice (../shared/data/real/euroc_V1_01_micro: 95 images of the Vicon room,
// 145 s of ADIS16448 IMU) written as a ROS 1 bag by python3-rosbag (euroc_to_ros1.py: mono8
// Image) and as a ROS 2 MCAP by @mcap/core (js/euroc_to_mcap.js: the PNG files as
// CompressedImage): every IMU sample and every pixel comes back as the folder holds them.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "bag_checks.hpp"
#include "licd/drivers/camera/euroc.hpp"
#include "temp_dir.hpp"

namespace {

using namespace bag_test;

const std::filesystem::path kMav0 = std::filesystem::path(LICD_SHARED_DATA_DIR) / "real" / "euroc_V1_01_micro" / "mav0";

struct CsvImu {
  std::int64_t stamp_ns;
  double v[6];
};

std::vector<CsvImu> read_imu_csv() {
  std::vector<CsvImu> out;
  std::ifstream in(kMav0 / "imu0" / "data.csv");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream fields(line);
    std::string f;
    CsvImu s{};
    std::getline(fields, f, ',');
    s.stamp_ns = std::stoll(f);
    for (double& v : s.v) {
      std::getline(fields, f, ',');
      v = std::strtod(f.c_str(), nullptr);
    }
    out.push_back(s);
  }
  return out;
}

void check_against_folder(const std::filesystem::path& bag) {
  const auto imu = read_imu_csv();
  licd::camera::EurocReader camera(kMav0 / "cam0");
  BagSource source(bag, {});  // one IMU and one camera topic: picked without names
  std::size_t imu_at = 0, frames = 0;
  std::int64_t last_ns = INT64_MIN;
  while (auto e = source.next()) {
    ASSERT_GE(e->arrival_ns, last_ns);
    last_ns = e->arrival_ns;
    if (e->kind == Event::ImuDecoded) {
      ASSERT_LT(imu_at, imu.size());
      const auto& s = imu[imu_at++];
      ASSERT_EQ(e->imu.stamp.sensor_ns, s.stamp_ns);
      for (int k = 0; k < 3; ++k) {
        ASSERT_EQ(e->imu.w_m[k], s.v[k]);  // the same double: both parse the CSV text exactly
        ASSERT_EQ(e->imu.a_m[k], s.v[3 + k]);
      }
      continue;
    }
    ASSERT_EQ(e->kind, Event::CameraImage);
    const auto expected = camera.next();
    ASSERT_TRUE(expected.has_value());
    EXPECT_EQ(e->frame.stamp.sensor_ns, expected->stamp.sensor_ns);
    ASSERT_EQ(e->frame.image.width, expected->image.width);
    ASSERT_EQ(e->frame.image.height, expected->image.height);
    for (int v = 0; v < expected->image.height; ++v) {
      for (int u = 0; u < expected->image.width; ++u) ASSERT_EQ(e->frame.image.at(u, v), expected->image.at(u, v));
    }
    ++frames;
  }
  EXPECT_EQ(imu_at, imu.size());
  EXPECT_EQ(frames, 95u);
  EXPECT_FALSE(camera.next().has_value());
  EXPECT_EQ(source.bag_stats().errors.size(), 0u);
}

TEST(BagFromEuroc, Ros1BagHoldsTheFolderSampleForSampleAndPixelForPixel) {
  if (!std::filesystem::exists(kMav0)) GTEST_SKIP() << "shared data absent: " << kMav0;
  TempDir dir;
  const auto bag = dir.path() / "V1_01_micro.bag";
  const int rc = run("/usr/bin/python3 " + (kBagTests / "euroc_to_ros1.py").string() + " " + kMav0.string() + " " +
                     bag.string());
  if (rc == 77) GTEST_SKIP() << "python3-rosbag missing";
  ASSERT_EQ(rc, 0);
  check_against_folder(bag);
}

TEST(BagFromEuroc, McapHoldsTheFolderSampleForSampleAndPixelForPixel) {
  if (!std::filesystem::exists(kMav0)) GTEST_SKIP() << "shared data absent: " << kMav0;
  if (!node_writer_available()) GTEST_SKIP() << "node or tests/bags/js/node_modules missing";
  TempDir dir;
  const auto mcap = dir.path() / "V1_01_micro.mcap";
  ASSERT_EQ(run("node " + (kBagTests / "js" / "euroc_to_mcap.js").string() + " " + kMav0.string() + " " + mcap.string()),
            0);
  check_against_folder(mcap);
}

}  // namespace
