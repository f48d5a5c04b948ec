// lic-sim --imu-csv: the real IMU stream of the EuRoC V1_01 slice re-encoded as Xsens frames at
// its real times on the simulation clock, with the ground truth of the same sequence.
#include <cmath>
#include <filesystem>
#include <vector>

#include <gtest/gtest.h>

#include "licd/drivers/recording/euroc_dataset.hpp"
#include "licd/drivers/xsens/mtdata2.hpp"
#include "licd/drivers/xsens/xbus.hpp"
#include "licd/sim/scenario.hpp"
#include "licd/sim/streams.hpp"

namespace licd::sim {
namespace {

namespace fs = std::filesystem;
const fs::path kSlice = fs::path(LICD_SHARED_DATA_DIR) / "real" / "euroc_V1_01_micro";

TEST(SimRealImu, RealSamplesBecomeXsensFramesAtTheirRealTimes) {
  if (!fs::is_directory(kSlice)) GTEST_SKIP() << "the real EuRoC slice is absent: " << kSlice.string();
  SimConfig config;
  config.trajectory = kSlice / "groundtruth_body.txt";
  config.imu_csv = kSlice / "mav0" / "imu0" / "data.csv";
  config.imu_noise = load_imu_noise(kSlice / "mav0" / "imu0" / "sensor.yaml");
  config.duration_s = 3.0;
  config.camera = false;
  config.lidar = false;
  const Scenario scenario = build_scenario(config);
  ASSERT_TRUE(scenario.real_imu.has_value());
  // The IMU file starts 1.05 s before the ground truth: the span both cover starts with it.
  EXPECT_NEAR(scenario.real_imu->t0_s, 1403715274.312143, 1e-5);
  EXPECT_NEAR(scenario.real_imu->rate_hz, 200.0, 0.5);
  EXPECT_DOUBLE_EQ(scenario.config.standstill_s, 0.0);
  EXPECT_DOUBLE_EQ(scenario.config.imu_noise.accel_walk, 3.0e-3);  // from sensor.yaml

  recording::ImuCsvStats stats;
  const auto csv = recording::parse_euroc_imu_csv(recording::read_text_file(*config.imu_csv), stats);
  std::vector<ImuSample> expected;
  const auto t0_ns = std::llround(scenario.real_imu->t0_s * 1e9);
  for (const auto& s : csv) {
    const std::int64_t tau_ns = s.stamp.sensor_ns - t0_ns;
    if (tau_ns >= 0 && tau_ns <= 3'000'000'000) expected.push_back(s);
  }
  ASSERT_GT(expected.size(), 590u);

  std::vector<std::int64_t> truth_ns;
  Simulation sim(scenario, [&](std::int64_t t, const ImuTruthSample&) { truth_ns.push_back(t); });
  xsens::XbusFramer framer;
  xsens::MtData2Decoder decoder;
  std::vector<xsens::MtData2Packet> decoded;
  WireEvent e;
  while (sim.next(e)) {
    ASSERT_EQ(e.kind, WireEvent::Kind::ImuBytes);
    framer.push(e.bytes);
    while (auto frame = framer.pull()) {
      xsens::MtData2Packet p;
      ASSERT_EQ(decoder.decode(frame->payload, p), xsens::DecodeError::None);
      decoded.push_back(p);
    }
  }
  ASSERT_EQ(decoded.size(), expected.size());
  ASSERT_EQ(truth_ns.size(), expected.size());
  for (std::size_t k = 0; k < decoded.size(); ++k) {
    ASSERT_TRUE(decoded[k].acceleration && decoded[k].rate_of_turn);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR((*decoded[k].acceleration)[static_cast<std::size_t>(i)], expected[k].a_m(i), 1e-5);
      EXPECT_NEAR((*decoded[k].rate_of_turn)[static_cast<std::size_t>(i)], expected[k].w_m(i), 1e-6);
    }
    // Real spacing kept: SampleTimeFine (10 kHz) and the ground-truth clock follow the stamps.
    const double tau = static_cast<double>(expected[k].stamp.sensor_ns - t0_ns) * 1e-9;
    EXPECT_NEAR(static_cast<double>(truth_ns[k] - scenario.time.host_start_ns) * 1e-9, tau, 1e-6);
    const std::uint32_t ticks = *decoded[k].sample_time_fine - scenario.time.imu_tick_origin;
    EXPECT_NEAR(ticks * 1e-4, tau, 0.6e-4);
  }
}

TEST(SimRealImu, NeedsTheTrajectoryOfTheSameSequence) {
  if (!fs::is_directory(kSlice)) GTEST_SKIP() << "the real EuRoC slice is absent: " << kSlice.string();
  SimConfig config;
  config.imu_csv = kSlice / "mav0" / "imu0" / "data.csv";
  EXPECT_THROW(build_scenario(config), std::invalid_argument);  // no --trajectory
  config.trajectory = fs::path(LICD_SHARED_DATA_DIR) / "trajectories" / "tum_corridor1.txt";
  if (fs::exists(*config.trajectory)) {
    EXPECT_THROW(build_scenario(config), std::runtime_error);  // another sequence: no overlap
  }
}

}  // namespace
}  // namespace licd::sim
