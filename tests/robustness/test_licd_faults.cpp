// Robustness of the licd process (issue 15): damaged replays, a directory as configuration, a
// second instance, SIGHUP and SIGKILL while recording, a full disk, READY with the IMU missing.
// Live cases use loopback only; the full disk is a tmpfs in a user+mount namespace (skipped
// where unprivileged namespaces are not allowed).
#include <gtest/gtest.h>
#include <sys/un.h>

#include <cstdlib>
#include <optional>

#include "licd/drivers/recording/manifest.hpp"
#include "licd/drivers/recording/recording_reader.hpp"
#include "live_fixture.hpp"
#include "vlp16_test_util.hpp"

namespace {

using namespace licd::test;

const std::string kSimConfig = std::string(LICD_SOURCE_DIR) + "/config/estimator/simulation.yaml";

int replay(const fs::path& dir, const fs::path& rec) {
  return run_licd("--config " + kSimConfig + " --replay " + rec.string() + " --fast --status-socket " +
                      (dir / "status.sock").string(),
                  dir / "err.txt");
}

std::string contains_msg(const std::string& text) { return "stderr:\n" + text; }

TEST(LicdFaults, ReplayWithoutTheImuFileNamesItAndFails) {
  const fs::path dir = fresh_dir("robust_no_imu");
  write_imu_recording(dir / "rec", {});
  fs::remove(dir / "rec" / "imu.pcap");
  EXPECT_EQ(replay(dir, dir / "rec"), 1);
  const std::string err = read_file(dir / "err.txt");
  EXPECT_NE(err.find("imu.pcap"), std::string::npos) << contains_msg(err);
  EXPECT_NE(err.find("nothing usable replayed"), std::string::npos) << contains_msg(err);
  fs::remove_all(dir);
}

#ifdef LICD_REPLAY_EXE
TEST(LicdFaults, LicReplayReportsTheDamageAndFailsWithoutImu) {
  const fs::path dir = fresh_dir("robust_lic_replay");
  write_imu_recording(dir / "rec", {});
  const fs::path imu = dir / "rec" / "imu.pcap";
  fs::resize_file(imu, fs::file_size(imu) - 17);
  auto run = [&] {
    const std::string cmd = std::string(LICD_REPLAY_EXE) + " --config " + kSimConfig + " --recording " +
                            (dir / "rec").string() + " --sensors imu --trajectory-out " + (dir / "est.txt").string() + " 2>" +
                            (dir / "err.txt").string();
    const int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  };
  EXPECT_NE(run(), 1) << contains_msg(read_file(dir / "err.txt"));  // damaged but usable
  std::string err = read_file(dir / "err.txt");
  EXPECT_NE(err.find("lic-replay: warning: imu.pcap: truncated dump file"), std::string::npos) << contains_msg(err);
  fs::remove(imu);
  EXPECT_EQ(run(), 1);
  err = read_file(dir / "err.txt");
  EXPECT_NE(err.find("nothing usable replayed"), std::string::npos) << contains_msg(err);
  fs::remove_all(dir);
}
#endif

TEST(LicdFaults, ReplayOfSwappedFilesNamesTheLinkTypeAndFails) {
  const fs::path dir = fresh_dir("robust_swapped");
  write_imu_recording(dir / "rec", {});
  {
    licd::recording::UdpPcapWriter lidar(dir / "rec" / "imu.pcap");  // a LiDAR capture as imu.pcap
    lidar.write(2'000'000'000, {{10, 0, 0, 1}, 2368}, {{10, 0, 0, 2}, 2368}, std::vector<std::uint8_t>(1206, 1));
  }
  EXPECT_EQ(replay(dir, dir / "rec"), 1);
  const std::string err = read_file(dir / "err.txt");
  EXPECT_NE(err.find("unexpected pcap link type 1"), std::string::npos) << contains_msg(err);
  fs::remove_all(dir);
}

TEST(LicdFaults, ReplayOfATruncatedOrGarbledTailReportsWhereAndSucceeds) {
  const fs::path dir = fresh_dir("robust_truncated");
  write_imu_recording(dir / "rec", {});
  const fs::path imu = dir / "rec" / "imu.pcap";
  fs::resize_file(imu, fs::file_size(imu) - 17);  // the last record cut short, as by SIGKILL
  EXPECT_EQ(replay(dir, dir / "rec"), 0);
  std::string err = read_file(dir / "err.txt");
  EXPECT_NE(err.find("imu.pcap: truncated dump file"), std::string::npos) << contains_msg(err);
  EXPECT_NE(err.find("bytes skipped"), std::string::npos) << contains_msg(err);
  // A record header claiming 4 GB (garbled) after the cut.
  std::ofstream(imu, std::ios::binary | std::ios::app) << std::string(8, '\0') << std::string(4, '\xF0') << std::string(4, '\xF0')
                                                       << std::string(100, 'x');
  EXPECT_EQ(replay(dir, dir / "rec"), 0);
  err = read_file(dir / "err.txt");
  EXPECT_NE(err.find("imu.pcap:"), std::string::npos) << contains_msg(err);
  EXPECT_NE(err.find("after record"), std::string::npos) << contains_msg(err);
  fs::remove_all(dir);
}

TEST(LicdFaults, DirectoryAsConfigNamesThePath) {
  const fs::path dir = fresh_dir("robust_config_dir");
  EXPECT_EQ(run_licd("--config " + dir.string(), dir / "err.txt"), 78);  // kExitConfigError (EX_CONFIG)
  const std::string err = read_file(dir / "err.txt");
  EXPECT_NE(err.find(dir.string() + ": is a directory"), std::string::npos) << contains_msg(err);
  fs::remove_all(dir);
}

std::string lidar_config(const fs::path& dir, std::uint16_t data_port, std::uint16_t position_port,
                         const std::string& socket) {
  const fs::path file = dir / ("licd-" + socket + ".yaml");
  std::ofstream(file) << "sensors:\n  imu: {enabled: false}\n  lidar: {bind_address: 127.0.0.1, data_port: " << data_port
                      << ", position_port: " << position_port << "}\nstatus: {socket: " << (dir / socket).string()
                      << "}\n";
  return file.string();
}

// The pid licd wrote into its status socket's lock file.
std::string licd_pid(const fs::path& socket) {
  std::string pid = read_file(socket.string() + ".lock");
  while (!pid.empty() && pid.back() == '\n') pid.pop_back();
  return pid;
}

// A loopback sender of VLP-16 data packets.
class PacketSender {
 public:
  explicit PacketSender(std::uint16_t port) : fd_(::socket(AF_INET, SOCK_DGRAM, 0)), packets_(licd::vlp16::test::spin(3000, 10.0)) {
    to_.sin_family = AF_INET;
    to_.sin_port = htons(port);
    to_.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  }
  ~PacketSender() { ::close(fd_); }
  void send(int n) {
    for (int k = 0; k < n; ++k, ++next_) {
      const auto bytes = licd::vlp16::test::encode(packets_[next_ % packets_.size()]);
      ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to_), sizeof to_);
      std::this_thread::sleep_for(std::chrono::microseconds(1326));
    }
  }

