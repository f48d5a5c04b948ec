#pragma once
// Helpers of the licd end-to-end tests: recordings written with the recording and Xsens
// encoders, a UDP pose receiver, and running the licd executable.
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "licd/daemon/log.hpp"
#include "licd/daemon/pose_stream_checker.hpp"
#include "licd/drivers/recording/manifest.hpp"
#include "licd/drivers/recording/pcap_writers.hpp"
#include "licd/drivers/xsens/mtdata2.hpp"

namespace licd::test {

namespace fs = std::filesystem;

// IMU-only recording at rate_hz: still, then shaken from shake_from_s on (so the static
// initializer starts), with an optional silent interval [gap_from_s, gap_to_s), still again
// for rest_after_gap_s after it (so that a re-initialization can start as well).
struct ImuRecordingSpec {
  double rate_hz = 200.0;
  double duration_s = 6.0;
  double shake_from_s = 3.0;
  double gap_from_s = -1, gap_to_s = -1;
  double rest_after_gap_s = 0;
};

inline void write_imu_recording(const fs::path& dir, const ImuRecordingSpec& spec) {
  fs::create_directories(dir);
  recording::Manifest m;
  m.source = "simulation";
  m.start_monotonic_ns = 1'000'000'000;
  m.imu = recording::ImuStream{};
  m.imu->rate_hz = spec.rate_hz;
  recording::write_manifest(dir / "recording.yaml", m);
  recording::SerialCaptureWriter imu(dir / "imu.pcap");
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 0.01);
  const int count = static_cast<int>(spec.rate_hz * spec.duration_s);
  for (int k = 0; k < count; ++k) {
    const double t = k / spec.rate_hz;
    if (t >= spec.gap_from_s && t < spec.gap_to_s) continue;
    xsens::MtData2Packet p;
    p.packet_counter = static_cast<std::uint16_t>(k);
    p.sample_time_fine = static_cast<std::uint32_t>(k * 10000.0 / spec.rate_hz);  // 10 kHz ticks
    const bool resting = t >= spec.gap_to_s && t < spec.gap_to_s + spec.rest_after_gap_s;
    const double shake = t > spec.shake_from_s && !resting ? 1.5 * std::sin(12.0 * t) : 0.0;
    p.acceleration = std::array<double, 3>{shake + n(rng), n(rng), 9.81 + n(rng)};
    p.rate_of_turn = std::array<double, 3>{0.002 + n(rng) * 0.1, n(rng) * 0.1, 0.3 * shake};
    imu.write(m.start_monotonic_ns + static_cast<std::int64_t>(t * 1e9) + 300'000, xsens::encode_mtdata2_frame(p));
  }
  imu.close();
}

// A UDP socket bound to an ephemeral loopback port; the port is written to `port`.
inline int bind_loopback_udp(std::uint16_t& port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  port = ntohs(a.sin_port);
  return fd;
}

// A UDP socket on an ephemeral loopback port collecting licd pose datagrams on its own thread.
class PoseReceiver {
 public:
  PoseReceiver() {
    fd_ = bind_loopback_udp(port_);
    timeval tv{0, 100'000};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    int buf = 8 << 20;
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &buf, sizeof buf);
    thread_ = std::thread([this] { loop(); });
  }
  ~PoseReceiver() {
    finish();
    ::close(fd_);
  }
  std::uint16_t port() const { return port_; }
  // Stops receiving once the socket holds nothing more; afterwards the results may be read.
  void finish() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  const daemon::PoseStreamStats& stats() const { return checker_.stats(); }
  const std::vector<daemon::PoseRecord>& poses() const { return poses_; }
  const std::vector<std::int64_t>& arrivals_ns() const { return arrivals_; }

 private:
  void loop() {
    std::vector<std::uint8_t> buf(65536);
    for (;;) {
      const auto n = ::recv(fd_, buf.data(), buf.size(), 0);
      if (n <= 0) {
        if (stop_) break;  // finish(): only once the socket buffer is empty (the 100 ms timeout)
        continue;
      }
      const auto r = checker_.feed({buf.data(), static_cast<std::size_t>(n)});
      if (r.record) {
        poses_.push_back(*r.record);
        arrivals_.push_back(daemon::monotonic_now_ns());
      }
    }
  }
  int fd_ = -1;
  std::uint16_t port_ = 0;
  std::atomic<bool> stop_{false};
  daemon::PoseStreamChecker checker_;
  std::vector<daemon::PoseRecord> poses_;
  std::vector<std::int64_t> arrivals_;
  std::thread thread_;
};

// Runs licd with args; stderr goes to err_file. Returns the exit status.
inline int run_licd(const std::string& args, const fs::path& err_file) {
  const std::string cmd = std::string(LICD_EXE) + " " + args + " 2>" + err_file.string();
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

inline std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

}  // namespace licd::test
