#include <pthread.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include "licd/daemon/log.hpp"
#include "licd/daemon/realtime.hpp"
#include "licd/daemon/status_board.hpp"
#include "licd/daemon/systemd_notify.hpp"

namespace licd::daemon {
namespace {

constexpr std::int64_t kSecond = 1'000'000'000;

std::string temp_socket_path(const std::string& name) {
  return testing::TempDir() + "licd-" + std::to_string(::getpid()) + "-" + name;
}

// A Unix datagram socket standing in for systemd's notification socket.
struct FakeNotifySocket {
  int fd = -1;
  std::string path;
  explicit FakeNotifySocket(const std::string& p) : path(p) {
    ::unlink(path.c_str());
    fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path.c_str(), sizeof addr.sun_path - 1);
    EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    ::setenv("NOTIFY_SOCKET", path.c_str(), 1);
  }
  ~FakeNotifySocket() {
    ::unsetenv("NOTIFY_SOCKET");
    ::close(fd);
    ::unlink(path.c_str());
  }
  std::string receive() {
    char buffer[512];
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, MSG_DONTWAIT);
    return n > 0 ? std::string(buffer, static_cast<std::size_t>(n)) : std::string();
  }
};

TEST(Log, LinesCarryTheSdDaemonPriorityPrefix) {
  EXPECT_EQ(format_log_line(LogPriority::kError, "lidar socket closed"), "<3>lidar socket closed\n");
  EXPECT_EQ(format_log_line(LogPriority::kWarning, "a\nb\n"), "<4>a\n<4>b\n");
  EXPECT_EQ(format_log_line(LogPriority::kInfo, ""), "<6>\n");
}

TEST(Log, WritesWholeLinesAndHonoursTheMaximumPriority) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  set_log_fd(fds[1]);
  set_log_max_priority(LogPriority::kInfo);
  log_line(LogPriority::kInfo, "started");
  log_line(LogPriority::kDebug, "not shown");
  log_line(LogPriority::kCritical, "estimator diverged");
  set_log_fd(2);
  ::close(fds[1]);
  char buffer[256];
  const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
  ::close(fds[0]);
  EXPECT_EQ(std::string(buffer, static_cast<std::size_t>(n)), "<6>started\n<2>estimator diverged\n");
}

TEST(Log, RateLimiterPassesABurstThenCountsTheRest) {
  RateLimiter limiter(3, kSecond);
  std::uint64_t suppressed = 99;
  int passed = 0;
  for (int i = 0; i < 10; ++i) passed += limiter.allow(i * 1000, suppressed);
  EXPECT_EQ(passed, 3);
  EXPECT_EQ(limiter.total_suppressed(), 7u);
  EXPECT_TRUE(limiter.allow(kSecond + 5000, suppressed));  // a new window
  EXPECT_EQ(suppressed, 7u);
  EXPECT_TRUE(limiter.allow(kSecond + 6000, suppressed));
  EXPECT_EQ(suppressed, 0u);
}

TEST(Log, LimitedLogReportsSuppressedLines) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  set_log_fd(fds[1]);
  RateLimiter limiter(1, kSecond);
  EXPECT_TRUE(log_limited(limiter, LogPriority::kWarning, "bad packet", 0));
  EXPECT_FALSE(log_limited(limiter, LogPriority::kWarning, "bad packet", 10));
  EXPECT_FALSE(log_limited(limiter, LogPriority::kWarning, "bad packet", 20));
  EXPECT_TRUE(log_limited(limiter, LogPriority::kWarning, "bad packet", 2 * kSecond));
  set_log_fd(2);
  ::close(fds[1]);
  char buffer[256];
  const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
  ::close(fds[0]);
  EXPECT_EQ(std::string(buffer, static_cast<std::size_t>(n)),
            "<4>bad packet\n<4>bad packet (2 similar messages suppressed)\n");
}

