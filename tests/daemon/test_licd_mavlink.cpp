// licd as a MAVLink companion, end to end: `licd --replay` of an IMU recording written here,
// its MAVLink link to a test autopilot written with node-mavlink (tests/daemon/js/
// mavlink_autopilot.js: HEARTBEAT, TIMESYNC both ways with a known clock offset, ODOMETRY
// decoded), over UDP and over a socat pty pair at 921600 baud. The script checks the protocol;
// this test checks its verdict and the figures it prints. Skips without node-mavlink or socat.
#include <gtest/gtest.h>

#include <cstdio>
#include <regex>
#include <sstream>

#include "licd_fixture.hpp"

namespace licd::test {
namespace {

const std::string kSimConfig = std::string(LICD_SOURCE_DIR) + "/config/estimator/simulation.yaml";

struct AutopilotRun {
  int rc = -1;
  std::string summary;  // the script's JSON line
  std::string errors;
};

// config: licd's configuration file; empty: the estimator file (the link then comes from the
// command line, --mavlink-out / --mavlink-serial, as the script chooses).
AutopilotRun run_autopilot(const std::string& transport, double seconds, const std::string& extra = "",
                           const std::string& name = "", const std::string& config = "") {
  const fs::path dir = fresh_dir("licd_mavlink_" + transport + name);
  write_imu_recording(dir / "rec", {.rate_hz = 200.0, .duration_s = seconds + 25.0, .shake_from_s = 2.0});
  const std::string cmd = "node " + std::string(LICD_SOURCE_DIR) + "/tests/daemon/js/mavlink_autopilot.js --licd " +
                          LICD_EXE + " --config " + (config.empty() ? kSimConfig : config) + " --replay " + (dir / "rec").string() +
                          " --status " + (dir / "status.sock").string() + " --transport " + transport +
                          " --seconds " + std::to_string(seconds) + " --workdir " + dir.string() + " " + extra +
                          " >" + (dir / "out.txt").string() + " 2>" + (dir / "err.txt").string();
  const int rc = std::system(cmd.c_str());
  AutopilotRun run;
  run.rc = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  run.summary = read_file(dir / "out.txt");
  run.errors = read_file(dir / "err.txt");
  std::fprintf(stderr, "%s", run.summary.c_str());  // the figures, in the test log
  return run;
}

double field(const std::string& json, const std::string& name) {
  std::smatch m;
  if (!std::regex_search(json, m, std::regex("\"" + name + "\":(-?[0-9.eE+-]+)"))) return std::nan("");
  return std::stod(m[1]);
}

bool have(const char* tool) { return std::system((std::string("command -v ") + tool + " >/dev/null").c_str()) == 0; }

TEST(LicdMavlink, CompanionOverUdpAgainstANodeMavlinkAutopilot) {
  if (!have("node")) GTEST_SKIP() << "node not installed";
  const AutopilotRun run = run_autopilot("udp", 12);
  if (run.rc == 77) GTEST_SKIP() << run.summary;
  ASSERT_EQ(run.rc, 0) << run.summary << run.errors;
  EXPECT_LT(std::abs(field(run.summary, "offset_error_at_10s_ms")), 1.0) << run.summary;
  EXPECT_LT(field(run.summary, "answer_ms_p50"), 10.0) << run.summary;
  EXPECT_GE(field(run.summary, "odometry"), 10.0) << run.summary;
}

TEST(LicdMavlink, CompanionOverASerialPtyAt921600Baud) {
  if (!have("node") || !have("socat")) GTEST_SKIP() << "node or socat not installed";
  const AutopilotRun run = run_autopilot("serial", 12, "--chatty 200");
  if (run.rc == 77) GTEST_SKIP() << run.summary;
  ASSERT_EQ(run.rc, 0) << run.summary << run.errors;
  EXPECT_LT(std::abs(field(run.summary, "offset_error_at_10s_ms")), 1.0) << run.summary;
  // ODOMETRY at 50 Hz and the rest of licd's traffic: at most half of a 921600-baud link
  // (10 bits per byte on the wire: 8N1).
  EXPECT_LT(field(run.summary, "link_use_at_921600"), 0.5) << run.summary;
}

std::uint16_t free_loopback_port() {
  std::uint16_t port = 0;
  ::close(bind_loopback_udp(port));
  return port;
}

TEST(LicdMavlink, SignedLinkInteroperatesWithNodeMavlinksSigning) {
  if (!have("node")) GTEST_SKIP() << "node not installed";
  const fs::path dir = fresh_dir("licd_mavlink_signing_config");
  const std::string key_hex = "8f1e2d3c4b5a69788796a5b4c3d2e1f00f1e2d3c4b5a69788796a5b4c3d2e1f0";
  std::ofstream(dir / "mavlink.key") << key_hex << "\n";
  fs::permissions(dir / "mavlink.key", fs::perms::owner_read | fs::perms::owner_write);
  const std::uint16_t port = free_loopback_port();
  std::ofstream config(dir / "licd.yaml");
  config << "outputs:\n  mavlink:\n    - {bind_address: 127.0.0.1, bind_port: " << port
         << ", signing_key_file: " << (dir / "mavlink.key").string() << "}\nestimator:\n";
  std::istringstream estimator(read_file(kSimConfig));
  for (std::string line; std::getline(estimator, line);) config << "  " << line << "\n";
  config.close();
  const AutopilotRun run = run_autopilot("udp", 12, "--licd-udp " + std::to_string(port) + " --signing-key " + key_hex,
                                         "_signed", (dir / "licd.yaml").string());
  if (run.rc == 77) GTEST_SKIP() << run.summary;
  ASSERT_EQ(run.rc, 0) << run.summary << run.errors;
  EXPECT_GE(field(run.summary, "signed_from_licd"), 100.0) << run.summary;
  EXPECT_EQ(field(run.summary, "rx_bad_signatures"), 0.0) << run.summary;
  EXPECT_EQ(field(run.summary, "rx_replayed"), 0.0) << run.summary;
  EXPECT_LT(std::abs(field(run.summary, "offset_error_at_10s_ms")), 1.0) << run.summary;
}

}  // namespace
}  // namespace licd::test
