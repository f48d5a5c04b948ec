// licd end to end on recordings written in the test: `licd --replay` streams IMU-rate poses to a
// UDP subscriber (rate, completeness, valid datagrams), gives the same filter trajectory as the
// single-threaded estimator run over the same recording (lic-replay's path), names the key of a
// bad configuration, and flags a silent IMU lost within the timeout, then alive again.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <regex>
#include <sstream>

#include "licd/core/estimator/config.hpp"
#include "licd/core/estimator/estimator.hpp"
#include "licd/daemon/exit_status.hpp"
#include "licd/daemon/pose_datagram.hpp"
#include "licd/daemon/status_board.hpp"
#include "licd/drivers/common/clock_translator.hpp"
#include "licd/drivers/recording/recording_reader.hpp"
#include "licd/drivers/xsens/stream_decoder.hpp"
#include "licd/tools/trajectory_io.hpp"
#include "licd_fixture.hpp"
#include "vlp16_test_util.hpp"

namespace {

using namespace licd::test;

const std::string kSimConfig = std::string(LICD_SOURCE_DIR) + "/config/estimator/simulation.yaml";

// The single-threaded reference: recording -> Xsens decoder + clock translator -> estimator.
std::vector<licd::estimator::PoseEstimate> reference_updates(const fs::path& rec, const std::string& config_file) {
  auto cfg = licd::estimator::parse_estimator_config(read_file(config_file));
  EXPECT_TRUE(cfg.ok) << cfg.error;
  cfg.config.camera.enabled = false;
  cfg.config.lidar.enabled = false;
  licd::estimator::Estimator est(cfg.config);
  licd::ClockTranslator clock;
  licd::xsens::XsensStreamDecoder decoder(
      [&clock](std::int64_t s, std::int64_t a) { return clock.observe(s, a); });
  licd::recording::RecordingReader reader(rec);
  std::vector<licd::estimator::PoseEstimate> out;
  while (auto ev = reader.next()) {
    if (ev->kind != licd::recording::Event::ImuSerial) continue;
    decoder.push(ev->bytes, ev->arrival_ns, [&](const licd::xsens::MtData2Packet&, const std::optional<licd::ImuSample>& s) {
      if (!s) return;
      for (const auto& u : est.feed_imu(*s).updates) out.push_back(u);
    });
  }
  return out;
}

// config/estimator/simulation.yaml with the LiDAR on (an estimator-only file: its switches are
// the daemon's).
void write_lidar_config(const fs::path& file) {
  std::string text = read_file(kSimConfig);
  const std::string off = "  enabled: false                   # LiDAR subsystem";
  const auto at = text.find(off);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, off.size(), "  enabled: true  #");
  std::ofstream(file) << text;
}

// The same as a daemon configuration whose health monitors ignore that only the IMU contributes
// and its position uncertainty grows (the synthetic sweeps give the filter no planes: dead
// reckoning, truthfully imu_only and covariance_growth otherwise): the status then follows the
// streams' liveness alone.
void write_liveness_config(const fs::path& estimator_file, const fs::path& file, const std::string& sensors) {
  std::istringstream lines(read_file(estimator_file));
  std::ostringstream out;
  out << "sensors: " << sensors << "\nhealth: {imu_only_timeout_s: 600, max_position_sigma_m: 1000, lost_position_sigma_m: 10000}\nestimator:\n";
  for (std::string line; std::getline(lines, line);) out << "  " << line << "\n";
  std::ofstream(file) << out.str();
}

void write_lidar_liveness_config(const fs::path& file) {
  write_lidar_config(file);
  write_liveness_config(file, file, "{lidar: {enabled: true}}");
}

// licd --replay REC with `pace` (--speed X) and UDP poses to rx; rx is finished after the last
// datagrams in flight. Returns licd's exit status (stderr in dir/err.txt).
int replay_to(PoseReceiver& rx, const std::string& config, const std::string& rec, const std::string& pace,
              const fs::path& dir) {
  const int rc = run_licd("--config " + config + " --replay " + rec + " " + pace + " --udp-out 127.0.0.1:" +
                              std::to_string(rx.port()) + " --status-socket " + (dir / "status.sock").string(),
                          dir / "err.txt");
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  rx.finish();
  return rc;
}

