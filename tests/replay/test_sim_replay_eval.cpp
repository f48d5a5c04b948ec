// End to end on the room world with the EuRoC V1_01 motion, camera and IMU only: lic-sim
// writes a short recording, lic-replay runs the estimator over it, and lic-eval's library
// scores the result against the simulator's ground truth. A working pipeline tracks within a
// few centimetres and is consistent; a broken one (wrong extrinsics convention, time base,
// tracker) diverges by metres or has a NEES far outside the band.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

#include "licd/eval/evaluate.hpp"

namespace {

namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = fs::temp_directory_path() / ("licd-e2e-" + std::to_string(rd()) + std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

int run(const std::string& command) { return std::system((command + " 2>&1").c_str()); }

TEST(SimReplayEval, RoomV1_01CameraImuTracksConsistently) {
  const fs::path motion = fs::path(LICD_SHARED_DATA_DIR) / "trajectories" / "euroc_V1_01_easy.txt";
  if (!fs::exists(motion)) GTEST_SKIP() << "shared trajectory absent: " << motion;
  TempDir dir;
  const fs::path rec = dir.path() / "rec";
  ASSERT_EQ(run(std::string(LICD_SIM_EXE) + " --out " + rec.string() + " --trajectory " + motion.string() +
                " --world room --seed 3 --duration 22 --no-lidar"),
            0);
  const fs::path est = dir.path() / "EST.txt", cov = dir.path() / "COV.txt";
  ASSERT_EQ(run(std::string(LICD_REPLAY_EXE) + " --config " + (rec / "estimator.yaml").string() + " --recording " +
                rec.string() + " --sensors imu,camera --trajectory-out " + est.string() + " --covariance-out " +
                cov.string()),
            0);

  licd::eval::RunInputs inputs;
  inputs.name = "seed3";
  inputs.groundtruth = rec / "groundtruth.txt";
  inputs.estimate = est;
  inputs.covariance = cov;
  const licd::eval::RunResult result = licd::eval::evaluate_run(inputs, {});
  const licd::eval::Aggregate a = licd::eval::aggregate({result});
  std::printf("ATE %.4f m %.3f deg, NEES orientation %.2f position %.2f\n", a.ate_position_m,
              a.ate_orientation_deg, a.nees_orientation, a.nees_position);
  EXPECT_GT(result.counts.associated, 100u);  // one estimate per image (10 Hz) after init
  // Measured (seed 3, the estimator.yaml lic-sim writes, 12 SLAM points): 0.0045 m, 0.29 deg,
  // NEES 0.9 / 0.7 (MSCKF only: 0.005 m, 0.12 deg, NEES 0.8 / 0.8; 14 s of tracking after the
  // static start: little drift yet). The same recording
  // with the camera time offset's sign flipped (-0.01 s, held fixed): 0.10 m, 1.9 deg, NEES
  // 51 / 138.
  EXPECT_LT(a.ate_position_m, 0.05);
  EXPECT_LT(a.ate_orientation_deg, 0.5);
  ASSERT_EQ(a.nees_runs, 1u);
  EXPECT_GT(a.nees_orientation, 0.2);
  EXPECT_LT(a.nees_orientation, 10.0);
  EXPECT_GT(a.nees_position, 0.1);
  EXPECT_LT(a.nees_position, 10.0);
}

}  // namespace
