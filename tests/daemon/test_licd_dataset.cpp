// licd --replay on a EuRoC folder (the real V1_01 slice): the daemon reads the dataset through
// the same ReplaySource as lic-replay, takes the dataset's calibration where the configuration
// is silent, and --fast gives lic-replay's trajectory.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "licd_fixture.hpp"
#include "licd/tools/trajectory_io.hpp"

namespace {

namespace fs = std::filesystem;
using licd::test::fresh_dir;
using licd::test::read_file;
using licd::test::run_licd;

const fs::path kSlice = fs::path(LICD_SHARED_DATA_DIR) / "real" / "euroc_V1_01_micro";

// config/datasets/euroc.yaml, starting at the first still window: the slice ends before the
// take-off the dataset configuration waits for.
fs::path standing_config(const fs::path& dir) {
  YAML::Node config = YAML::LoadFile(std::string(LICD_SOURCE_DIR) + "/config/datasets/euroc.yaml");
  config["init"]["wait_for_motion"] = false;
  const fs::path file = dir / "euroc_standing.yaml";
  std::ofstream(file) << YAML::Dump(config) << "\n";
  return file;
}

TEST(LicdDataset, FastReplayOfAEurocFolderGivesLicReplaysTrajectory) {
  if (!fs::is_directory(kSlice / "mav0")) GTEST_SKIP() << "the real EuRoC slice is absent: " << kSlice.string();
  const fs::path dir = fresh_dir("licd_dataset_replay");
  const std::string config = standing_config(dir).string();
  ASSERT_EQ(run_licd("--config " + config + " --replay " + kSlice.string() + " --fast --trajectory-out " +
                         (dir / "licd.txt").string() + " --status-socket " + (dir / "status.sock").string(),
                     dir / "err.txt"),
            0)
      << read_file(dir / "err.txt");
  const std::string cmd = std::string(LICD_REPLAY_EXE) + " --config " + config + " --recording " + kSlice.string() +
                          " --trajectory-out " + (dir / "lic_replay.txt").string() + " 2>" + (dir / "err2.txt").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << read_file(dir / "err2.txt");
  const auto a = licd::tools::read_tum(dir / "licd.txt");
  const auto b = licd::tools::read_tum(dir / "lic_replay.txt");
  ASSERT_GE(b.poses.size(), 40u);  // camera updates over the 3.7 s after initialization
  ASSERT_EQ(a.poses.size(), b.poses.size());
  for (std::size_t i = 0; i < a.poses.size(); ++i) {
    EXPECT_NEAR(a.poses[i].t, b.poses[i].t, 1e-6);
    EXPECT_LT((a.poses[i].p_IinG - b.poses[i].p_IinG).norm(), 1e-6) << i;
    EXPECT_LT(a.poses[i].q_ItoG.angularDistance(b.poses[i].q_ItoG), 1e-6) << i;
  }
  // On the dataset's clock: the stamps are EuRoC's (seconds since 1970), within the images' span.
  EXPECT_GT(b.poses.front().t, 1403715273.2);
  EXPECT_LT(b.poses.back().t, 1403715278.0);
  fs::remove_all(dir);
}

}  // namespace