 private:
  int fd_;
  sockaddr_in to_{};
  std::vector<licd::vlp16::RawDataPacket> packets_;
  std::size_t next_ = 0;
};

double status_number(const fs::path& socket, const std::string& group, const std::string& name) {
  const auto json = status_json(socket);
  if (!json) return -1;
  return std::stod(status_value(*json, group, name).value_or("-1"));
}

TEST(LicdFaults, SecondInstanceIsRefusedNamingTheHolderAndKeepsTheFirstsSocket) {
  const fs::path dir = fresh_dir("robust_second");
  ::setenv("LICD_RUNTIME_DIR", dir.c_str(), 1);
  const std::uint16_t data = free_udp_port(), position = free_udp_port();
  Child first({LICD_EXE, "--config", lidar_config(dir, data, position, "a.sock")}, dir / "first.txt");
  ASSERT_TRUE(wait_for_status(dir / "a.sock", std::chrono::seconds(10))) << read_file(dir / "first.txt");
  const std::string pid = licd_pid(dir / "a.sock");
  ASSERT_FALSE(pid.empty());
  // The same configuration: the status socket is taken.
  EXPECT_EQ(run_licd("--config " + lidar_config(dir, data, position, "a.sock"), dir / "second.txt"), 1);
  std::string err = read_file(dir / "second.txt");
  EXPECT_NE(err.find("the status socket " + (dir / "a.sock").string() + " is in use by licd pid " + pid),
            std::string::npos) << contains_msg(err);
  // Another socket, the same LiDAR port.
  EXPECT_EQ(run_licd("--config " + lidar_config(dir, data, free_udp_port(), "b.sock"), dir / "third.txt"), 1);
  err = read_file(dir / "third.txt");
  EXPECT_NE(err.find("the LiDAR UDP port " + std::to_string(data) + " is in use by licd pid " + pid), std::string::npos)
      << contains_msg(err);
  EXPECT_TRUE(status_json(dir / "a.sock")) << "the first instance's status socket is gone";
  EXPECT_EQ(first.terminate(), 0) << read_file(dir / "first.txt");
  ::unsetenv("LICD_RUNTIME_DIR");
  fs::remove_all(dir);
}

