// licd under full load, end to end: a recording (IMU 400 Hz, VLP-16 10 Hz, camera 20 Hz: lic-sim
// --imu-rate 400 --lidar-rpm 600 --camera-rate 20) replayed in real time through the daemon's
// threads with a UDP pose subscriber. One iteration; the figures are counters:
//   lat_p50_us, lat_p99_us, lat_max_us  IMU sample injected by the replay -> its pose datagram
//                                       sent (licd's own histogram, printed at exit)
//   cpu_cores                           average CPU of licd (user + system) / wall time
//   rss_start_mb, rss_end_mb, rss_max_mb  VmRSS 20 s into the run, at the end, peak
//   poses_received, poses_invalid       valid / invalid datagrams the subscriber got
// Goals (issue 6): p99 <= 1 ms, <= 1 core, RSS flat over a 10-minute replay.
//   LICD_BENCH_RECORDING=DIR [LICD_BENCH_SPEED=1] [LICD_BENCH_LOOPS=1] bench_daemon_load
// (LICD_BENCH_LOOPS=10 on a 60 s recording: the 10-minute run; licd --loop re-initializes at
// the start of every pass.)
#include <benchmark/benchmark.h>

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

#include "licd_fixture.hpp"

namespace {

double vm_rss_mb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return -1;
}

void BM_LicdFullLoadReplay(benchmark::State& state) {
  const char* rec = std::getenv("LICD_BENCH_RECORDING");
  if (rec == nullptr) {
    state.SkipWithError("set LICD_BENCH_RECORDING to a lic-sim recording directory");
    return;
  }
  const std::string speed = std::getenv("LICD_BENCH_SPEED") ? std::getenv("LICD_BENCH_SPEED") : "1";
  const std::string loops = std::getenv("LICD_BENCH_LOOPS") ? std::getenv("LICD_BENCH_LOOPS") : "1";
  const std::string err_file = "/tmp/bench_daemon_load_" + std::to_string(::getpid()) + ".err";
  for (auto _ : state) {
    licd::test::PoseReceiver sub;  // the e2e tests' UDP subscriber (checks CRC, sequence)
    const std::string dir(rec);
    const std::string args = std::string(LICD_EXE) + " --config " + dir + "/estimator.yaml --replay " + dir +
                             " --speed " + speed + " --loop " + loops + " --udp-out 127.0.0.1:" + std::to_string(sub.port()) +
                             " --status-socket /tmp/bench_daemon_load_" + std::to_string(::getpid()) + ".sock";
    const auto t0 = std::chrono::steady_clock::now();
    const pid_t pid = ::fork();
    if (pid == 0) {
      if (!std::freopen(err_file.c_str(), "w", stderr)) std::_Exit(127);
      ::execl("/bin/sh", "sh", "-c", ("exec " + args).c_str(), static_cast<char*>(nullptr));
      std::_Exit(127);
    }
    double rss_start = -1, rss_end = -1, rss_max = 0;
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
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                       1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
    state.SetIterationTime(wall);
    const std::string err = licd::test::read_file(err_file);
    std::smatch m;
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
    sub.finish();
    state.counters["poses_received"] = static_cast<double>(sub.stats().valid);
    state.counters["poses_invalid"] = static_cast<double>(sub.stats().invalid);
    std::fprintf(stderr, "%s", err.c_str());
  }
}
BENCHMARK(BM_LicdFullLoadReplay)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
