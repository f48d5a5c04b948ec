// licd under full load, end to end: a recording (IMU 400 Hz, VLP-16 10 Hz, camera 20 Hz: lic-sim
// --imu-rate 400 --lidar-rpm 600 --camera-rate 20) replayed in real time through the daemon's
// threads with a UDP pose subscriber. One iteration; the figures are counters:
//   lat_p50_us, lat_p99_us, lat_max_us  IMU sample injected by the replay -> its pose datagram
//                                       sent (licd's own histogram, printed at exit)
//   cpu_cores                           average CPU of licd (user + system) / wall time
//   rss_start_mb, rss_end_mb, rss_max_mb  VmRSS 20 s into the run, at the end, peak
//   poses_received, poses_invalid       valid / invalid datagrams the subscriber got
//   load_start, load_end                the machine's 1-minute load average
//   realtime                            1 when run with LICD_BENCH_REALTIME (all applied)
//   lat_max_at_s                        when the worst latency happened (status socket, 1 s
//                                       polls; each new maximum is printed with its time)
//   probe_p99_us, probe_max_us          the machine's own scheduling latency meanwhile: a
//                                       thread of this benchmark (SCHED_FIFO 99 with
//                                       LICD_BENCH_REALTIME) waking every 1 ms, its lateness
//                                       (cyclictest's measure): what no priority can beat;
//                                       probe_max_at_s when its worst one happened,
//                                       probe_stalls_10ms how many wake-ups were > 10 ms late
//                                       (after a late one the probe restarts its 1 ms grid,
//                                       so one stall counts once)
//   mavlink_frames_in, chatty_frames_out  with LICD_BENCH_MAVLINK_CHATTY_HZ=N: licd also has a
//                                       MAVLink link (--mavlink-out) to an autopilot stand-in
//                                       that sends HEARTBEAT at 1 Hz and N frames/s it does
//                                       not use (ATTITUDE): the frames it got from licd, and
//                                       the chatter it sent (N = 0: a quiet autopilot)
// Goals (issue 6): p99 <= 1 ms, <= 1 core, RSS flat over a 10-minute replay. Issue 16: the
// p99 unchanged within noise with LICD_BENCH_MAVLINK_CHATTY_HZ=0 and =2000.
//   LICD_BENCH_RECORDING=DIR [LICD_BENCH_SPEED=1] [LICD_BENCH_LOOPS=1]
//   [LICD_BENCH_REALTIME=tools/bench/daemon_load_realtime.yaml] bench_daemon_load
// (LICD_BENCH_LOOPS=10 on a 60 s recording: the 10-minute run; licd --loop re-initializes at
// the start of every pass.) LICD_BENCH_REALTIME names a YAML file whose `realtime:` section
// (SCHED_FIFO priorities, CPU affinity, lock_memory, as in config/licd.yaml) is added to the
// recording's estimator.yaml; licd then needs CAP_SYS_NICE (root here). A realtime setting
// that licd reports refused fails the benchmark.
#include <benchmark/benchmark.h>
#include <yaml-cpp/yaml.h>

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include "licd/daemon/latency_histogram.hpp"
#include "licd/daemon/mavlink_messages.hpp"
#include "licd/daemon/status_board.hpp"
#include "licd_fixture.hpp"
#include "live_fixture.hpp"

namespace {

double vm_rss_mb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return -1;
}

double load_average() {
  std::ifstream in("/proc/loadavg");
  double one = -1;
  in >> one;
  return one;
}

// cyclictest's loop: absolute 1 ms sleeps, the lateness of each wake-up.
class WakeupProbe {
 public:
  explicit WakeupProbe(bool fifo) {
    thread_ = std::thread([this, fifo] {
      if (fifo) {
        sched_param p{};
        p.sched_priority = 99;
        pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
      }
      timespec next{};
      clock_gettime(CLOCK_MONOTONIC, &next);
      const std::int64_t start_s = next.tv_sec;
      while (!stop_.load(std::memory_order_relaxed)) {
        next.tv_nsec += 1'000'000;
        if (next.tv_nsec >= 1'000'000'000) {
          next.tv_nsec -= 1'000'000'000;
          ++next.tv_sec;
        }
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
        timespec now{};
        clock_gettime(CLOCK_MONOTONIC, &now);
        const std::int64_t late_ns = (now.tv_sec - next.tv_sec) * 1'000'000'000 + (now.tv_nsec - next.tv_nsec);
        if (late_ns > worst_ns_) {
          worst_ns_ = late_ns;
          worst_at_s_ = static_cast<double>(now.tv_sec - start_s);
        }
        lateness_.add(late_ns);
        if (late_ns > 10'000'000) ++stalls_;
        if (late_ns > 1'000'000) next = now;  // one stall is one late wake-up, not a catch-up run
      }
    });
  }
  ~WakeupProbe() { stop(); }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  const licd::daemon::LatencyHistogram& lateness() const { return lateness_; }
  double worst_at_s() const { return worst_at_s_; }  // after stop()
  std::uint64_t stalls() const { return stalls_; }

