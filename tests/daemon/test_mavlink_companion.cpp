// MavlinkCompanion over UDP loopback against a scripted autopilot (licd's own framer and parser
// on the autopilot's side; node-mavlink plays the autopilot in tests/daemon/js): discovery,
// HEARTBEAT fields and status, TIMESYNC answers and licd's offset estimate, ODOMETRY, signing.
#include <arpa/inet.h>
#include <poll.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "licd/daemon/log.hpp"
#include "licd/daemon/mavlink_companion.hpp"
#include "licd/daemon/mavlink_messages.hpp"
#include "pose_fixtures.hpp"

namespace licd::daemon {
namespace {

using namespace std::chrono_literals;

// A PX4-like autopilot on a loopback UDP socket: system 7, component 1.
class FakeAutopilot {
 public:
  explicit FakeAutopilot(std::optional<MavlinkSecretKey> key = std::nullopt, std::uint8_t system_id = 7)
      : framer_(system_id, 1), parser_(key) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
    if (key) framer_.enable_signing(*key, 0);
  }
  ~FakeAutopilot() { ::close(fd_); }

  void send_to(std::uint16_t port, const std::vector<std::uint8_t>& frame) {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    to.sin_port = htons(port);
    ::sendto(fd_, frame.data(), frame.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
  }
  void heartbeat(std::uint16_t port) {
    MavlinkHeartbeat h{.type = 2, .autopilot = 12, .base_mode = 0, .custom_mode = 0, .system_status = 3};
    send_to(port, framer_.frame(*find_mavlink_message(kMavlinkHeartbeatId), encode_heartbeat(h)));
  }
  void timesync(std::uint16_t port, const MavlinkTimesync& t) {
    send_to(port, framer_.frame(*find_mavlink_message(kMavlinkTimesyncId), encode_timesync(t)));
  }
  // Receives for up to timeout; answers licd's TIMESYNC requests with its clock (licd's
  // CLOCK_MONOTONIC + offset_ns), hands every message to on_message.
  void serve(std::chrono::milliseconds timeout, std::int64_t offset_ns,
             const std::function<void(const MavlinkMessage&)>& on_message) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < until) {
      pollfd pfd{fd_, POLLIN, 0};
      if (::poll(&pfd, 1, 10) <= 0) continue;
      std::array<std::uint8_t, 2048> b{};
      sockaddr_in from{};
      socklen_t len = sizeof from;
      const ssize_t n = ::recvfrom(fd_, b.data(), b.size(), 0, reinterpret_cast<sockaddr*>(&from), &len);
      if (n <= 0) continue;
      parser_.feed_datagram(std::span(b.data(), static_cast<std::size_t>(n)), [&](const MavlinkMessage& m) {
        if (auto t = decode_timesync(m); t && t->tc1 == 0) {
          timesync(ntohs(from.sin_port), {.tc1 = monotonic_now_ns() + offset_ns, .ts1 = t->ts1,
                                          .target_system = m.system_id, .target_component = m.component_id});
        }
        on_message(m);
      });
    }
  }
  const MavlinkParserCounters& counters() const { return parser_.counters(); }

 private:
  int fd_ = -1;
  MavlinkFramer framer_;
  MavlinkParser parser_;
};

MavlinkOutputConfig discovery_config(std::uint16_t port) {
  MavlinkOutputConfig c;
  c.bind_address = "127.0.0.1";
  c.bind_port = port;
  return c;
}

std::uint16_t free_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

TEST(MavlinkCompanion, HeartbeatStateFollowsTracking) {
  EXPECT_EQ(mav_state_for(TrackingStatus::kTracking), kMavStateActive);
  EXPECT_EQ(mav_state_for(TrackingStatus::kLost), kMavStateCritical);
  EXPECT_EQ(mav_state_for(TrackingStatus::kInitializing), kMavStateStandby);
  EXPECT_EQ(mav_state_for(std::nullopt), kMavStateCritical);
}