// Statuses of the records around a sensor outage [gap_from, gap_to) (recording time): before
// it, from `settle_ns` after it began, and from `recover_ns` after it ended.
struct OutageStatus {
  std::size_t tracking_before = 0, in_gap = 0, degraded_in_gap = 0, after = 0, tracking_after = 0;
  std::string other_after;  // health of the first record after the outage that is not tracking
};
OutageStatus outage_status(const std::vector<licd::daemon::PoseRecord>& poses, std::int64_t gap_from_ns,
                           std::int64_t gap_to_ns, std::int64_t settle_ns, std::int64_t recover_ns) {
  using licd::daemon::TrackingStatus;
  OutageStatus o;
  for (const auto& p : poses) {
    if (p.status == TrackingStatus::kInitializing) continue;
    const std::int64_t t = p.monotonic_ns;
    if (t < gap_from_ns) {
      o.tracking_before += p.status == TrackingStatus::kTracking;
    } else if (t >= gap_from_ns + settle_ns && t < gap_to_ns) {
      ++o.in_gap;
      o.degraded_in_gap += p.status == TrackingStatus::kDegraded;
    } else if (t >= gap_to_ns + recover_ns) {
      ++o.after;
      o.tracking_after += p.status == TrackingStatus::kTracking;
      if (p.status != TrackingStatus::kTracking && o.other_after.empty()) o.other_after = describe(health_of(p));
    }
  }
  return o;
}

// The counts only make the check non-vacuous: under load the output thread coalesces poses.
void expect_degraded_only_in_gap(const OutageStatus& o) {
  EXPECT_GT(o.tracking_before, 20u);
  ASSERT_GT(o.in_gap, 10u);
  EXPECT_EQ(o.degraded_in_gap, o.in_gap);
  ASSERT_GT(o.after, 20u);
  EXPECT_EQ(o.tracking_after, o.after) << o.other_after;
}

TEST(LicdReplay, StreamsImuRatePosesToAUdpSubscriber) {
  const fs::path dir = fresh_dir("licd_replay_stream");
  write_imu_recording(dir / "rec", {});
  PoseReceiver rx;
  const auto wall_start = std::chrono::steady_clock::now();
  const int rc = replay_to(rx, kSimConfig, (dir / "rec").string(), "--speed 2", dir);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  ASSERT_EQ(rc, 0) << read_file(dir / "err.txt");
  // licd reports how many poses it published; all of them must have arrived, valid and in order.
  std::smatch m;
  const std::string err = read_file(dir / "err.txt");
  ASSERT_TRUE(std::regex_search(err, m, std::regex("(\\d+) poses \\((\\d+) coalesced"))) << err;
  const auto published = std::stoull(m[1]);
  const auto coalesced = std::stoull(m[2]);
  ASSERT_GT(published, 400u);  // initialized after ~3 s of the 6 s: ~600 IMU-rate poses
  EXPECT_EQ(rx.stats().invalid, 0u);
  EXPECT_EQ(rx.stats().out_of_order, 0u);
  // The output thread sends only the newest pose when it falls behind (coalesced, counted);
  // every other pose arrives: the sequence gaps (and the poses before the first one received)
  // are exactly the coalesced ones, and the newest pose always goes out. How many coalesce
  // depends on the load (1-5 % on a loaded 2-core machine, up to 60 % at load average 12-14):
  // a throughput figure for tools/bench (bench_daemon_load), not for this test.
  const auto& poses = rx.poses();
  ASSERT_GE(poses.size(), 50u);  // enough for the checks below to mean something
  EXPECT_EQ(rx.stats().valid + coalesced, published);
  EXPECT_EQ(rx.stats().lost + poses.front().sequence, coalesced);
  EXPECT_EQ(poses.back().sequence + 1, published);
  // Rate: 200 Hz in estimate time (every published pose has a sequence number, coalesced or not).
  const double span_s = static_cast<double>(poses.back().monotonic_ns - poses.front().monotonic_ns) * 1e-9;
  EXPECT_NEAR(static_cast<double>(poses.back().sequence - poses.front().sequence) / span_s, 200.0, 2.0);
  // Paced at --speed 2: the 6 s recording takes at least 3 s (load can only make it longer).
  EXPECT_GE(wall_s, 2.9);
  for (const auto& p : poses) {
    EXPECT_EQ(p.sensors & licd::daemon::kSensorImu, licd::daemon::kSensorImu);
    EXPECT_NE(p.status, licd::daemon::TrackingStatus::kLost);
  }
  EXPECT_EQ(poses.back().status, licd::daemon::TrackingStatus::kTracking);
  fs::remove_all(dir);
}