 private:
  std::int64_t worst_ns_ = 0;
  std::uint64_t stalls_ = 0;
  double worst_at_s_ = -1;
  licd::daemon::LatencyHistogram lateness_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// A new worst IMU -> datagram latency since the last poll: printed with the run time.
void track_max_latency(const std::string& socket, int second, double& max_us, double& at_s) {
  std::string error;
  const auto json = licd::daemon::query_status(socket, 200, error);
  if (!json) return;
  const auto v = licd::test::status_value(*json, "latency.imu_to_send", "max_us");
  if (!v || std::stod(*v) <= max_us) return;
  std::fprintf(stderr, "bench: %3d s: worst latency %.0f us -> %s us\n", second, max_us, v->c_str());
  max_us = std::stod(*v);
  at_s = second;
}

// The recording's estimator.yaml as a daemon configuration with the given realtime section:
// the sensors the estimator file enables, as licd does with an estimator-only file.
std::string write_realtime_config(const std::string& dir, const std::string& realtime_file, const std::string& out) {
  const YAML::Node estimator = YAML::LoadFile(dir + "/estimator.yaml");
  YAML::Node root;
  root["estimator"] = estimator;
  root["sensors"]["camera"]["enabled"] = estimator["camera"]["enabled"].as<bool>(false);
  root["sensors"]["lidar"]["enabled"] = estimator["lidar"]["enabled"].as<bool>(false);
  root["realtime"] = YAML::LoadFile(realtime_file)["realtime"];
  std::ofstream(out) << root << "\n";
  return out;
}

// An autopilot stand-in on a loopback UDP socket: answers to where licd's datagrams come
// from with a HEARTBEAT per second and `chatty_hz` ATTITUDE frames per second (licd's parser
// skips them by length), counting what licd sends.
class ChattyAutopilot {
 public:
  explicit ChattyAutopilot(double chatty_hz) : chatty_hz_(chatty_hz) {
    fd_ = licd::test::bind_loopback_udp(port_);
    thread_ = std::thread([this] { run(); });
  }
  ~ChattyAutopilot() {
    stop_ = true;
    thread_.join();
    ::close(fd_);
  }
  std::uint16_t port() const { return port_; }
  std::uint64_t frames_in() const { return frames_in_; }
  std::uint64_t chatty_out() const { return chatty_out_; }