TEST(LicdFaults, SighupIsLoggedCheckpointsTheRecordingAndLosesNothing) {
  const fs::path dir = fresh_dir("robust_sighup");
  ::setenv("LICD_RUNTIME_DIR", dir.c_str(), 1);
  const std::uint16_t data = free_udp_port();
  Child licd({LICD_EXE, "--config", lidar_config(dir, data, free_udp_port(), "s.sock"), "--record", (dir / "rec").string()},
             dir / "err.txt");
  ASSERT_TRUE(wait_for_status(dir / "s.sock", std::chrono::seconds(10))) << read_file(dir / "err.txt");
  PacketSender sender(data);
  sender.send(300);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const double received = status_number(dir / "s.sock", "lidar", "datagrams");
  ASSERT_GT(received, 0);
  ASSERT_EQ(::kill(std::stoi(licd_pid(dir / "s.sock")), SIGHUP), 0);
  std::optional<licd::recording::Manifest> m;
  for (int i = 0; i < 100; ++i) {  // the checkpoint: the manifest rewritten with the counters
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    m = licd::recording::read_manifest(dir / "rec");
    if (m->recorded.count("lidar_datagrams") && m->recorded.at("lidar_datagrams") == static_cast<std::uint64_t>(received)) break;
  }
  EXPECT_EQ(m->recorded.at("lidar_datagrams"), static_cast<std::uint64_t>(received));
  EXPECT_FALSE(m->closed.value_or(true));
  EXPECT_TRUE(status_json(dir / "s.sock")) << "licd did not survive SIGHUP";
  sender.send(100);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const double total = status_number(dir / "s.sock", "lidar", "datagrams");
  EXPECT_EQ(licd.terminate(), 0) << read_file(dir / "err.txt");
  const std::string err = read_file(dir / "err.txt");
  EXPECT_NE(err.find("SIGHUP: the recording is flushed"), std::string::npos) << contains_msg(err);
  EXPECT_NE(err.find("not reloaded"), std::string::npos) << contains_msg(err);
  licd::recording::RecordingReader reader(dir / "rec");
  std::size_t n = 0;
  while (reader.next()) ++n;
  EXPECT_EQ(static_cast<double>(n), total);
  EXPECT_TRUE(reader.manifest().closed.value_or(false));
  ::unsetenv("LICD_RUNTIME_DIR");
  fs::remove_all(dir);
}