TEST(SystemdNotify, SendsReadyWatchdogAndStatusToTheNotifySocket) {
  FakeNotifySocket socket(temp_socket_path("notify"));
  SystemdNotifier notifier;
  EXPECT_TRUE(notifier.ready("sensors up"));
  EXPECT_EQ(socket.receive(), "READY=1\nSTATUS=sensors up");
  EXPECT_TRUE(notifier.watchdog());
  EXPECT_EQ(socket.receive(), "WATCHDOG=1");
  EXPECT_TRUE(notifier.status("lidar lost"));
  EXPECT_EQ(socket.receive(), "STATUS=lidar lost");
  EXPECT_TRUE(notifier.stopping());
  EXPECT_EQ(socket.receive(), "STOPPING=1");
}

TEST(SystemdNotify, IsANoOpOutsideSystemd) {
  ::unsetenv("NOTIFY_SOCKET");
  EXPECT_FALSE(SystemdNotifier().ready());
}

TEST(SystemdNotify, ReadsTheWatchdogInterval) {
  ::setenv("WATCHDOG_USEC", "2000000", 1);
  ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
  const auto interval = SystemdNotifier::watchdog_interval();
  ::unsetenv("WATCHDOG_USEC");
  ::unsetenv("WATCHDOG_PID");
  ASSERT_TRUE(interval);
  EXPECT_EQ(interval->count(), 2000000);
  EXPECT_FALSE(SystemdNotifier::watchdog_interval());
}

TEST(Heartbeat, HealthyOnlyWhileTheLoopBeats) {
  Heartbeat heartbeat;
  EXPECT_FALSE(heartbeat.healthy(0, kSecond));
  heartbeat.beat(10 * kSecond);
  EXPECT_TRUE(heartbeat.healthy(10 * kSecond + kSecond / 2, kSecond));
  EXPECT_FALSE(heartbeat.healthy(12 * kSecond, kSecond));
}

TEST(StatusBoard, RendersGroupsAsJson) {
  std::atomic<std::uint64_t> packets{12}, drops{0};
  StatusBoard board;
  board.add_counter("lidar", "packets", &packets);
  board.add_counter("lidar", "drops", &drops);
  board.add_number("estimator", "update_ms_p50", [] { return 1.5; });
  board.add_text("estimator", "state", [] { return std::string("tracking \"ok\""); });
  EXPECT_EQ(board.to_json(),
            "{\"estimator\":{\"update_ms_p50\":1.5,\"state\":\"tracking \\\"ok\\\"\"},"
            "\"lidar\":{\"packets\":12,\"drops\":0}}");
  packets = 13;
  EXPECT_NE(board.to_json().find("\"packets\":13"), std::string::npos);
}

TEST(StatusServer, AnswersQueriesWithTheCurrentCounters) {
  std::atomic<std::uint64_t> packets{1};
  StatusBoard board;
  board.add_counter("imu", "packets", &packets);
  const std::string path = temp_socket_path("status");
  std::string error;
  auto server = StatusServer::open(path, [&] { return board.to_json(); }, error);
  ASSERT_TRUE(server) << error;
  std::atomic<bool> stop{false};
  std::thread serving([&] {
    while (!stop) server->serve(50);
  });
  const auto first = query_status(path, 2000, error);
  packets = 400;
  const auto second = query_status(path, 2000, error);
  stop = true;
  serving.join();
  ASSERT_TRUE(first) << error;
  ASSERT_TRUE(second) << error;
  EXPECT_EQ(*first, "{\"imu\":{\"packets\":1}}");
  EXPECT_EQ(*second, "{\"imu\":{\"packets\":400}}");
  EXPECT_EQ(server->requests(), 2u);
  // A second server on the same path replaces the stale socket (daemon restarted).
  server.reset();
  auto again = StatusServer::open(path, [] { return std::string("{}"); }, error);
  EXPECT_TRUE(again) << error;
}