TEST(LicdReplay, FastReplayGivesTheSingleThreadedTrajectory) {
  const fs::path dir = fresh_dir("licd_replay_same");
  write_imu_recording(dir / "rec", {});
  const fs::path est = dir / "EST.txt";
  ASSERT_EQ(run_licd("--config " + kSimConfig + " --replay " + (dir / "rec").string() + " --fast --trajectory-out " +
                         est.string() + " --status-socket " + (dir / "status.sock").string(),
                     dir / "err.txt"),
            0)
      << read_file(dir / "err.txt");
  const auto ref = reference_updates(dir / "rec", kSimConfig);
  const auto got = licd::tools::read_tum(est);
  ASSERT_GT(ref.size(), 0u);
  ASSERT_EQ(got.poses.size(), ref.size());
  for (std::size_t i = 0; i < ref.size(); ++i) {
    EXPECT_NEAR(got.poses[i].t, ref[i].t, 1e-6);
    EXPECT_LT((got.poses[i].p_IinG - ref[i].p_IinG).norm(), 1e-6) << i;
    EXPECT_LT(got.poses[i].q_ItoG.angularDistance(Eigen::Quaterniond(ref[i].R_ItoG)), 1e-6) << i;
  }
  fs::remove_all(dir);
}

// A recording with VLP-16 packets: the replay decodes them into sweeps and the estimator loop
// feeds every one to the estimator (the IMU path is unchanged).
TEST(LicdReplay, LidarSweepsReachTheEstimator) {
  const fs::path dir = fresh_dir("licd_replay_lidar");
  write_imu_recording(dir / "rec", {200.0, 4.0, 2.0});
  licd::recording::Manifest m = licd::recording::read_manifest(dir / "rec" / "recording.yaml");
  m.lidar = licd::recording::LidarStream{};
  licd::recording::write_manifest(dir / "rec" / "recording.yaml", m);
  {
    licd::recording::UdpPcapWriter lidar(dir / "rec" / "lidar.pcap");
    const auto packets = licd::vlp16::test::spin(754 * 2, 10.0);  // 2 s: 20 revolutions
    licd::recording::Endpoint src{{192, 168, 1, 201}, 2368}, dst{{192, 168, 1, 77}, 2368};
    for (std::size_t k = 0; k < packets.size(); ++k) {
      const auto t_ns = m.start_monotonic_ns + 1'000'000'000 + static_cast<std::int64_t>(k) * 1'326'000;
      lidar.write(t_ns, src, dst, licd::vlp16::test::encode(packets[k]));
    }
  }
  write_lidar_config(dir / "lidar.yaml");
  ASSERT_EQ(run_licd("--config " + (dir / "lidar.yaml").string() + " --replay " + (dir / "rec").string() +
                         " --fast --status-socket " + (dir / "status.sock").string(),
                     dir / "err.txt"),
            0)
      << read_file(dir / "err.txt");
  const std::string err = read_file(dir / "err.txt");
  std::smatch match;
  ASSERT_TRUE(std::regex_search(err, match, std::regex("(\\d+) IMU samples, (\\d+) LiDAR sweeps"))) << err;
  EXPECT_EQ(std::stoull(match[1]), 800u);
  EXPECT_GE(std::stoull(match[2]), 19u);  // 20 revolutions: the first partial one is not delivered
  EXPECT_LE(std::stoull(match[2]), 20u);
  fs::remove_all(dir);
}

