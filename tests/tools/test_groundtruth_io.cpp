// EuRoC ground-truth CSV, read beside TUM: the real slice ships the same Vicon trajectory in
// both formats (../shared/data/real/euroc_V1_01_micro), written by other tools than ours.
#include <filesystem>
#include <sstream>

#include <gtest/gtest.h>

#include "licd/tools/groundtruth_io.hpp"

namespace {

namespace fs = std::filesystem;
const fs::path kSlice = fs::path(LICD_SHARED_DATA_DIR) / "real" / "euroc_V1_01_micro";

TEST(EurocGroundtruth, ParsesNanosecondsPositionAndWxyzQuaternionIgnoringExtraColumns) {
  std::istringstream in(
      "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z [],v...\n"
      "1403715274302142976,0.878612,2.142470,0.947262,0.060514,-0.828459,-0.058956,-0.553641,0.009,-0.014,-0.002\n"
      "1403715274307142912, 1, 2, 3, 0, 0, 0, 2\n"
      "1403715274312142848,1,2,3\n"          // too few columns
      "1403715274317142784,1,2,3,0,0,0,0\n"  // zero quaternion
      "x,1,2,3,1,0,0,0\n");
  const auto r = licd::tools::parse_euroc_groundtruth(in);
  ASSERT_EQ(r.poses.size(), 2u);
  EXPECT_EQ(r.lines_rejected, 3u);
  EXPECT_NE(r.first_error.find("line 4"), std::string::npos) << r.first_error;
  EXPECT_NEAR(r.poses[0].t, 1403715274.302142976, 1e-6);
  EXPECT_DOUBLE_EQ(r.poses[0].p_IinG.y(), 2.142470);
  EXPECT_NEAR(r.poses[0].q_ItoG.w(), 0.060514, 1e-5);
  EXPECT_NEAR(r.poses[0].q_ItoG.z(), -0.553641, 1e-5);
  EXPECT_DOUBLE_EQ(r.poses[1].q_ItoG.z(), 1.0);  // normalized
}

TEST(EurocGroundtruth, TheSlicesCsvAndTumFilesGiveTheSameTrajectory) {
  if (!fs::is_directory(kSlice)) GTEST_SKIP() << "the real EuRoC slice is absent: " << kSlice.string();
  const auto csv = licd::tools::read_trajectory_file(kSlice / "mav0" / "state_groundtruth_estimate0" / "data.csv");
  const auto tum = licd::tools::read_trajectory_file(kSlice / "groundtruth_body.txt");
  EXPECT_EQ(csv.lines_rejected, 0u);
  EXPECT_EQ(tum.lines_rejected, 0u);
  ASSERT_EQ(csv.poses.size(), tum.poses.size());
  ASSERT_GT(csv.poses.size(), 2000u);  // 143.5 s at 20 Hz
  for (std::size_t i = 0; i < csv.poses.size(); i += 97) {
    EXPECT_NEAR(csv.poses[i].t, tum.poses[i].t, 1e-6);
    EXPECT_NEAR((csv.poses[i].p_IinG - tum.poses[i].p_IinG).norm(), 0.0, 1e-6);
    EXPECT_NEAR(csv.poses[i].q_ItoG.angularDistance(tum.poses[i].q_ItoG), 0.0, 1e-6);
  }
}

}  // namespace