TEST(MavlinkCompanion, DiscoversTheAutopilotFollowsItsIdAndSendsHeartbeats) {
  set_log_fd(-1);
  const std::uint16_t port = free_port();
  MavlinkCompanion licd(discovery_config(port), std::nullopt);
  FakeAutopilot px4;
  std::vector<MavlinkHeartbeat> heartbeats;
  std::vector<MavlinkMessage> odometry;
  px4.heartbeat(port);
  std::uint32_t seq = 0;
  // Poses while the autopilot listens: tracking, then lost.
  for (int round = 0; round < 2 && heartbeats.size() < 3; ++round) {
    PoseRecord pose = test::sample_pose(seq++);
    pose.status = TrackingStatus::kTracking;
    licd.send_pose(pose, monotonic_now_ns());
    px4.serve(1200ms, 0, [&](const MavlinkMessage& m) {
      if (auto h = decode_heartbeat(m)) {
        EXPECT_EQ(m.system_id, 7) << "licd follows the autopilot's system id";
        EXPECT_EQ(m.component_id, 197);
        heartbeats.push_back(*h);
      }
      if (m.id == 331) odometry.push_back(m);
    });
  }
  ASSERT_GE(heartbeats.size(), 1u);
  EXPECT_EQ(heartbeats.back().type, kMavTypeOnboardController);
  EXPECT_EQ(heartbeats.back().autopilot, kMavAutopilotInvalid);
  EXPECT_EQ(heartbeats.back().system_status, kMavStateActive);
  EXPECT_GE(odometry.size(), 1u);

  PoseRecord lost = test::sample_pose(seq++);
  lost.status = TrackingStatus::kLost;
  licd.send_pose(lost, monotonic_now_ns());
  std::optional<std::uint8_t> status;
  px4.serve(1200ms, 0, [&](const MavlinkMessage& m) {
    if (auto h = decode_heartbeat(m)) status = h->system_status;
  });
  EXPECT_EQ(status, kMavStateCritical);
  const std::string peer = licd.link().peer();
  EXPECT_EQ(peer.substr(0, 10), "127.0.0.1:");

  // A second vehicle's autopilot on the port does not take the link over while this one lives.
  px4.heartbeat(port);
  px4.serve(100ms, 0, [](const MavlinkMessage&) {});
  FakeAutopilot other(std::nullopt, 9);
  other.heartbeat(port);
  int heard_by_other = 0;
  other.serve(1200ms, 0, [&](const MavlinkMessage&) { ++heard_by_other; });
  EXPECT_EQ(heard_by_other, 0);
  EXPECT_EQ(licd.link().peer(), peer);
  set_log_fd(2);
}

TEST(MavlinkCompanion, AnswersTimesyncAtOnceAndEstimatesTheAutopilotsOffset) {
  set_log_fd(-1);
  const std::uint16_t port = free_port();
  MavlinkCompanion licd(discovery_config(port), std::nullopt);
  FakeAutopilot px4;
  px4.heartbeat(port);
  const std::int64_t offset = 987'654'321'000;  // the autopilot's clock: licd's + 987.65 s
  const std::int64_t ts1 = monotonic_now_ns() + offset;
  px4.timesync(port, {.tc1 = 0, .ts1 = ts1});
  std::optional<MavlinkTimesync> answer;
  std::int64_t answered_at = 0;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (std::chrono::steady_clock::now() < deadline &&
         (!answer || licd.timesync().samples < 8)) {
    px4.serve(100ms, offset, [&](const MavlinkMessage& m) {
      if (auto t = decode_timesync(m); t && t->tc1 != 0 && t->ts1 == ts1) {
        answer = t;
        answered_at = monotonic_now_ns();
      }
    });
  }
  ASSERT_TRUE(answer);
  EXPECT_EQ(answer->target_system, 7);
  EXPECT_EQ(answer->target_component, 1);
  EXPECT_LE(answer->tc1, answered_at) << "tc1 is licd's CLOCK_MONOTONIC";
  EXPECT_GT(answer->tc1, ts1 - offset);
  const TimesyncEstimate e = licd.timesync();
  ASSERT_TRUE(e.valid);
  EXPECT_NEAR(e.offset_ns, static_cast<double>(offset), 1e6);  // the goal: within 1 ms
  EXPECT_GT(e.rtt_ns, 0);
  set_log_fd(2);
}

TEST(MavlinkCompanion, SignedLinkIgnoresUnsignedAutopilots) {
  set_log_fd(-1);
  MavlinkSecretKey key{};
  key.fill(0x21);
  const std::uint16_t port = free_port();
  MavlinkCompanion licd(discovery_config(port), key);
  FakeAutopilot stranger;  // unsigned: never discovered
  stranger.heartbeat(port);
  int heard = 0;
  stranger.serve(300ms, 0, [&](const MavlinkMessage&) { ++heard; });
  EXPECT_EQ(heard, 0);
  EXPECT_EQ(licd.link().peer(), "");

  FakeAutopilot px4(key);
  px4.heartbeat(port);
  std::vector<MavlinkMessage> got;
  px4.serve(500ms, 0, [&](const MavlinkMessage& m) { got.push_back(m); });
  ASSERT_FALSE(got.empty());
  EXPECT_TRUE(got.front().is_signed);
  EXPECT_EQ(px4.counters().bad_signatures, 0u);
  set_log_fd(2);
}

