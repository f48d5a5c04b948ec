// licd as a MAVLink companion, end to end: `licd --replay` of an IMU recording written here,
// its MAVLink link to a test autopilot written with node-mavlink (tests/daemon/js/
// mavlink_autopilot.js: HEARTBEAT, TIMESYNC both ways with a known clock offset, ODOMETRY
// decoded), over UDP and over a socat pty pair at 921600 baud. The script checks the protocol;
// this test checks its verdict and the figures it prints. Skips without node-mavlink or socat.
#include <gtest/gtest.h>

#include <cstdio>
#include <regex>

#include "licd_fixture.hpp"

namespace licd::test {
namespace {

const std::string kSimConfig = std::string(LICD_SOURCE_DIR) + "/config/estimator/simulation.yaml";

struct AutopilotRun {
  int rc = -1;
  std::string summary;  // the script's JSON line
  std::string errors;
};

AutopilotRun run_autopilot(const std::string& transport, double seconds, const std::string& extra = "") {
  const fs::path dir = fresh_dir("licd_mavlink_" + transport);
  write_imu_recording(dir / "rec", {.rate_hz = 200.0, .duration_s = seconds + 6.0, .shake_from_s = 2.0});
  const std::string cmd = "node " + std::string(LICD_SOURCE_DIR) + "/tests/daemon/js/mavlink_autopilot.js --licd " +
                          LICD_EXE + " --config " + kSimConfig + " --replay " + (dir / "rec").string() +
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

}  // namespace
}  // namespace licd::test
