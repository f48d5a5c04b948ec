// Hardware in the loop without the hardware (issue 6): lic-sim --live plays a simulated VLP-16
// as real UDP datagrams into licd's socket and a simulated Xsens MTi as Xbus bytes into one end
// of a pty pair (socat) whose other end licd reads as its serial device, both at real timing.
// A UDP subscriber checks the pose stream licd sends: every IMU sample after the initialization
// gives a pose (or a counted coalesced one), no invalid datagram, LiDAR sweeps reach the
// estimator, and the poses follow lic-sim's ground truth. lic-sim --live stamps its ground
// truth on the host CLOCK_MONOTONIC base that licd's clock translator maps the sensors onto
// (tools/sim/README.md, time model), so poses and ground truth are matched by time directly.
#include <gtest/gtest.h>

#include <iostream>

#include "licd/eval/alignment.hpp"
#include "licd/eval/association.hpp"
#include "licd/eval/metrics.hpp"
#include "licd/tools/trajectory_io.hpp"
#include "licd_fixture.hpp"
#include "live_fixture.hpp"

namespace {

using namespace licd::test;

constexpr double kDurationS = 20.0;  // lic-sim's 2 s standstill included
constexpr double kImuRateHz = 200.0;

// Counters of licd's exit line.
struct ExitLine {
  std::uint64_t imu = 0, sweeps = 0, lidar_updates = 0, resets = 0, poses = 0, coalesced = 0;
};

std::optional<ExitLine> parse_exit_line(const std::string& err) {
  std::smatch m;
  const std::regex re("(\\d+) IMU samples, (\\d+) LiDAR sweeps, \\d+ camera frames fed; \\d+ updates \\((\\d+) LiDAR, "
                      "\\d+ camera\\), (\\d+) re-initializations, (\\d+) poses \\((\\d+) coalesced");
  if (!std::regex_search(err, m, re)) return std::nullopt;
  return ExitLine{std::stoull(m[1]), std::stoull(m[2]), std::stoull(m[3]),
                  std::stoull(m[4]), std::stoull(m[5]), std::stoull(m[6])};
}

std::vector<licd::tools::StampedPose> to_stamped(const std::vector<licd::daemon::PoseRecord>& records) {
  std::vector<licd::tools::StampedPose> out;
  for (const auto& r : records) {
    licd::tools::StampedPose p;
    p.t = static_cast<double>(r.monotonic_ns) * 1e-9;
    p.p_IinG = {r.p_IinG[0], r.p_IinG[1], r.p_IinG[2]};
    p.q_ItoG = licd::daemon::q_ItoG(r);
    out.push_back(p);
  }
  return out;
}

// Polls the status until licd has taken `samples` IMU samples (the last ones may still be in
// the pty or the queue on a loaded machine), at most `timeout`.
std::optional<std::string> wait_for_imu_samples(const fs::path& socket, std::uint64_t samples,
                                                std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  auto json = status_json(socket);
  while (std::chrono::steady_clock::now() < until &&
         !(json && std::stoull(status_value(*json, "imu", "samples").value_or("0")) >= samples)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    json = status_json(socket);
  }
  return json;
}

TEST(LicdHil, SimulatedSensorsLiveGivePosesThatFollowTheGroundTruth) {
  if (std::system("command -v socat >/dev/null 2>&1") != 0) GTEST_SKIP() << "socat not installed (pty pair for the IMU)";
  const fs::path dir = fresh_dir("licd_hil");
  // The estimator configuration with lic-sim's true calibration: a 0.5 s offline run of the
  // same scenario writes it (the live run writes it only once it starts sending).
  const std::string cal_cmd = std::string(LICD_SIM_EXE) + " --no-camera --duration 0.5 --out " + (dir / "cal").string() +
                              " >" + (dir / "cal.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(cal_cmd.c_str()), 0) << read_file(dir / "cal.txt");

  const fs::path sensor_end = dir / "mti", licd_end = dir / "ttyLICD";
  Child socat({"socat", "pty,raw,echo=0,link=" + sensor_end.string(), "pty,raw,echo=0,link=" + licd_end.string()});
  ASSERT_TRUE(socat.ok());
  for (int i = 0; i < 500 && !(fs::exists(sensor_end) && fs::exists(licd_end)); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(fs::exists(sensor_end) && fs::exists(licd_end)) << "socat did not create the pty pair";

  PoseReceiver rx;
  const std::uint16_t data_port = free_udp_port(), position_port = free_udp_port();
  std::ofstream(dir / "licd.yaml") << "sensors:\n  imu: {device: " << licd_end.string()
                                   << ", baud: 921600, rate_hz: 200}\n  lidar: {bind_address: 127.0.0.1, data_port: "
                                   << data_port << ", position_port: " << position_port
                                   << ", source_address: 127.0.0.1}\n  camera: {enabled: false}\nstatus: {socket: "
                                   << (dir / "status.sock").string() << "}\nestimator:\n"
                                   << indented(read_file(dir / "cal" / "estimator.yaml")) << "\n";
  Child licd({LICD_EXE, "--config", (dir / "licd.yaml").string(), "--udp-out", "127.0.0.1:" + std::to_string(rx.port())},
             dir / "licd_err.txt");
  ASSERT_TRUE(licd.ok());
  ASSERT_TRUE(wait_for_status(dir / "status.sock", std::chrono::seconds(10))) << read_file(dir / "licd_err.txt");

  const auto t0 = std::chrono::steady_clock::now();
  const int sim_rc = std::system((std::string(LICD_SIM_EXE) + " --live --no-camera --duration " + std::to_string(kDurationS) +
                                  " --lidar-host 127.0.0.1 --lidar-port " + std::to_string(data_port) + " --position-port " +
                                  std::to_string(position_port) + " --imu-device " + sensor_end.string() + " --out " +
                                  (dir / "truth").string() + " >" + (dir / "sim.txt").string() + " 2>&1")
                                     .c_str());
  ASSERT_EQ(sim_rc, 0) << read_file(dir / "sim.txt");
  const std::string sim_err = read_file(dir / "sim.txt");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(sim_err, m, std::regex("(\\d+) lidar packets, (\\d+) imu samples, \\d+ images, (\\d+) late, "
                                                       "(\\d+) send errors"))) << sim_err;
  const std::uint64_t sim_imu = std::stoull(m[2]);
  EXPECT_EQ(m[4], "0") << sim_err;
  std::cout << "lic-sim --live: " << m[0] << " in "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s\n";

  const auto json = wait_for_imu_samples(dir / "status.sock", sim_imu, std::chrono::seconds(5));
  ASSERT_TRUE(json) << read_file(dir / "licd_err.txt");
  EXPECT_EQ(status_value(*json, "imu", "samples"), std::to_string(sim_imu)) << *json;
  EXPECT_EQ(status_value(*json, "estimator", "state"), "tracking") << *json;
  EXPECT_EQ(licd.terminate(), 0) << read_file(dir / "licd_err.txt");
  rx.finish();
  const std::string licd_err = read_file(dir / "licd_err.txt");
  const auto exit_line = parse_exit_line(licd_err);
  ASSERT_TRUE(exit_line) << licd_err;
  std::cout << "licd: " << exit_line->imu << " IMU samples, " << exit_line->sweeps << " sweeps, " << exit_line->lidar_updates
            << " LiDAR updates, " << exit_line->poses << " poses (" << exit_line->coalesced << " coalesced), "
            << rx.stats().valid << " received\n";

  // Sensors: every IMU sample and the LiDAR sweeps (7 Hz) reached the estimator and were used.
  EXPECT_EQ(exit_line->imu, sim_imu);
  EXPECT_GT(exit_line->sweeps, static_cast<std::uint64_t>(0.8 * 7.0 * kDurationS)) << licd_err;
  EXPECT_GT(exit_line->lidar_updates, static_cast<std::uint64_t>(0.5 * 7.0 * (kDurationS - 3.0))) << licd_err;
  EXPECT_EQ(exit_line->resets, 0u) << licd_err;

  // The stream: valid datagrams only, one pose per IMU sample from the initialization on;
  // the ones the outputs coalesced under load are counted, not lost.
  EXPECT_EQ(rx.stats().invalid, 0u);
  EXPECT_EQ(rx.stats().out_of_order, 0u);
  ASSERT_GT(rx.poses().size(), 100u) << licd_err;
  EXPECT_EQ(rx.stats().valid + exit_line->coalesced, exit_line->poses);
  const double tracked_s = static_cast<double>(rx.poses().back().monotonic_ns - rx.poses().front().monotonic_ns) * 1e-9;
  EXPECT_GT(tracked_s, kDurationS - 4.0);  // initialized at the end of the 2 s standstill
  EXPECT_NEAR(static_cast<double>(exit_line->poses), tracked_s * kImuRateHz + 1.0, 0.01 * tracked_s * kImuRateHz);
  std::size_t tracking = 0;
  for (const auto& p : rx.poses()) tracking += p.status == licd::daemon::TrackingStatus::kTracking;
  EXPECT_GT(tracking, rx.poses().size() * 9 / 10);

  // Accuracy: poses matched to the ground truth at their stamps, posyaw-aligned (the
  // estimator's world differs from lic-sim's by the unobservable yaw and position).
  auto gt = licd::tools::read_tum(dir / "truth" / "groundtruth.txt");
  ASSERT_EQ(gt.lines_rejected, 0u) << gt.first_error;
  auto est = to_stamped(rx.poses());
  licd::eval::drop_non_increasing(est);
  const auto pairs = licd::eval::associate(gt.poses, est, 0.02);
  // The last pose may be stamped a few microseconds past the last ground-truth sample (the
  // clock translator's residual), hence outside its span.
  EXPECT_LE(pairs.rejected_outside + pairs.rejected_gap, 1u);
  ASSERT_GT(pairs.est.size(), est.size() * 9 / 10);
  const auto S = licd::eval::align(licd::eval::AlignMethod::posyaw, pairs);
  const auto ate = licd::eval::ate(licd::eval::pose_errors(licd::eval::apply_alignment(S, pairs.est), pairs.gt));
  const double length_m = licd::eval::cumulative_distance(pairs.gt).back();
  std::cout << "ATE over " << ate.count << " poses, " << length_m << " m: " << ate.position_rmse_m << " m, "
            << ate.orientation_rmse_deg << " deg (max " << ate.position_max_m << " m, " << ate.orientation_max_deg
            << " deg)\n";
  EXPECT_GT(length_m, 5.0);
  // Measured (03:59 UTC, loaded 2-core machine, 13.1 m): 0.0086 m, 0.108 deg; bounds ~5x.
  EXPECT_LT(ate.position_rmse_m, 0.05);
  EXPECT_LT(ate.orientation_rmse_deg, 0.5);
  fs::remove_all(dir);
}

}  // namespace
