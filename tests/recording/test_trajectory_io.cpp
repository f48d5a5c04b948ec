#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "licd/drivers/recording/trajectory_io.hpp"

namespace {
using licd::recording::parse_tum;

TEST(TrajectoryIo, ParsesCommentsAndNormalizesQuaternions) {
  std::istringstream in("# t x y z qx qy qz qw\n\n1.5 1 2 3 0 0 0 2\n2.0 0 0 0 0 0 1 1\n");
  const auto r = parse_tum(in);
  ASSERT_EQ(r.poses.size(), 2u);
  EXPECT_EQ(r.lines_rejected, 0u);
  EXPECT_DOUBLE_EQ(r.poses[0].t, 1.5);
  EXPECT_DOUBLE_EQ(r.poses[0].p_IinG.y(), 2.0);
  EXPECT_DOUBLE_EQ(r.poses[0].q_ItoG.w(), 1.0);
  EXPECT_NEAR(r.poses[1].q_ItoG.z(), std::sqrt(0.5), 1e-15);
}

TEST(TrajectoryIo, RejectsAndCountsMalformedLines) {
  std::istringstream in("1 2 3\n1 0 0 0 0 0 0 0\n1 0 0 nan 0 0 0 1\n1 0 0 0 0 0 0 1 9\n3 0 0 0 0 0 0 1\n");
  const auto r = parse_tum(in);
  EXPECT_EQ(r.poses.size(), 1u);
  EXPECT_EQ(r.lines_rejected, 4u);
  EXPECT_EQ(r.first_error.rfind("line 1:", 0), 0u) << r.first_error;
}

TEST(TrajectoryIo, WriteThenReadRoundTrips) {
  licd::recording::StampedPose pose;
  pose.t = 1403715273.262140;
  pose.p_IinG = {0.878895, -2.1834, 0.948427};
  pose.q_ItoG = Eigen::Quaterniond(0.069433, -0.824237, -0.106942, -0.551702).normalized();
  const auto path = std::filesystem::temp_directory_path() / "licd_test_tum_roundtrip.txt";
  licd::recording::write_tum(path, {pose});
  const auto r = licd::recording::read_tum(path);
  std::filesystem::remove(path);
  ASSERT_EQ(r.poses.size(), 1u);
  EXPECT_NEAR(r.poses[0].t, pose.t, 1e-6);
  EXPECT_LT((r.poses[0].p_IinG - pose.p_IinG).norm(), 1e-9);
  EXPECT_LT(r.poses[0].q_ItoG.angularDistance(pose.q_ItoG), 1e-8);
}

TEST(TrajectoryIo, ReadsSharedEurocTrajectory) {
  const std::filesystem::path file =
      std::filesystem::path(LICD_SHARED_DATA_DIR) / "trajectories/euroc_V1_01_easy.txt";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "shared data absent: " << file;
  const auto r = licd::recording::read_tum(file);
  EXPECT_EQ(r.lines_rejected, 0u) << r.first_error;
  EXPECT_GT(r.poses.size(), 2800u);
  EXPECT_NEAR(r.poses.back().t - r.poses.front().t, 144.7, 0.1);
}

}  // namespace