// A replay at real time whose VLP-16 stream stops for 1.5 s: the records say degraded from
// status.sensor_timeout_s (0.5 s) after the last packet on, and tracking again once packets
// return, without a restart (the same StreamHealth watches the camera).
TEST(LicdReplay, SilentLidarDegradesTheStatusUntilItReturns) {
  const fs::path dir = fresh_dir("licd_replay_lidar_gap");
  ImuRecordingSpec spec;
  spec.duration_s = 9.0;
  write_imu_recording(dir / "rec", spec);
  licd::recording::Manifest m = licd::recording::read_manifest(dir / "rec" / "recording.yaml");
  m.lidar = licd::recording::LidarStream{};
  licd::recording::write_manifest(dir / "rec" / "recording.yaml", m);
  const std::int64_t t0_ns = m.start_monotonic_ns + 1'000'000'000;
  const std::int64_t gap_from_ns = m.start_monotonic_ns + 5'000'000'000, gap_to_ns = gap_from_ns + 1'500'000'000;
  {
    licd::recording::UdpPcapWriter lidar(dir / "rec" / "lidar.pcap");
    const auto packets = licd::vlp16::test::spin(754 * 8, 10.0);
    licd::recording::Endpoint src{{192, 168, 1, 201}, 2368}, dst{{192, 168, 1, 77}, 2368};
    for (std::size_t k = 0; k < packets.size(); ++k) {
      const auto t_ns = t0_ns + static_cast<std::int64_t>(k) * 1'326'000;
      if (t_ns >= gap_from_ns && t_ns < gap_to_ns) continue;
      lidar.write(t_ns, src, dst, licd::vlp16::test::encode(packets[k]));
    }
  }
  write_lidar_liveness_config(dir / "lidar.yaml");
  PoseReceiver rx;
  const int rc = replay_to(rx, (dir / "lidar.yaml").string(), (dir / "rec").string(), "--speed 1", dir);
  ASSERT_EQ(rc, 0) << read_file(dir / "err.txt");
  // timeout + scheduling slack after the last packet; 0.2 s after the first one again
  expect_degraded_only_in_gap(outage_status(rx.poses(), gap_from_ns, gap_to_ns, 700'000'000, 200'000'000));
  fs::remove_all(dir);
}

// The IMU falls silent for longer than status.sensor_timeout_s: the daemon starts a new filter,
// bumps reset_counter in the records (MAVLink, CAN and the datagram carry it) and tracks again
// once the new filter has initialized.
TEST(LicdReplay, AnImuGapReinitializesAndBumpsTheResetCounter) {
  const fs::path dir = fresh_dir("licd_replay_reset");
  ImuRecordingSpec spec;
  spec.duration_s = 12.0;
  spec.gap_from_s = 5.0;
  spec.gap_to_s = 6.0;
  spec.rest_after_gap_s = 3.0;
  write_imu_recording(dir / "rec", spec);
  // IMU only: after the restart in motion the position uncertainty is that of dead reckoning
  // (covariance_growth, truthfully); this test is about the reset counter and the restart.
  write_liveness_config(kSimConfig, dir / "imu.yaml", "{lidar: {enabled: false}, camera: {enabled: false}}");
  PoseReceiver rx;
  const int rc = replay_to(rx, (dir / "imu.yaml").string(), (dir / "rec").string(), "--speed 2", dir);
  ASSERT_EQ(rc, 0) << read_file(dir / "err.txt");
  EXPECT_NE(read_file(dir / "err.txt").find("1 re-initializations"), std::string::npos) << read_file(dir / "err.txt");
  const auto& poses = rx.poses();
  ASSERT_FALSE(poses.empty());
  const std::int64_t gap_end_ns = 1'000'000'000 + 6'000'000'000LL;  // the recording's clock
  std::size_t before = 0, after = 0;
  for (const auto& p : poses) {
    if (p.monotonic_ns < gap_end_ns - 1'000'000'000) {
      EXPECT_EQ(p.reset_counter, 0u);
      ++before;
    } else if (p.monotonic_ns >= gap_end_ns) {
      EXPECT_EQ(p.reset_counter, 1u);
      ++after;
    }
  }
  EXPECT_GT(before, 20u);  // tracking from ~3 s to the gap at 5 s (poses coalesce under load)
  EXPECT_GT(after, 20u);   // and again after the re-initialization
  EXPECT_EQ(poses.back().status, licd::daemon::TrackingStatus::kTracking) << describe(health_of(poses.back()));
  fs::remove_all(dir);
}