TEST(LicdFaults, SigkillDuringRecordLeavesAManifestThatSaysWhatTheFilesHold) {
  const fs::path dir = fresh_dir("robust_sigkill");
  ::setenv("LICD_RUNTIME_DIR", dir.c_str(), 1);
  const std::uint16_t data = free_udp_port();
  Child licd({LICD_EXE, "--config", lidar_config(dir, data, free_udp_port(), "k.sock"), "--record", (dir / "rec").string()},
             dir / "err.txt");
  ASSERT_TRUE(wait_for_status(dir / "k.sock", std::chrono::seconds(10))) << read_file(dir / "err.txt");
  PacketSender sender(data);
  sender.send(400);
  std::this_thread::sleep_for(std::chrono::milliseconds(2600));  // > the 2 s manifest rewrite
  const double received = status_number(dir / "k.sock", "lidar", "datagrams");
  ASSERT_EQ(::kill(std::stoi(licd_pid(dir / "k.sock")), SIGKILL), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  licd::recording::RecordingReader reader(dir / "rec");
  std::size_t n = 0;
  while (reader.next()) ++n;
  EXPECT_FALSE(reader.manifest().closed.value_or(true));
  EXPECT_EQ(static_cast<double>(reader.manifest().recorded.at("lidar_datagrams")), received);
  EXPECT_EQ(static_cast<double>(n), received);  // idle longer than the flush interval: nothing lost
  const auto damage = licd::recording::damage_summary(reader.stats());
  ASSERT_FALSE(damage.empty());
  EXPECT_NE(damage.front().find("not closed"), std::string::npos) << damage.front();
  ::unsetenv("LICD_RUNTIME_DIR");
  fs::remove_all(dir);
}

// licd inside the namespace is not the Child (the shell is): killed by its lock file's pid if a
// failed assertion leaves it running.
struct KillLicdOnExit {
  fs::path socket;
  ~KillLicdOnExit() {
    const std::string pid = fs::exists(socket.string() + ".lock") ? licd_pid(socket) : "";
    if (!pid.empty()) ::kill(std::stoi(pid), SIGKILL);
  }
};

TEST(LicdFaults, FullDiskStopsRecordingAtOnceWithATruthfulManifestAndLicdGoesOn) {
  if (std::system("unshare -rm true >/dev/null 2>&1") != 0) GTEST_SKIP() << "no unprivileged user+mount namespace";
  const fs::path dir = fresh_dir("robust_full_disk");
  ::setenv("LICD_RUNTIME_DIR", dir.c_str(), 1);
  fs::create_directories(dir / "disk");
  const std::uint16_t data = free_udp_port();
  const std::string config = lidar_config(dir, data, free_udp_port(), "f.sock");
  // A 256 KiB tmpfs holds ~150 datagrams beside the manifest and its 64 KiB reserve.
  // The shell ignores SIGTERM (licd gets its own, then the shell copies the recording out of the
  // namespace's tmpfs, which goes with it).
  const std::string script = "trap '' TERM; mount -t tmpfs -o size=256k licd-full " + (dir / "disk").string() +
                             " || exit 77; (trap - TERM; exec " + LICD_EXE + " --config " + config + " --record " +
                             (dir / "disk" / "rec").string() + ") 2>" + (dir / "err.txt").string() + "; rc=$?; cp -r " +
                             (dir / "disk" / "rec").string() + " " + (dir / "copy").string() + "; exit $rc";
  Child shell({"unshare", "-rm", "sh", "-c", script}, dir / "shell.txt");
  const KillLicdOnExit guard{dir / "f.sock"};
  if (!wait_for_status(dir / "f.sock", std::chrono::seconds(10))) {
    if (shell.terminate() == 77) GTEST_SKIP() << "tmpfs mount refused in the namespace";
    FAIL() << read_file(dir / "err.txt") << read_file(dir / "shell.txt");
  }
  PacketSender sender(data);
  sender.send(400);
  std::optional<std::string> state;
  for (int i = 0; i < 100 && state != "stopped on error"; ++i) {
    const auto json = status_json(dir / "f.sock");
    if (json) state = status_value(*json, "record", "state");
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ(state, "stopped on error");
  const auto json = status_json(dir / "f.sock");
  ASSERT_TRUE(json);
  EXPECT_NE(status_value(*json, "record", "error").value_or("").find("No space left on device"), std::string::npos) << *json;
  const double before = status_number(dir / "f.sock", "lidar", "datagrams");
  sender.send(100);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_GE(status_number(dir / "f.sock", "lidar", "datagrams"), before + 50) << "the LiDAR stopped with the recording";
  const std::string pid = licd_pid(dir / "f.sock");
  ASSERT_EQ(::kill(std::stoi(pid), SIGTERM), 0);
  EXPECT_EQ(shell.terminate(std::chrono::milliseconds(10000)), 1);  // the recording failed: exit 1
  const std::string err = read_file(dir / "err.txt");
  EXPECT_NE(err.find("recording stopped: lidar.pcap: No space left on device"), std::string::npos) << contains_msg(err);
  const auto m = licd::recording::read_manifest(dir / "copy");
  EXPECT_TRUE(m.closed.value_or(false));
  EXPECT_NE(m.error.find("No space left on device"), std::string::npos) << m.error;
  EXPECT_GT(m.dropped.at("after_write_error"), 0u);
  licd::recording::RecordingReader reader(dir / "copy");
  std::size_t n = 0;
  while (reader.next()) ++n;
  EXPECT_GE(n, m.recorded.at("lidar_datagrams"));
  EXPECT_GT(m.recorded.at("lidar_datagrams"), 0u);
  EXPECT_FALSE(fs::exists(dir / "copy" / "recording.yaml.tmp"));
  ::unsetenv("LICD_RUNTIME_DIR");
  fs::remove_all(dir);
}

TEST(LicdFaults, ReadyStatusSaysTheImuDeviceIsMissing) {
  const fs::path dir = fresh_dir("robust_ready");
  ::setenv("LICD_RUNTIME_DIR", dir.c_str(), 1);
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  const std::string path = (dir / "notify.sock").string();
  std::copy(path.begin(), path.end(), addr.sun_path);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  timeval tv{0, 100'000};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  const std::string device = (dir / "no-such-tty").string();
  std::ofstream(dir / "licd.yaml") << "sensors:\n  imu: {device: " << device << "}\n  lidar: {enabled: false}\n"
                                   << "status: {socket: " << (dir / "r.sock").string() << "}\n";
  Child licd({LICD_EXE, "--config", (dir / "licd.yaml").string()}, dir / "err.txt", {"NOTIFY_SOCKET=" + path});
  std::string ready;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (ready.empty() && std::chrono::steady_clock::now() < until) {
    char buf[512];
    const auto n = ::recv(fd, buf, sizeof buf, 0);
    const std::string msg = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "";
    if (msg.find("READY=1") != std::string::npos) ready = msg;
  }
  EXPECT_NE(ready.find("STATUS=imu device " + device + " missing"), std::string::npos) << ready;
  EXPECT_EQ(ready.find("sensors up"), std::string::npos) << ready;
  EXPECT_EQ(licd.terminate(), 0) << read_file(dir / "err.txt");
  ::close(fd);
  ::unsetenv("LICD_RUNTIME_DIR");
  fs::remove_all(dir);
}

}  // namespace