// The socket gets mode 0660 whatever the umask, without ever existing at its path with the
// umask's mode (bound under a temporary name, then renamed); a non-socket is never replaced.
TEST(StatusServer, SocketModeIsExplicitUnderUmask000) {
  const std::string path = temp_socket_path("modes");
  const mode_t saved = ::umask(000);
  std::string error;
  auto server = StatusServer::open(path, [] { return std::string("{}"); }, error);
  ::umask(saved);
  ASSERT_TRUE(server) << error;
  struct stat st {};
  ASSERT_EQ(::lstat(path.c_str(), &st), 0);
  EXPECT_TRUE(S_ISSOCK(st.st_mode));
  EXPECT_EQ(st.st_mode & 07777, 0660u);
  EXPECT_NE(::lstat((path + ".new").c_str(), &st), 0) << "temporary name left behind";
  std::thread serving([&] { server->serve(5000); });
  const auto answer = query_status(path, 5000, error);  // reachable under its final name
  serving.join();
  EXPECT_EQ(answer.value_or("none"), "{}") << error;
  server.reset();
  const std::string regular = temp_socket_path("regular");
  { std::ofstream(regular) << "not a socket"; }
  EXPECT_FALSE(StatusServer::open(regular, [] { return std::string(); }, error));
  EXPECT_NE(error.find("not a socket"), std::string::npos) << error;
  EXPECT_TRUE(std::filesystem::exists(regular));
  std::filesystem::remove(regular);
}

TEST(StatusServer, ClientReportsAnAbsentDaemon) {
  std::string error;
  EXPECT_FALSE(query_status(temp_socket_path("nobody"), 100, error));
  EXPECT_NE(error.find("cannot reach licd"), std::string::npos) << error;
  EXPECT_FALSE(StatusServer::open(std::string(200, 'x'), [] { return std::string(); }, error));
  EXPECT_NE(error.find("must be 1.."), std::string::npos) << error;
}

TEST(Realtime, FifoPriorityIsAppliedOrRefusedClearly) {
  EXPECT_NE(set_thread_fifo(0).find("out of range 1..99"), std::string::npos);
  EXPECT_NE(set_thread_fifo(100).find("out of range"), std::string::npos);
  std::string result;
  int policy = -1;
  std::thread t([&] {
    result = set_thread_fifo(10);
    sched_param p{};
    pthread_getschedparam(pthread_self(), &policy, &p);
  });
  t.join();
  if (result.empty()) {
    EXPECT_EQ(policy, SCHED_FIFO);
  } else {
    EXPECT_NE(result.find("CAP_SYS_NICE"), std::string::npos) << result;
    EXPECT_NE(policy, SCHED_FIFO);
  }
}

TEST(Realtime, AffinityPinsTheThreadOrNamesTheBadCpu) {
  EXPECT_NE(set_thread_affinity({100000}).find("CPU 100000 does not exist"), std::string::npos);
  EXPECT_NE(set_thread_affinity({}).find("empty"), std::string::npos);
  std::string result;
  bool pinned_to_0_only = false;
  std::thread t([&] {
    result = set_thread_affinity({0});
    cpu_set_t set;
    CPU_ZERO(&set);
    pthread_getaffinity_np(pthread_self(), sizeof set, &set);
    pinned_to_0_only = CPU_ISSET(0, &set) && CPU_COUNT(&set) == 1;
  });
  t.join();
  if (result.empty()) EXPECT_TRUE(pinned_to_0_only);
  else EXPECT_NE(result.find("refused"), std::string::npos) << result;
}

TEST(Realtime, ApplyJoinsErrorsWithTheThreadName) {
  ThreadRealtime config;
  config.cpus = {100000};
  EXPECT_EQ(apply_thread_realtime("lidar", config).rfind("lidar: CPU affinity", 0), 0u);
  EXPECT_EQ(apply_thread_realtime("imu", ThreadRealtime{}), "");
}

TEST(RealtimeDeathTest, LockAllMemoryWorksOrSaysWhy) {
  // In a child process: mlockall must not affect the rest of the test binary.
  EXPECT_EXIT(
      {
        const std::string e = lock_all_memory();
        std::exit(e.empty() || e.find("CAP_IPC_LOCK") != std::string::npos ? 0 : 1);
      },
      testing::ExitedWithCode(0), "");
}

}  // namespace
}  // namespace licd::daemon
