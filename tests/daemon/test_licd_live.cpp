// licd live, with no hardware: VLP-16 packets sent as real UDP datagrams into licd's socket
// (recorded by --record byte for byte; the stream stops: flagged lost within the 0.5 s timeout, then alive again without a
// restart), and Xbus bytes written into one end of a pty pair (socat) with licd reading the
// other as its Xsens serial device (IMU-rate poses reach a UDP subscriber). SIGTERM stops
// licd cleanly (exit 0).
#include <sys/un.h>

#include <gtest/gtest.h>

#include <iostream>
#include <optional>
#include <regex>

#include "licd/drivers/recording/recording_reader.hpp"
#include "licd/drivers/xsens/stream_decoder.hpp"
#include "licd_fixture.hpp"
#include "live_fixture.hpp"
#include "vlp16_test_util.hpp"

namespace {

using namespace licd::test;

TEST(LicdLive, Vlp16UdpStreamIsReceivedFlaggedLostWithinTimeoutAndRecovers) {
  const fs::path dir = fresh_dir("licd_live_vlp16");
  const std::uint16_t data_port = free_udp_port(), position_port = free_udp_port();
  std::ofstream(dir / "licd.yaml") << "sensors:\n  imu: {enabled: false}\n  lidar: {bind_address: 127.0.0.1, data_port: "
                                   << data_port << ", position_port: " << position_port
                                   << ", source_address: 127.0.0.1}\nstatus: {socket: " << (dir / "status.sock").string()
                                   << ", sensor_timeout_s: 0.5}\n";
  Child licd({LICD_EXE, "--config", (dir / "licd.yaml").string(), "--record", (dir / "rec").string()},
             dir / "err.txt");
  ASSERT_TRUE(licd.ok());
  ASSERT_TRUE(wait_for_status(dir / "status.sock", std::chrono::seconds(5))) << read_file(dir / "err.txt");

  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(data_port);
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const auto packets = licd::vlp16::test::spin(754, 10.0);  // 1 s of a 10 Hz sensor
  auto send_for = [&](int from, int n) {
    for (int k = from; k < from + n; ++k) {
      const auto bytes = licd::vlp16::test::encode(packets[static_cast<std::size_t>(k)]);
      ::sendto(fd, bytes.data(), bytes.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
      std::this_thread::sleep_for(std::chrono::microseconds(1326));
    }
  };
  send_for(0, 500);  // ~0.66 s: several sweeps
  auto json = status_json(dir / "status.sock");
  ASSERT_TRUE(json);
  EXPECT_EQ(status_value(*json, "health.lidar", "state"), "alive") << *json;
  EXPECT_GE(std::stod(status_value(*json, "lidar", "data_packets").value_or("0")), 450.0) << *json;
  EXPECT_GE(std::stod(status_value(*json, "queues.lidar", "pushed").value_or("0")), 4.0) << *json;

  // Silence: lost once the timeout has passed, never before it.
  const auto silent_from = std::chrono::steady_clock::now();
  std::optional<double> lost_after_ms;
  while (std::chrono::steady_clock::now() - silent_from < std::chrono::milliseconds(900)) {
    json = status_json(dir / "status.sock");
    const double elapsed = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - silent_from).count();
    if (json && status_value(*json, "health.lidar", "state") == "lost") {
      lost_after_ms = elapsed;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(lost_after_ms) << "not flagged lost after 0.9 s of silence";
  EXPECT_GE(*lost_after_ms, 450.0);
  EXPECT_LE(*lost_after_ms, 650.0);

  send_for(500, 200);  // it comes back: picked up without a restart
  json = status_json(dir / "status.sock");
  ASSERT_TRUE(json);
  EXPECT_EQ(status_value(*json, "health.lidar", "state"), "alive") << *json;
  EXPECT_EQ(status_value(*json, "health.lidar", "outages"), "1") << *json;
  ::close(fd);
  EXPECT_EQ(licd.terminate(), 0) << read_file(dir / "err.txt");
  EXPECT_NE(read_file(dir / "err.txt").find("lidar: lost"), std::string::npos) << read_file(dir / "err.txt");
  // --record kept every datagram, byte for byte, on the port it came to.
  licd::recording::RecordingReader reader(dir / "rec");
  std::size_t n = 0;
  while (auto ev = reader.next()) {
    ASSERT_EQ(ev->kind, licd::recording::Event::LidarUdp);
    EXPECT_EQ(ev->dst_port, data_port);
    const auto expected = licd::vlp16::test::encode(packets[n]);
    EXPECT_TRUE(std::equal(ev->bytes.begin(), ev->bytes.end(), expected.begin(), expected.end())) << n;
    ++n;
  }
  EXPECT_EQ(n, 700u);
  fs::remove_all(dir);
}

// sd_notify: READY=1 once the drivers run, WATCHDOG=1 pings while the estimator loop beats,
// STOPPING=1 on SIGTERM; received on a NOTIFY_SOCKET of the test's own.
TEST(LicdLive, NotifiesSystemdReadyWatchdogAndStopping) {
  const fs::path dir = fresh_dir("licd_live_notify");
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  const std::string path = (dir / "notify.sock").string();
  ASSERT_LT(path.size(), sizeof addr.sun_path);
  std::copy(path.begin(), path.end(), addr.sun_path);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  timeval tv{0, 100'000};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  std::ofstream(dir / "licd.yaml") << "sensors:\n  imu: {enabled: false}\n  lidar: {bind_address: 127.0.0.1, data_port: "
                                   << free_udp_port() << ", position_port: " << free_udp_port()
                                   << "}\nstatus: {socket: " << (dir / "status.sock").string() << "}\n";
  Child licd({LICD_EXE, "--config", (dir / "licd.yaml").string()}, dir / "err.txt",
             {"NOTIFY_SOCKET=" + path, "WATCHDOG_USEC=200000"});
  ASSERT_TRUE(licd.ok());
  std::string messages;
  int watchdogs = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (watchdogs < 3 && std::chrono::steady_clock::now() < until) {
    char buf[512];
    const auto n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) continue;
    const std::string msg(buf, static_cast<std::size_t>(n));
    messages += msg + "|";
    if (msg.find("WATCHDOG=1") != std::string::npos) ++watchdogs;
  }
  EXPECT_NE(messages.find("READY=1"), std::string::npos) << messages;
  EXPECT_LT(messages.find("READY=1"), messages.find("WATCHDOG=1")) << messages;
  EXPECT_EQ(watchdogs, 3) << messages;
  EXPECT_EQ(licd.terminate(), 0) << read_file(dir / "err.txt");
  std::string rest;
  for (char buf[512]; ;) {
    const auto n = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
    if (n <= 0) break;
    rest.append(buf, static_cast<std::size_t>(n));
  }
  EXPECT_NE(rest.find("STOPPING=1"), std::string::npos) << rest;
  ::close(fd);
  fs::remove_all(dir);
}

TEST(LicdLive, XsensBytesThroughAPtyPairBecomePoses) {
  if (std::system("command -v socat >/dev/null 2>&1") != 0) GTEST_SKIP() << "socat not installed";
  const fs::path dir = fresh_dir("licd_live_pty");
  const fs::path sensor_end = dir / "mti", licd_end = dir / "ttyLICD";
  Child socat({"socat", "pty,raw,echo=0,link=" + sensor_end.string(), "pty,raw,echo=0,link=" + licd_end.string()});
  ASSERT_TRUE(socat.ok());
  for (int i = 0; i < 200 && !(fs::exists(sensor_end) && fs::exists(licd_end)); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(fs::exists(licd_end)) << "socat did not create the pty pair";

  PoseReceiver rx;
  const std::string estimator = read_file(std::string(LICD_SOURCE_DIR) + "/config/estimator/simulation.yaml");
  std::ofstream(dir / "licd.yaml") << "sensors:\n  imu: {device: " << licd_end.string()
                                   << ", baud: 921600, rate_hz: 200}\n  lidar: {enabled: false}\nstatus: {socket: "
                                   << (dir / "status.sock").string() << "}\nestimator:\n" << indented(estimator) << "\n";
  Child licd({LICD_EXE, "--config", (dir / "licd.yaml").string(), "--udp-out", "127.0.0.1:" + std::to_string(rx.port()),
              "--record", (dir / "rec").string()},
             dir / "err.txt");
  ASSERT_TRUE(licd.ok());
  ASSERT_TRUE(wait_for_status(dir / "status.sock", std::chrono::seconds(5))) << read_file(dir / "err.txt");

  // 4 s at 200 Hz: still, then shaken from 2 s on (so the estimator initializes).
  std::ofstream tty(sensor_end, std::ios::binary);
  ASSERT_TRUE(tty.good());
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < 800; ++k) {
    const double t = k / 200.0;
    licd::xsens::MtData2Packet p;
    p.packet_counter = static_cast<std::uint16_t>(k);
    p.sample_time_fine = static_cast<std::uint32_t>(k * 50);
    const double shake = t > 2.0 ? 1.5 * std::sin(12.0 * t) : 0.0;
    p.acceleration = std::array<double, 3>{shake, 0.001 * (k % 3), 9.81};
    p.rate_of_turn = std::array<double, 3>{0.002, 0.0, 0.3 * shake};
    const auto bytes = licd::xsens::encode_mtdata2_frame(p);
    tty.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    tty.flush();
    std::this_thread::sleep_until(t0 + std::chrono::microseconds(5000 * (k + 1)));
  }
  // The last frames may still be in the pty or the queue on a loaded machine: poll, don't sleep.
  auto json = status_json(dir / "status.sock");
  for (int i = 0; i < 100 && json && status_value(*json, "imu", "samples") != "800"; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    json = status_json(dir / "status.sock");
  }
  ASSERT_TRUE(json);
  EXPECT_EQ(status_value(*json, "imu", "samples"), "800") << *json;
  EXPECT_EQ(status_value(*json, "estimator", "state"), "tracking") << *json;
  // Every live sample's arrival-to-pose latency was measured (the figure itself is a benchmark's).
  EXPECT_GT(std::stod(status_value(*json, "latency.imu_to_pose", "samples").value_or("0")), 250.0) << *json;
  std::cout << "imu arrival -> pose published: p50 " << status_value(*json, "latency.imu_to_pose", "p50_us").value_or("?")
            << " us, p99 " << status_value(*json, "latency.imu_to_pose", "p99_us").value_or("?") << " us\n";
  // `licd status` is the same JSON from the command line.
  EXPECT_EQ(run_licd("status --socket " + (dir / "status.sock").string() + " >" + (dir / "status.json").string(),
                     dir / "status_err.txt"),
            0);
  EXPECT_EQ(status_value(read_file(dir / "status.json"), "estimator", "state"), "tracking");
  EXPECT_EQ(licd.terminate(), 0) << read_file(dir / "err.txt");
  rx.finish();
  // Sample (on the host clock, as translated) to datagram received: the whole path through pty,
  // driver, queue, estimator, output thread and loopback UDP.
  std::vector<double> delay_us;
  for (std::size_t i = 0; i < rx.poses().size(); ++i) {
    delay_us.push_back(static_cast<double>(rx.arrivals_ns()[i] - rx.poses()[i].monotonic_ns) / 1e3);
  }
  if (!delay_us.empty()) {
    std::sort(delay_us.begin(), delay_us.end());
    std::cout << "imu sample -> datagram received: p50 " << delay_us[delay_us.size() / 2] << " us, p99 "
              << delay_us[delay_us.size() * 99 / 100] << " us\n";
  }
  // Poses from the initialization (~2 s) on, at the IMU rate.
  EXPECT_GT(rx.stats().valid, 200u) << read_file(dir / "err.txt");  // ~400; some coalesce under load
  EXPECT_EQ(rx.stats().invalid, 0u);
  // --record kept the serial stream: it decodes into the 800 samples written.
  licd::recording::RecordingReader reader(dir / "rec");
  licd::xsens::XsensStreamDecoder decoder;
  std::size_t samples = 0;
  while (auto ev = reader.next()) {
    ASSERT_EQ(ev->kind, licd::recording::Event::ImuSerial);
    decoder.push(ev->bytes, ev->arrival_ns, [&](const licd::xsens::MtData2Packet&, const std::optional<licd::ImuSample>& smp) {
      samples += smp ? 1 : 0;
    });
  }
  EXPECT_EQ(samples, 800u);
  fs::remove_all(dir);
}

}  // namespace
