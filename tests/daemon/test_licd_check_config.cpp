// `licd check-config FILE`, the exit status of a configuration error and `licd --version`:
// the licd executable, run as an operator (or the package's postinst) runs it.
#include <gtest/gtest.h>

#include <string>

#include "licd/daemon/exit_status.hpp"
#include "licd_fixture.hpp"

namespace {

using namespace licd::test;
using licd::daemon::kExitConfigError;
using licd::daemon::kExitOk;
using licd::daemon::kExitUsage;

const std::string kShippedConfig = std::string(LICD_SOURCE_DIR) + "/config/licd.yaml";

int check_config(const fs::path& file, const fs::path& dir) {
  return run_licd("check-config " + file.string() + " >" + (dir / "out.txt").string(), dir / "err.txt");
}

TEST(LicdCheckConfig, AcceptsTheShippedConfiguration) {
  const fs::path dir = fresh_dir("licd_check_config_ok");
  EXPECT_EQ(check_config(kShippedConfig, dir), kExitOk) << read_file(dir / "err.txt");
  EXPECT_NE(read_file(dir / "out.txt").find("configuration OK"), std::string::npos);
  EXPECT_EQ(read_file(dir / "err.txt"), "");
  fs::remove_all(dir);
}

TEST(LicdCheckConfig, ListsEveryErrorWithTheFileAndExitsWithTheConfigStatus) {
  const fs::path dir = fresh_dir("licd_check_config_bad");
  const fs::path bad = dir / "bad.yaml";
  std::ofstream(bad) << "sensors:\n  imu:\n    baud: fast\noutputs:\n  udp:\n    - {host: 127.0.0.1, port: 70000}\n";
  EXPECT_EQ(check_config(bad, dir), kExitConfigError);
  const std::string err = read_file(dir / "err.txt");
  EXPECT_NE(err.find(bad.string() + ": sensors.imu.baud"), std::string::npos) << err;
  EXPECT_NE(err.find(bad.string() + ": outputs.udp[0].port"), std::string::npos) << err;
  EXPECT_EQ(read_file(dir / "out.txt"), "");
  fs::remove_all(dir);
}

TEST(LicdCheckConfig, ChecksTheCameraCalibrationTheFileNames) {
  const fs::path dir = fresh_dir("licd_check_config_camera");
  const fs::path no_calibration = dir / "no_calibration.yaml";
  std::ofstream(no_calibration) << "sensors:\n  camera:\n    enabled: true\n";
  EXPECT_EQ(check_config(no_calibration, dir), kExitConfigError);
  EXPECT_NE(read_file(dir / "err.txt").find("sensors.camera.calibration"), std::string::npos) << read_file(dir / "err.txt");
  const fs::path missing_file = dir / "missing_camchain.yaml";
  std::ofstream(missing_file) << "sensors:\n  camera:\n    enabled: true\n    calibration: " << (dir / "absent.yaml").string()
                              << "\n";
  EXPECT_EQ(check_config(missing_file, dir), kExitConfigError);
  EXPECT_NE(read_file(dir / "err.txt").find("sensors.camera.calibration"), std::string::npos) << read_file(dir / "err.txt");
  fs::remove_all(dir);
}

TEST(LicdCheckConfig, UnreadableFileIsAConfigurationError) {
  const fs::path dir = fresh_dir("licd_check_config_absent");
  EXPECT_EQ(check_config(dir / "absent.yaml", dir), kExitConfigError);
  EXPECT_NE(read_file(dir / "err.txt").find("absent.yaml"), std::string::npos) << read_file(dir / "err.txt");
  fs::remove_all(dir);
}

TEST(LicdExitStatus, BadCommandLineIsAUsageError) {
  const fs::path dir = fresh_dir("licd_usage");
  EXPECT_EQ(run_licd("--no-such-option", dir / "err.txt"), kExitUsage);
  EXPECT_EQ(run_licd("check-config", dir / "err2.txt"), kExitUsage);  // FILE is required
  EXPECT_EQ(run_licd("", dir / "err3.txt"), kExitUsage);               // --config is required
  fs::remove_all(dir);
}

TEST(LicdVersion, PrintsProjectVersionCommitAndBuildType) {
  const fs::path dir = fresh_dir("licd_version");
  ASSERT_EQ(run_licd("--version >" + (dir / "out.txt").string(), dir / "err.txt"), kExitOk);
  const std::string out = read_file(dir / "out.txt");
  EXPECT_EQ(out.rfind(std::string("licd ") + LICD_PROJECT_VERSION + "\n", 0), 0u) << out;
  EXPECT_NE(out.find("git commit "), std::string::npos) << out;
  EXPECT_NE(out.find(std::string("build type ") + LICD_BUILD_TYPE), std::string::npos) << out;
  fs::remove_all(dir);
}

}  // namespace