TEST(MavlinkCompanion, SigningKeyFromAFileOrASystemdCredential) {
  const std::string dir = "/tmp/licd_mavlink_cred_" + std::to_string(::getpid());
  ::mkdir(dir.c_str(), 0700);
  const std::string file = dir + "/mavlink-key";
  {
    std::FILE* f = std::fopen(file.c_str(), "w");
    std::fputs("000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f\n", f);
    std::fclose(f);
  }
  ::chmod(file.c_str(), 0600);
  MavlinkOutputConfig c;
  EXPECT_FALSE(load_mavlink_signing_key(c)) << "no key configured: unsigned";
  c.signing_key_file = file;
  const auto from_file = load_mavlink_signing_key(c);
  ASSERT_TRUE(from_file);
  EXPECT_EQ((*from_file)[31], 0x1f);
  c.signing_key_file.clear();
  c.signing_credential = "mavlink-key";
  ::unsetenv("CREDENTIALS_DIRECTORY");
  EXPECT_THROW(load_mavlink_signing_key(c), std::runtime_error);  // not started with LoadCredential=
  ::setenv("CREDENTIALS_DIRECTORY", dir.c_str(), 1);
  const auto from_credential = load_mavlink_signing_key(c);
  ASSERT_TRUE(from_credential);
  EXPECT_EQ(*from_credential, *from_file);
  ::unsetenv("CREDENTIALS_DIRECTORY");
  ::chmod(file.c_str(), 0644);
  c.signing_credential.clear();
  c.signing_key_file = file;
  EXPECT_THROW(load_mavlink_signing_key(c), std::runtime_error);  // readable by others
  std::remove(file.c_str());
  ::rmdir(dir.c_str());
}

// socat's pty pair: licd opens `licd_end`, the test reads and writes `autopilot_end`.
class PtyPair {
 public:
  PtyPair(std::string autopilot_end, std::string licd_end) : ap_(std::move(autopilot_end)), licd_(std::move(licd_end)) {
    pid_ = ::fork();
    if (pid_ == 0) {
      const std::string a = "pty,raw,echo=0,link=" + ap_, b = "pty,raw,echo=0,link=" + licd_;
      ::execlp("socat", "socat", a.c_str(), b.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    for (int i = 0; i < 200 && !(std::filesystem::exists(ap_) && std::filesystem::exists(licd_)); ++i)
      std::this_thread::sleep_for(10ms);
    fd_ = ::open(ap_.c_str(), O_RDWR | O_NOCTTY);
  }
  ~PtyPair() {
    if (fd_ >= 0) ::close(fd_);
    ::kill(pid_, SIGTERM);
    ::waitpid(pid_, nullptr, 0);
  }
  bool ok() const { return fd_ >= 0; }
  // HEARTBEATs from licd: returns at the first one, or 0 after the timeout.
  int heartbeats(std::chrono::milliseconds timeout) {
    MavlinkParser parser;
    int n = 0;
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (n == 0 && std::chrono::steady_clock::now() < until) {
      pollfd pfd{fd_, POLLIN, 0};
      if (::poll(&pfd, 1, 20) <= 0) continue;
      std::array<std::uint8_t, 1024> b{};
      const ssize_t got = ::read(fd_, b.data(), b.size());
      if (got <= 0) continue;
      parser.feed(std::span(b.data(), static_cast<std::size_t>(got)), [&](const MavlinkMessage& m) { n += m.id == 0; });
    }
    return n;
  }

 private:
  std::string ap_, licd_;
  pid_t pid_ = -1;
  int fd_ = -1;
};

TEST(MavlinkCompanion, SerialLinkReopensWhenTheDeviceComesBack) {
  if (std::system("command -v socat >/dev/null") != 0) GTEST_SKIP() << "socat not installed";
  set_log_fd(-1);
  const std::string dir = "/tmp/licd_mavlink_serial_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  MavlinkOutputConfig c;
  c.transport = MavlinkTransport::kSerial;
  c.device = dir + "/licd.tty";
  c.baud = 921600;
  std::unique_ptr<MavlinkCompanion> licd;
  {
    PtyPair pty(dir + "/ap.tty", c.device);
    ASSERT_TRUE(pty.ok());
    licd = std::make_unique<MavlinkCompanion>(c, std::nullopt);
    EXPECT_GE(pty.heartbeats(5000ms), 1);
  }  // socat gone: licd's port hangs up
  std::this_thread::sleep_for(300ms);
  {
    PtyPair pty(dir + "/ap.tty", c.device);
    ASSERT_TRUE(pty.ok());
    EXPECT_GE(pty.heartbeats(5000ms), 1) << "licd reopened the device";
  }
  EXPECT_GE(licd->link().counters().reconnects.load(), 1u);
  licd.reset();
  std::filesystem::remove_all(dir);
  set_log_fd(2);
}

}  // namespace
}  // namespace licd::daemon
