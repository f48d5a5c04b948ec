// lic-replay end to end on a recording written with the recording and Xsens encoders: IMU
// only (still, then shaken), the estimator initializes and the trajectory file gets its
// initial pose; bad arguments fail with a message.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "licd/drivers/recording/manifest.hpp"
#include "licd/drivers/recording/pcap_writers.hpp"
#include "licd/drivers/xsens/mtdata2.hpp"
#include "licd/tools/trajectory_io.hpp"

namespace {

namespace fs = std::filesystem;

fs::path write_imu_recording(const fs::path& dir) {
  fs::create_directories(dir);
  licd::recording::Manifest m;
  m.source = "simulation";
  m.start_monotonic_ns = 1'000'000'000;
  m.imu = licd::recording::ImuStream{};
  m.imu->rate_hz = 200.0;
  licd::recording::write_manifest(dir / "recording.yaml", m);
  licd::recording::SerialCaptureWriter imu(dir / "imu.pcap");
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 0.01);
  for (int k = 0; k < 200 * 6; ++k) {
    const double t = k / 200.0;
    licd::xsens::MtData2Packet p;
    p.packet_counter = static_cast<std::uint16_t>(k);
    p.sample_time_fine = static_cast<std::uint32_t>(k * 50);  // 10 kHz ticks
    const double shake = t > 3.0 ? 1.5 * std::sin(12.0 * t) : 0.0;
    p.acceleration = std::array<double, 3>{shake + n(rng), n(rng), 9.81 + n(rng)};
    p.rate_of_turn = std::array<double, 3>{0.002 + n(rng) * 0.1, n(rng) * 0.1, 0.3 * shake};
    const auto bytes = licd::xsens::encode_mtdata2_frame(p);
    imu.write(m.start_monotonic_ns + static_cast<std::int64_t>(t * 1e9) + 300'000, bytes);
  }
  imu.close();
  return dir;
}

int run(const std::string& args) {
  return std::system((std::string(LICD_REPLAY_EXE) + " " + args + " 2>/dev/null").c_str());
}

TEST(LicReplay, InitializesFromAnImuRecordingAndWritesTheTrajectory) {
  const fs::path dir = fs::temp_directory_path() / "licd_test_replay";
  fs::remove_all(dir);
  write_imu_recording(dir / "rec");
  const std::string config = std::string(LICD_SOURCE_DIR) + "/config/estimator/simulation.yaml";
  const fs::path est = dir / "EST.txt", cov = dir / "COV.txt";
  ASSERT_EQ(run("--config " + config + " --recording " + (dir / "rec").string() +
                " --trajectory-out " + est.string() + " --covariance-out " + cov.string() +
                " --sensors imu"),
            0);
  const auto traj = licd::tools::read_tum(est);
  ASSERT_GE(traj.poses.size(), 1u);
  const auto& first = traj.poses.front();
  EXPECT_NEAR(first.t, 1.5, 0.1);  // data from 1 s; the first still window (init.window_s 0.5 s): a start at rest at once
  EXPECT_LT(first.p_IinG.norm(), 1e-9);
  // Level IMU: the gravity-aligned start orientation has no roll or pitch.
  const Eigen::Vector3d up = first.q_ItoG.toRotationMatrix() * Eigen::Vector3d::UnitZ();
  EXPECT_GT(up.z(), 0.9999);
  EXPECT_TRUE(fs::file_size(cov) > 0);
  fs::remove_all(dir);
}

TEST(LicReplay, RefusesBadArguments) {
  const std::string config = std::string(LICD_SOURCE_DIR) + "/config/estimator/simulation.yaml";
  EXPECT_NE(run("--config " + config + " --recording /nonexistent --trajectory-out /dev/null"), 0);
  EXPECT_NE(run("--config /nonexistent --recording /tmp --trajectory-out /dev/null"), 0);
  EXPECT_NE(run("--config " + config + " --recording /tmp --trajectory-out /dev/null --sensors camera"), 0);
}

}  // namespace
