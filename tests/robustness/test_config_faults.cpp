// Robustness: broken configurations (issue 15, "Configuration and recordings"). Each case is
// refused with an error naming the file or the key; none is accepted silently.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <string>

#include "licd/core/config/map_reader.hpp"
#include "licd/core/estimator/config.hpp"
#include "licd/daemon/daemon_config.hpp"
#include "scratch_dir.hpp"

namespace {

using licd::config::ConfigError;
using licd::daemon::load_daemon_config;
using licd::daemon::parse_daemon_config;

// The error text of loading `file`, or "" when it loads.
std::string load_error(const std::string& file) {
  try {
    load_daemon_config(file);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return {};
}

std::string parse_error(const std::string& yaml) {
  try {
    parse_daemon_config(YAML::Load(yaml));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return {};
}

TEST(ConfigFaults, OversizedFileIsRefusedUnparsedAndQuickly) {
  licd::test::ScratchDir dir("cfg_size");
  const std::string file = (dir.path() / "huge.yaml").string();
  {
    std::ofstream out(file);
    out << "sensors:\n  imu:\n    device: /dev/ttyUSB0\n# ";
    out << std::string(40U << 20U, 'x') << "\n";  // 40 MB: the probe's 33 MB took > 45 s, 7 GB
  }
  const auto start = std::chrono::steady_clock::now();
  const std::string error = load_error(file);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_NE(error.find(file), std::string::npos) << error;
  EXPECT_NE(error.find("larger than 256 KiB"), std::string::npos) << error;
  EXPECT_LT(seconds, 30.0);  // not a timing goal: refused unparsed instead of minutes of parsing
}

TEST(ConfigFaults, DeeplyNestedTextIsRefusedBeforeParsing) {
  const auto problem = licd::config::yaml_text_problem(std::string(5000, '[') + std::string(5000, ']'),
                                                       licd::config::kMaxConfigBytes);
  ASSERT_TRUE(problem);
  EXPECT_NE(problem->find("nested too deeply"), std::string::npos);
  // The estimator's own reader (lic-replay, lic-sim's estimator.yaml) has the same limits.
  const auto r = licd::estimator::parse_estimator_config(std::string(300U << 10U, ' ') + "a: 1\n");
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("larger than 256 KiB"), std::string::npos) << r.error;
}

TEST(ConfigFaults, DirectoryAsConfigNamesThePath) {
  licd::test::ScratchDir dir("cfg_dir");
  const std::string error = load_error(dir.path().string());
  EXPECT_NE(error.find(dir.path().string() + ": is a directory"), std::string::npos) << error;
  const std::string missing = load_error((dir.path() / "nope.yaml").string());
  EXPECT_NE(missing.find((dir.path() / "nope.yaml").string()), std::string::npos) << missing;
}

TEST(ConfigFaults, DuplicateKeysAreErrorsNamingTheKeyAndLines) {
  const std::string error = parse_error("sensors:\n  lidar:\n    data_port: 2368\n    data_port: 2369\n");
  EXPECT_NE(error.find("sensors.lidar.data_port: duplicate key (lines 3 and 4)"), std::string::npos) << error;
  const std::string top = parse_error("status: {socket: /tmp/a.sock}\nstatus: {socket: /tmp/b.sock}\n");
  EXPECT_NE(top.find("status: duplicate key"), std::string::npos) << top;
  // Inside the estimator's section (read by the estimator's own schema through the same reader).
  const auto r = licd::estimator::parse_estimator_config("camera:\n  enabled: true\n  enabled: false\n");
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("camera.enabled: duplicate key"), std::string::npos) << r.error;
}

TEST(ConfigFaults, EqualLidarPortsAreAnErrorNamingTheKey) {
  const std::string error = parse_error("sensors:\n  lidar: {data_port: 2368, position_port: 2368}\n");
  EXPECT_NE(error.find("sensors.lidar.position_port: equal to data_port (2368)"), std::string::npos) << error;
  EXPECT_EQ(parse_error("sensors:\n  lidar: {data_port: 2368, position_port: 8308}\n"), "");
}

// Classes that already passed the probe; kept so that none comes back.
TEST(ConfigFaults, InvalidValuesNameTheirKeys) {
  EXPECT_NE(parse_error("outputs:\n  udp:\n    - {host: 127.0.0.1, port: abc}\n").find("outputs.udp[0].port: expected integer"),
            std::string::npos);
  EXPECT_NE(parse_error("sensors:\n  imu: {baud: -5}\n").find("sensors.imu.baud"), std::string::npos);
  EXPECT_NE(parse_error("sensorz: {}\n").find("sensorz: unknown key"), std::string::npos);
  EXPECT_NE(parse_error("- a\n- b\n").find("expected a mapping"), std::string::npos);
  EXPECT_NE(parse_error("sensors:\n  lidar: {bind_address: 999.1.1.1}\n").find("sensors.lidar.bind_address"),
            std::string::npos);
}

TEST(ConfigFaults, SyntaxErrorNamesFileAndLine) {
  licd::test::ScratchDir dir("cfg_syntax");
  const std::string file = (dir.path() / "bad.yaml").string();
  std::ofstream(file) << "sensors:\n  imu: [1, 2\n";
  const std::string error = load_error(file);
  EXPECT_NE(error.find(file + ": YAML syntax error"), std::string::npos) << error;
}

}  // namespace
