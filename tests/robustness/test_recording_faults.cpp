// Robustness: damaged recordings and recordings cut short (issue 15). Stream files here are
// written byte by byte (not by our writers), so the reader meets what other tools and a
// crashed recorder leave behind.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "licd/daemon/instance_lock.hpp"
#include "licd/drivers/recording/manifest.hpp"
#include "licd/drivers/recording/recorder.hpp"
#include "licd/drivers/recording/recording_reader.hpp"
#include "scratch_dir.hpp"

namespace {

namespace fs = std::filesystem;
using licd::recording::ManifestError;
using licd::recording::RecordingReader;

void put32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

// A little-endian nanosecond pcap header of `link_type`, then `records` records of `size` bytes.
std::vector<std::uint8_t> pcap_bytes(std::uint32_t link_type, int records, std::uint32_t size) {
  std::vector<std::uint8_t> out;
  put32(out, 0xa1b23c4d);
  out.insert(out.end(), {2, 0, 4, 0});  // version 2.4
  put32(out, 0);
  put32(out, 0);
  put32(out, 65599);
  put32(out, link_type);
  for (int k = 0; k < records; ++k) {
    put32(out, 1700000000U + static_cast<std::uint32_t>(k));
    put32(out, 0);
    put32(out, size);
    put32(out, size);
    for (std::uint32_t i = 0; i < size; ++i) out.push_back(static_cast<std::uint8_t>(i));
  }
  return out;
}

void write_bytes(const fs::path& file, const std::vector<std::uint8_t>& bytes) {
  std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                              static_cast<std::streamsize>(bytes.size()));
}

void write_imu_manifest(const fs::path& dir, const std::string& imu_file = "imu.pcap") {
  licd::recording::Manifest m;
  m.imu = licd::recording::ImuStream{};
  m.imu->file = imu_file;
  licd::recording::write_manifest(dir, m);
}

std::vector<std::string> replay_damage(const fs::path& dir, std::size_t& imu_records) {
  RecordingReader reader(dir);
  imu_records = 0;
  while (auto ev = reader.next()) imu_records += ev->kind == licd::recording::Event::ImuSerial;
  return licd::recording::damage_summary(reader.stats());
}