 private:
  void run() {
    licd::daemon::MavlinkFramer framer(1, 1);
    sockaddr_in licd{};
    bool known = false;
    double owed = 0;
    auto next_heartbeat = std::chrono::steady_clock::now();
    const std::vector<std::uint8_t> attitude(28, 0x11);
    while (!stop_) {
      std::array<std::uint8_t, 2048> b{};
      socklen_t len = sizeof licd;
      while (::recvfrom(fd_, b.data(), b.size(), MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&licd), &len) > 0) {
        known = true;
        ++frames_in_;
      }
      if (known) {
        const auto send = [&](const std::vector<std::uint8_t>& frame) {
          ::sendto(fd_, frame.data(), frame.size(), 0, reinterpret_cast<const sockaddr*>(&licd), sizeof licd);
        };
        if (std::chrono::steady_clock::now() >= next_heartbeat) {
          licd::daemon::MavlinkHeartbeat h{.type = 2, .autopilot = 12, .base_mode = 0, .custom_mode = 0, .system_status = 4};
          send(framer.frame(*licd::daemon::find_mavlink_message(0), licd::daemon::encode_heartbeat(h)));
          next_heartbeat += std::chrono::seconds(1);
        }
        for (owed += chatty_hz_ / 1000; owed >= 1; owed -= 1) {
          send(framer.frame(30, 39, attitude));  // ATTITUDE (CRC_EXTRA 39)
          ++chatty_out_;
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }

  double chatty_hz_;
  int fd_ = -1;
  std::uint16_t port_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> frames_in_{0}, chatty_out_{0};
  std::thread thread_;
};

void BM_LicdFullLoadReplay(benchmark::State& state) {
  const char* rec = std::getenv("LICD_BENCH_RECORDING");
  if (rec == nullptr) {
    state.SkipWithError("set LICD_BENCH_RECORDING to a lic-sim recording directory");
    return;
  }
  const std::string speed = std::getenv("LICD_BENCH_SPEED") ? std::getenv("LICD_BENCH_SPEED") : "1";
  const std::string loops = std::getenv("LICD_BENCH_LOOPS") ? std::getenv("LICD_BENCH_LOOPS") : "1";
  const std::string err_file = "/tmp/bench_daemon_load_" + std::to_string(::getpid()) + ".err";
  const char* realtime = std::getenv("LICD_BENCH_REALTIME");
  const std::string socket = "/tmp/bench_daemon_load_" + std::to_string(::getpid()) + ".sock";
  const char* chatty = std::getenv("LICD_BENCH_MAVLINK_CHATTY_HZ");
  for (auto _ : state) {
    licd::test::PoseReceiver sub;  // the e2e tests' UDP subscriber (checks CRC, sequence)
    std::unique_ptr<ChattyAutopilot> autopilot;
    if (chatty != nullptr) autopilot = std::make_unique<ChattyAutopilot>(std::stod(chatty));
    const std::string dir(rec);
    const std::string config =
        realtime == nullptr ? dir + "/estimator.yaml"
                            : write_realtime_config(dir, realtime, "/tmp/bench_daemon_load_" + std::to_string(::getpid()) + ".yaml");
    const double load_start = load_average();
    const std::string args = std::string(LICD_EXE) + " --config " + config + " --replay " + dir +
                             " --speed " + speed + " --loop " + loops + " --udp-out 127.0.0.1:" + std::to_string(sub.port()) +
                             " --status-socket " + socket +
                             (autopilot ? " --mavlink-out 127.0.0.1:" + std::to_string(autopilot->port()) : std::string());
    WakeupProbe probe(realtime != nullptr);
    const auto t0 = std::chrono::steady_clock::now();
    const pid_t pid = ::fork();
    if (pid == 0) {
      if (!std::freopen(err_file.c_str(), "w", stderr)) std::_Exit(127);
      ::execl("/bin/sh", "sh", "-c", ("exec " + args).c_str(), static_cast<char*>(nullptr));
      std::_Exit(127);
    }
    double rss_start = -1, rss_end = -1, rss_max = 0, lat_max_us = 0, lat_max_at_s = -1;
    int status = 0;
    rusage usage{};
    for (int tick = 0;; ++tick) {
      const pid_t done = ::wait4(pid, &status, WNOHANG, &usage);
      if (done == pid) break;
      const double rss = vm_rss_mb(pid);
      if (rss > 0) {
        if (tick == 200) rss_start = rss;  // 20 s: initialized, maps and queues warmed up
        rss_end = rss;
        rss_max = std::max(rss_max, rss);
      }
      if (tick % 10 == 0) track_max_latency(socket, tick / 10, lat_max_us, lat_max_at_s);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                       1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
    state.SetIterationTime(wall);
    const std::string err = licd::test::read_file(err_file);
    std::smatch m;
    if (realtime != nullptr && (err.find("refused") != std::string::npos || err.find("does not exist") != std::string::npos)) {
      state.SkipWithError(("a realtime setting was refused; see " + err_file).c_str());
      return;
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 ||
        !std::regex_search(err, m, std::regex("p50 (\\d+) us, p99 (\\d+) us, max (\\d+) us"))) {
      state.SkipWithError(("licd failed; see " + err_file).c_str());
      return;
    }
    state.counters["lat_p50_us"] = std::stod(m[1]);
    state.counters["lat_p99_us"] = std::stod(m[2]);
    state.counters["lat_max_us"] = std::stod(m[3]);
    state.counters["cpu_cores"] = cpu / wall;
    state.counters["rss_start_mb"] = rss_start;
    state.counters["rss_end_mb"] = rss_end;
    state.counters["rss_max_mb"] = rss_max;
    state.counters["load_start"] = load_start;
    state.counters["load_end"] = load_average();
    state.counters["realtime"] = realtime != nullptr ? 1 : 0;
    state.counters["lat_max_at_s"] = lat_max_at_s;
    probe.stop();
    state.counters["probe_p99_us"] = probe.lateness().quantile_us(0.99);
    state.counters["probe_max_us"] = probe.lateness().max_us();
    state.counters["probe_max_at_s"] = probe.worst_at_s();
    state.counters["probe_stalls_10ms"] = static_cast<double>(probe.stalls());
    sub.finish();
    if (autopilot) {
      state.counters["mavlink_frames_in"] = static_cast<double>(autopilot->frames_in());
      state.counters["chatty_frames_out"] = static_cast<double>(autopilot->chatty_out());
    }
    state.counters["poses_received"] = static_cast<double>(sub.stats().valid);
    state.counters["poses_invalid"] = static_cast<double>(sub.stats().invalid);
    std::fprintf(stderr, "%s", err.c_str());
  }
}
BENCHMARK(BM_LicdFullLoadReplay)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