#ifdef LICD_REPLAY_EXE
TEST(LicdReplay, SameTrajectoryAsLicReplay) {
  const fs::path dir = fresh_dir("licd_replay_vs_lic_replay");
  write_imu_recording(dir / "rec", {});
  const std::string rec = (dir / "rec").string();
  ASSERT_EQ(run_licd("--config " + kSimConfig + " --replay " + rec + " --fast --trajectory-out " +
                         (dir / "licd.txt").string() + " --status-socket " + (dir / "status.sock").string(),
                     dir / "err.txt"),
            0)
      << read_file(dir / "err.txt");
  const std::string cmd = std::string(LICD_REPLAY_EXE) + " --config " + kSimConfig + " --recording " + rec +
                          " --sensors imu --trajectory-out " + (dir / "lic_replay.txt").string() + " 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const auto a = licd::tools::read_tum(dir / "licd.txt");
  const auto b = licd::tools::read_tum(dir / "lic_replay.txt");
  ASSERT_GT(b.poses.size(), 0u);
  ASSERT_EQ(a.poses.size(), b.poses.size());
  for (std::size_t i = 0; i < a.poses.size(); ++i) {
    EXPECT_NEAR(a.poses[i].t, b.poses[i].t, 1e-6);
    EXPECT_LT((a.poses[i].p_IinG - b.poses[i].p_IinG).norm(), 1e-6) << i;
    EXPECT_LT(a.poses[i].q_ItoG.angularDistance(b.poses[i].q_ItoG), 1e-6) << i;
  }
  fs::remove_all(dir);
}

#ifdef LICD_SIM_EXE
// One short lic-sim recording (12 s of the room: IMU, VLP-16, camera) shared by the tests below.
const fs::path& sim_recording() {
  struct Recording {
    fs::path dir = fresh_dir("licd_replay_sim");
    Recording() {
      const std::string cmd = std::string(LICD_SIM_EXE) + " --out " + (dir / "rec").string() +
                              " --world room --duration 12 --seed 2 >" + (dir / "sim.txt").string() + " 2>&1";
      if (std::system(cmd.c_str()) != 0) ADD_FAILURE() << read_file(dir / "sim.txt");
    }
    ~Recording() { fs::remove_all(dir); }
  };
  static const Recording recording;
  static const fs::path rec = recording.dir / "rec";
  return rec;
}

// All three sensors: a short lic-sim recording (IMU, VLP-16, camera) replayed --fast through the
// daemon's threads (camera tracker thread, queues merged in arrival order) gives lic-replay's
// trajectory; the estimator.yaml lic-sim writes is the --config of both.
TEST(LicdReplay, AllSensorsSameTrajectoryAsLicReplay) {
  const fs::path dir = fresh_dir("licd_replay_all_sensors");
  const std::string rec = sim_recording().string();
  const std::string config = rec + "/estimator.yaml";
  ASSERT_EQ(run_licd("--config " + config + " --replay " + rec + " --fast --trajectory-out " +
                         (dir / "licd.txt").string() + " --status-socket " + (dir / "status.sock").string(),
                     dir / "err.txt"),
            0)
      << read_file(dir / "err.txt");
  const std::string err = read_file(dir / "err.txt");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(err, m, std::regex("(\\d+) LiDAR sweeps, (\\d+) camera frames fed; (\\d+) updates "
                                                   "\\((\\d+) LiDAR, (\\d+) camera\\)"))) << err;
  EXPECT_GT(std::stoull(m[1]), 50u);   // 12 s at lic-sim's 420 rpm (7 Hz)
  EXPECT_GT(std::stoull(m[2]), 100u);
  EXPECT_GT(std::stoull(m[4]), 0u);    // both sensors updated the filter
  EXPECT_GT(std::stoull(m[5]), 0u);
  const std::string cmd = std::string(LICD_REPLAY_EXE) + " --config " + config + " --recording " + rec +
                          " --sensors imu,camera,lidar --trajectory-out " + (dir / "lic_replay.txt").string() +
                          " 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const auto a = licd::tools::read_tum(dir / "licd.txt");
  const auto b = licd::tools::read_tum(dir / "lic_replay.txt");
  ASSERT_GT(b.poses.size(), 100u);
  ASSERT_EQ(a.poses.size(), b.poses.size());
  double max_dp = 0, max_dq = 0;
  for (std::size_t i = 0; i < a.poses.size(); ++i) {
    EXPECT_NEAR(a.poses[i].t, b.poses[i].t, 1e-6);
    max_dp = std::max(max_dp, (a.poses[i].p_IinG - b.poses[i].p_IinG).norm());
    max_dq = std::max(max_dq, a.poses[i].q_ItoG.angularDistance(b.poses[i].q_ItoG));
  }
  EXPECT_LT(max_dp, 1e-6);
  EXPECT_LT(max_dq, 1e-6);
  fs::remove_all(dir);
}

