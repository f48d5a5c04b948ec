// lic-subscribe: receives the licd pose stream (binary datagrams or JSON lines) on a UDP port,
// optionally joining a multicast group, prints each pose as one JSON line and checks CRCs and
// sequence gaps; with --key, only HMAC-authenticated datagrams are valid (forged and
// unauthenticated ones are counted and rejected). Exit status: 0 ok, 1 invalid datagrams or (with --strict) lost poses,
// 2 fewer than --count poses before --timeout.
#include <poll.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/multicast.hpp>
#include <boost/asio/ip/udp.hpp>

#include "licd/daemon/pose_stream_checker.hpp"
#include "licd/version.hpp"

namespace asio = boost::asio;
using asio::ip::udp;

namespace {

struct Options {
  std::string bind = "0.0.0.0";
  std::uint16_t port = 0;
  std::string group;
  std::uint64_t count = 0;  // 0 = forever
  double timeout_s = 0;     // 0 = forever
  double idle_s = 0;        // 0 = forever; else exit after this much silence once poses came
  std::uint64_t every = 1;  // print every Nth valid pose
  bool quiet = false;
  bool strict = false;
  std::string key;  // file or credential:NAME; empty = no authentication required
};

udp::socket open_socket(asio::io_context& io, const Options& o) {
  const auto address = asio::ip::make_address(o.bind);
  udp::socket socket(io, udp::endpoint(address, o.port).protocol());
  socket.set_option(asio::socket_base::reuse_address(true));
  socket.bind(udp::endpoint(address, o.port));
  if (!o.group.empty()) socket.set_option(asio::ip::multicast::join_group(asio::ip::make_address(o.group)));
  return socket;
}

void print_pose(const licd::daemon::CheckedPose& pose, std::span<const std::uint8_t> bytes) {
  if (pose.record) {
    std::fputs(licd::daemon::encode_pose_json(*pose.record).c_str(), stdout);
  } else {
    std::fwrite(bytes.data(), 1, bytes.size(), stdout);
    if (bytes.empty() || bytes.back() != '\n') std::fputc('\n', stdout);
  }
  std::fflush(stdout);
}

void print_summary(const licd::daemon::PoseStreamStats& s, bool authenticated) {
  std::fprintf(stderr,
               "lic-subscribe: received %llu valid %llu invalid %llu (crc %llu) lost %llu "
               "out-of-order %llu",
               static_cast<unsigned long long>(s.received), static_cast<unsigned long long>(s.valid),
               static_cast<unsigned long long>(s.invalid), static_cast<unsigned long long>(s.crc_errors),
               static_cast<unsigned long long>(s.lost), static_cast<unsigned long long>(s.out_of_order));
  if (authenticated) {
    std::fprintf(stderr, " unauthenticated %llu forged %llu", static_cast<unsigned long long>(s.unauthenticated),
                 static_cast<unsigned long long>(s.forged));
  }
  std::fputc('\n', stderr);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"Receive and check the licd pose stream"};
  app.set_version_flag("--version", licd::version_text("lic-subscribe"));
  app.add_option("-p,--port", o.port, "UDP port to listen on")->required();
  app.add_option("-b,--bind", o.bind, "local address to bind (default 0.0.0.0)");
  app.add_option("-g,--group", o.group, "multicast group to join");
  app.add_option("-n,--count", o.count, "exit after this many valid poses");
  app.add_option("-t,--timeout", o.timeout_s, "give up after this many seconds");
  app.add_option("--idle", o.idle_s, "exit after this many seconds without a datagram (once poses arrived)");
  app.add_option("--every", o.every, "print only every Nth valid pose (progress)")->check(CLI::PositiveNumber);
  app.add_flag("-q,--quiet", o.quiet, "print only the summary");
  app.add_flag("--strict", o.strict, "fail when sequence numbers were lost");
  app.add_option("--key", o.key,
                 "accept only datagrams HMAC-authenticated with this key (a 0600 file or credential:NAME)");
  CLI11_PARSE(app, argc, argv);

  licd::daemon::PoseStreamChecker checker;
  if (!o.key.empty()) {
    std::string error;
    auto key = licd::daemon::load_pose_auth_key(o.key, error);
    if (!key) {
      std::fprintf(stderr, "lic-subscribe: %s\n", error.c_str());
      return 1;
    }
    checker.require_key(std::move(*key));
  }
  try {
    asio::io_context io;
    udp::socket socket = open_socket(io, o);
    std::fprintf(stderr, "lic-subscribe: listening on %s:%u%s%s\n", o.bind.c_str(), o.port,
                 o.group.empty() ? "" : " group ", o.group.c_str());
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.timeout_s);
    std::vector<std::uint8_t> buffer(65536);
    while (o.count == 0 || checker.stats().valid < o.count) {
      int wait_ms = -1;
      if (o.timeout_s > 0) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
            deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0) break;
        wait_ms = static_cast<int>(left.count());
      }
      const bool idle_watch = o.idle_s > 0 && checker.stats().received > 0;
      if (idle_watch && (wait_ms < 0 || wait_ms > static_cast<int>(o.idle_s * 1e3))) wait_ms = static_cast<int>(o.idle_s * 1e3);
      pollfd pfd{socket.native_handle(), POLLIN, 0};
      const int ready = ::poll(&pfd, 1, wait_ms);
      if (ready == 0 && idle_watch) break;  // the stream ended
      if (ready <= 0) continue;
      udp::endpoint from;
      const std::size_t n = socket.receive_from(asio::buffer(buffer), from);
      const std::span<const std::uint8_t> bytes(buffer.data(), n);
      const auto pose = checker.feed(bytes);
      if (pose.format == licd::daemon::CheckedPose::Format::kInvalid) {
        std::fprintf(stderr, "lic-subscribe: %zu bytes from %s rejected: %s\n", n,
                     from.address().to_string().c_str(), pose.error.c_str());
        continue;
      }
      if (pose.gap > 0) std::fprintf(stderr, "lic-subscribe: %u poses lost before seq %u\n", pose.gap, pose.sequence);
      if (pose.health_changed) {
        std::fprintf(stderr, "lic-subscribe: seq %u health %s\n", pose.sequence,
                     licd::daemon::describe(licd::daemon::health_of(*pose.record)).c_str());
      }
      if (!o.quiet && checker.stats().valid % o.every == 0) print_pose(pose, bytes);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lic-subscribe: %s\n", e.what());
    return 1;
  }
  const auto& s = checker.stats();
  print_summary(s, !o.key.empty());
  if (s.invalid > 0 || (o.strict && s.lost > 0)) return 1;
  if (o.count > 0 && s.valid < o.count) return 2;
  return 0;
}