bool any_line_has(const std::vector<std::string>& lines, const std::string& a, const std::string& b = "") {
  for (const auto& l : lines) {
    if (l.find(a) != std::string::npos && l.find(b) != std::string::npos) return true;
  }
  return false;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

std::string manifest_error(const std::string& yaml) {
  try {
    licd::recording::manifest_from_yaml(yaml);
  } catch (const ManifestError& e) {
    return e.what();
  }
  return {};
}

const std::string kHead = "format_version: 1\nstart_monotonic_ns: 0\nmonotonic_to_realtime_ns: 0\n";

TEST(RecordingFaults, ManifestNamesLeavingTheRecordingAreRefused) {
  EXPECT_NE(manifest_error(kHead + "imu: {model: xsens-mti, file: ../../../../etc/passwd}\n").find("key 'imu.file'"),
            std::string::npos);
  EXPECT_NE(manifest_error(kHead + "lidar: {model: vlp16, file: /etc/passwd}\n").find("key 'lidar.file'"), std::string::npos);
  EXPECT_NE(manifest_error(kHead + "lidar: {model: vlp16, file: a/../../x.pcap}\n").find("not a file inside"),
            std::string::npos);
  EXPECT_NE(manifest_error(kHead + "cameras: [{name: cam0, calibration: ../../camchain.yaml}]\n").find("cameras[0].calibration"),
            std::string::npos);
  EXPECT_EQ(manifest_error(kHead + "imu: {model: xsens-mti, file: streams/imu.pcap}\n"), "");
}

// Classes that already passed the probe.
TEST(RecordingFaults, BrokenManifestsAreRefusedNamingTheProblem) {
  EXPECT_NE(manifest_error("{{{").find("not valid YAML"), std::string::npos);
  EXPECT_NE(manifest_error("start_monotonic_ns: 0\n").find("format_version"), std::string::npos);
  EXPECT_NE(manifest_error("format_version: 2\nstart_monotonic_ns: 0\nmonotonic_to_realtime_ns: 0\n").find("unsupported"),
            std::string::npos);
  EXPECT_NE(manifest_error(kHead + "lidar: {model: vlp16, data_port: 70000}\n").find("lidar.data_port"), std::string::npos);
  EXPECT_NE(manifest_error(kHead + "x: \"" + std::string(2U << 20U, 'a') + "\"\n").find("larger than 1 MiB"),
            std::string::npos);
}

TEST(RecordingFaults, HugeCaplenIsReportedWithItsPositionAndTheRestSkipped) {
  licd::test::ScratchDir dir("huge_caplen");
  write_imu_manifest(dir.path());
  auto bytes = pcap_bytes(147, 3, 40);
  const std::size_t good = bytes.size();
  put32(bytes, 1700000100U);
  put32(bytes, 0);
  put32(bytes, 0xFFFFFFF0U);  // caplen: 4 GB
  put32(bytes, 0xFFFFFFF0U);
  bytes.resize(bytes.size() + 500, 0xAB);
  write_bytes(dir.path() / "imu.pcap", bytes);
  std::size_t records = 0;
  const auto damage = replay_damage(dir.path(), records);
  EXPECT_EQ(records, 3u);
  EXPECT_TRUE(any_line_has(damage, "imu.pcap", "after record 3 (byte " + std::to_string(good) + " of " +
                                                   std::to_string(bytes.size()) + ")"))
      << joined(damage);
}

TEST(RecordingFaults, TruncatedTailIsReported) {
  licd::test::ScratchDir dir("truncated_tail");
  write_imu_manifest(dir.path());
  auto bytes = pcap_bytes(147, 5, 100);
  bytes.resize(bytes.size() - 30);  // the last record cut, as by a SIGKILL mid-write
  write_bytes(dir.path() / "imu.pcap", bytes);
  std::size_t records = 0;
  const auto damage = replay_damage(dir.path(), records);
  EXPECT_EQ(records, 4u);
  EXPECT_TRUE(any_line_has(damage, "imu.pcap", "after record 4")) << joined(damage);
}

TEST(RecordingFaults, MissingGarbledAndSwappedStreamFilesAreNamed) {
  licd::test::ScratchDir dir("stream_files");
  write_imu_manifest(dir.path());
  std::size_t records = 0;
  EXPECT_TRUE(any_line_has(replay_damage(dir.path(), records), "imu.pcap")) << "missing";
  EXPECT_EQ(records, 0u);
  write_bytes(dir.path() / "imu.pcap", pcap_bytes(1, 3, 60));  // a LiDAR capture in the IMU's place
  EXPECT_TRUE(any_line_has(replay_damage(dir.path(), records), "imu.pcap", "unexpected pcap link type 1"));
  EXPECT_EQ(records, 0u);
  write_bytes(dir.path() / "imu.pcap", std::vector<std::uint8_t>(300, 0x5A));  // garbage
  EXPECT_TRUE(any_line_has(replay_damage(dir.path(), records), "imu.pcap"));
  EXPECT_EQ(records, 0u);
}

// Runs f in a child process and returns its exit status (-signal when killed).
template <typename F>
int in_child(F f) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    f();
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

std::vector<std::uint8_t> chunk(std::size_t n) { return std::vector<std::uint8_t>(n, 0x42); }

// SIGKILL while recording: the manifest rewritten while recording says what the files hold.
TEST(RecordingFaults, KilledRecorderLeavesAManifestWithCurrentCounters) {
  licd::test::ScratchDir dir("killed_recorder");
  const fs::path rec = dir.path() / "rec";
  constexpr int kChunks = 300;
  const int status = in_child([&] {
    licd::recording::Manifest m;
    m.imu = licd::recording::ImuStream{};
    licd::recording::RecorderOptions o;
    o.manifest_interval_ns = 100'000'000;
    licd::recording::Recorder recorder(rec, m, o);
    for (int k = 0; k < kChunks; ++k) recorder.push_imu(2'000'000'000 + k * 1'000'000LL, chunk(64));
    std::this_thread::sleep_for(std::chrono::milliseconds(800));  // > flush and manifest intervals
    ::raise(SIGKILL);
  });
  ASSERT_EQ(status, -SIGKILL);
  const auto m = licd::recording::read_manifest(rec);
  ASSERT_TRUE(m.closed.has_value());
  EXPECT_FALSE(*m.closed);
  EXPECT_EQ(m.recorded.at("imu_chunks"), static_cast<std::uint64_t>(kChunks));
  std::size_t records = 0;
  const auto damage = replay_damage(rec, records);
  EXPECT_EQ(records, static_cast<std::size_t>(kChunks));  // nothing lost once idle for a flush interval
  EXPECT_TRUE(any_line_has(damage, "recording.yaml", "not closed")) << joined(damage);
  EXPECT_FALSE(fs::exists(rec / "recording.yaml.tmp"));
}

// A file size limit (EFBIG, like ENOSPC a failed write): recording stops at the first failed
// write, the files are closed and the manifest says what they hold and why it stopped.
TEST(RecordingFaults, FailedWriteStopsRecordingCleanlyWithATruthfulManifest) {
  licd::test::ScratchDir dir("failed_write");
  const fs::path rec = dir.path() / "rec";
  const int status = in_child([&] {
    ::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{200'000, 200'000};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    licd::recording::Manifest m;
    m.imu = licd::recording::ImuStream{};
    licd::recording::Recorder recorder(rec, m);
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    std::int64_t t = 2'000'000'000;
    while (!recorder.failed() && std::chrono::steady_clock::now() < until) {
      recorder.push_imu(t += 1'000'000, chunk(1000));
      std::this_thread::sleep_for(std::chrono::milliseconds(2));  // 500 KB/s: flushes before the limit
    }
    for (int k = 0; k < 10; ++k) recorder.push_imu(t += 1'000'000, chunk(1000));  // refused, counted
    const bool failed = recorder.failed();
    recorder.close();
    ::_exit(failed ? 0 : 3);
  });
  ASSERT_EQ(status, 0) << "the recorder never saw its failed write";
  const auto m = licd::recording::read_manifest(rec);
  EXPECT_TRUE(m.closed.value_or(false));
  EXPECT_NE(m.error.find("imu.pcap: File too large"), std::string::npos) << m.error;
  EXPECT_GE(m.dropped.at("after_write_error"), 10u);
  EXPECT_GE(m.dropped.at("write_errors"), 1u);
  std::size_t records = 0;
  const auto damage = replay_damage(rec, records);
  EXPECT_GT(records, 100u);
  EXPECT_GE(records, m.recorded.at("imu_chunks"));  // the manifest claims what is certainly there
  EXPECT_GT(m.recorded.at("imu_chunks"), 0u);
  EXPECT_TRUE(any_line_has(damage, "recording stopped early", "File too large")) << joined(damage);
  EXPECT_FALSE(fs::exists(rec / "recording.yaml.tmp"));
  EXPECT_FALSE(fs::exists(rec / "recording.yaml.reserve"));
}

TEST(InstanceLock, SecondClaimIsRefusedNamingTheHolder) {
  licd::test::ScratchDir dir("instance_lock");
  const std::string file = (dir.path() / "x.lock").string();
  std::string error;
  auto first = licd::daemon::ResourceLock::acquire(file, "the LiDAR UDP port 2368", error);
  ASSERT_TRUE(first) << error;
  auto second = licd::daemon::ResourceLock::acquire(file, "the LiDAR UDP port 2368", error);
  EXPECT_FALSE(second);
  EXPECT_NE(error.find("the LiDAR UDP port 2368 is in use by licd pid " + std::to_string(::getpid())), std::string::npos)
      << error;
  first.reset();
  EXPECT_TRUE(licd::daemon::ResourceLock::acquire(file, "the LiDAR UDP port 2368", error)) << error;
}

TEST(InstanceLock, ALinkAndItsDeviceAreOneResource) {
  licd::test::ScratchDir dir("instance_link");
  std::ofstream(dir.path() / "ttyUSB0") << "";
  fs::create_symlink(dir.path() / "ttyUSB0", dir.path() / "xsens");
  licd::daemon::DaemonConfig a, b;
  a.imu.device = (dir.path() / "xsens").string();
  b.imu.device = (dir.path() / "ttyUSB0").string();
  const auto ra = licd::daemon::resources_of(a, true, dir.path().string());
  const auto rb = licd::daemon::resources_of(b, true, dir.path().string());
  ASSERT_EQ(ra.size(), rb.size());
  for (std::size_t i = 0; i < ra.size(); ++i) EXPECT_EQ(ra[i].lock_file, rb[i].lock_file);
  // A replay claims only its status socket.
  EXPECT_EQ(licd::daemon::resources_of(a, false, dir.path().string()).size(), 1u);
}

}  // namespace