// The camera stops for 1.5 s (its frames removed from the recording's data.csv) in a real-time
// replay: the records say degraded from the sensor timeout on, tracking again with the next
// frames, without a restart.
TEST(LicdReplay, SilentCameraDegradesTheStatusUntilItReturns) {
  const fs::path dir = fresh_dir("licd_replay_camera_gap");
  const fs::path rec = dir / "rec";
  fs::copy(sim_recording(), rec, fs::copy_options::recursive);
  const std::int64_t start_ns = licd::recording::read_manifest(rec / "recording.yaml").start_monotonic_ns;
  const std::int64_t gap_from_ns = start_ns + 5'000'000'000, gap_to_ns = gap_from_ns + 1'500'000'000;
  {
    std::istringstream rows(read_file(rec / "cam0" / "data.csv"));
    std::ofstream csv(rec / "cam0" / "data.csv");
    for (std::string row; std::getline(rows, row);) {
      const bool header = row.empty() || row[0] == '#';
      const std::int64_t t = header ? 0 : std::stoll(row.substr(0, row.find(',')));
      if (header || t < gap_from_ns || t >= gap_to_ns) csv << row << "\n";
    }
  }
  PoseReceiver rx;
  const int rc = replay_to(rx, (rec / "estimator.yaml").string(), rec.string(), "--speed 1", dir);
  ASSERT_EQ(rc, 0) << read_file(dir / "err.txt");
  EXPECT_NE(read_file(dir / "err.txt").find("camera: lost"), std::string::npos) << read_file(dir / "err.txt");
  expect_degraded_only_in_gap(outage_status(rx.poses(), gap_from_ns, gap_to_ns, 800'000'000, 500'000'000));
  // The camera bit (status.contribution_window_s, 1 s): on in every tracking record of the
  // second before the gap (updates at 10 Hz), off once the last update before the gap is
  // older than the window (+0.2 s: the update's time is its frame's plus dt_CtoI).
  std::size_t before = 0, before_with = 0, late_in_gap = 0, late_in_gap_with = 0;
  for (const auto& p : rx.poses()) {
    const bool with = (p.sensors & licd::daemon::kSensorCamera) != 0;
    if (p.status == licd::daemon::TrackingStatus::kTracking && p.monotonic_ns >= gap_from_ns - 1'000'000'000 &&
        p.monotonic_ns < gap_from_ns) {
      ++before;
      before_with += with;
    } else if (p.monotonic_ns >= gap_from_ns + 1'200'000'000 && p.monotonic_ns < gap_to_ns) {
      ++late_in_gap;
      late_in_gap_with += with;
    }
  }
  EXPECT_GT(before, 50u);
  EXPECT_EQ(before_with, before);
  EXPECT_GT(late_in_gap, 20u);
  EXPECT_EQ(late_in_gap_with, 0u);
  fs::remove_all(dir);
}
#endif
#endif

TEST(LicdConfig, ErrorsNameTheKey) {
  const fs::path dir = fresh_dir("licd_config_errors");
  {
    std::ofstream(dir / "bad.yaml") << "sensors:\n  imu:\n    baud: fast\noutputs:\n  udp:\n    - {host: 127.0.0.1, port: 70000}\n";
  }
  EXPECT_EQ(run_licd("--config " + (dir / "bad.yaml").string(), dir / "err.txt"), licd::daemon::kExitConfigError);
  const std::string err = read_file(dir / "err.txt");
  EXPECT_NE(err.find("sensors.imu.baud"), std::string::npos) << err;
  EXPECT_NE(err.find("outputs.udp[0].port"), std::string::npos) << err;
  // An estimator-only file (as lic-sim writes) is validated by the estimator, naming its key.
  {
    std::ofstream(dir / "est.yaml") << "imu:\n  gyro_noise_density: -1\n";
  }
  EXPECT_EQ(run_licd("--config " + (dir / "est.yaml").string(), dir / "err2.txt"), licd::daemon::kExitConfigError);
  EXPECT_NE(read_file(dir / "err2.txt").find("gyro_noise_density"), std::string::npos) << read_file(dir / "err2.txt");
  EXPECT_EQ(run_licd("--config " + kSimConfig + " --udp-out nonsense", dir / "err3.txt"), licd::daemon::kExitConfigError);
  EXPECT_NE(read_file(dir / "err3.txt").find("--udp-out"), std::string::npos) << read_file(dir / "err3.txt");
  fs::remove_all(dir);
}

}  // namespace
