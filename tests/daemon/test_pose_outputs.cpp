#include <poll.h>

#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <thread>

#include "licd/daemon/log.hpp"
#include "licd/daemon/pose_datagram.hpp"
#include "licd/daemon/pose_outputs.hpp"
#include "pose_fixtures.hpp"

namespace licd::daemon {
namespace {
namespace asio = boost::asio;
using asio::ip::udp;

struct Receiver {
  asio::io_context io;
  udp::socket socket{io, udp::endpoint(asio::ip::make_address("127.0.0.1"), 0)};
  std::uint16_t port() const { return socket.local_endpoint().port(); }
  std::vector<std::vector<std::uint8_t>> drain(int timeout_ms) {
    std::vector<std::vector<std::uint8_t>> out;
    pollfd pfd{socket.native_handle(), POLLIN, 0};
    while (::poll(&pfd, 1, timeout_ms) > 0) {
      std::vector<std::uint8_t> b(2048);
      b.resize(socket.receive(asio::buffer(b)));
      out.push_back(std::move(b));
      timeout_ms = 50;
    }
    return out;
  }
};

DaemonConfig outputs_to(Receiver& binary, Receiver& json, Receiver& mavlink) {
  DaemonConfig c;
  add_command_line_outputs(c, {"127.0.0.1:" + std::to_string(binary.port()), "127.0.0.1:" + std::to_string(json.port())},
                           {"127.0.0.1:" + std::to_string(mavlink.port())}, {});
  c.udp[1].format = PoseFormat::kJson;
  return c;
}

TEST(CommandLineOutputs, AppendsEndpointsAndRejectsMalformedOnes) {
  DaemonConfig c;
  add_command_line_outputs(c, {"10.0.0.1:5600"}, {"[::1]:14550"}, {"can0"});
  ASSERT_EQ(c.udp.size(), 1u);
  EXPECT_EQ(c.udp[0].port, 5600);
  EXPECT_EQ(c.mavlink[0].host, "::1");
  EXPECT_EQ(c.mavlink[0].component_id, 197);
  EXPECT_EQ(c.can[0].interface, "can0");
  try {
    add_command_line_outputs(c, {"nohost"}, {}, {""});
    FAIL();
  } catch (const config::ConfigError& e) {
    ASSERT_EQ(e.issues().size(), 2u);
    EXPECT_EQ(e.issues()[0].text(), "--udp-out: expected HOST:PORT (port 1..65535), got \"nohost\"");
    EXPECT_EQ(e.issues()[1].path, "--can-out");
  }
}

TEST(PoseOutputs, UdpEveryPoseMavlinkAtItsRate) {
  Receiver binary, json, mavlink;
  const DaemonConfig config = outputs_to(binary, json, mavlink);
  PoseOutputs outputs(config);
  // 400 Hz poses for 0.1 s; MAVLink at its default 50 Hz.
  for (std::uint32_t i = 0; i < 40; ++i) outputs.publish(test::sample_pose(i), 1'000'000'000 + i * 2'500'000LL);
  const auto b = binary.drain(1000);
  const auto j = json.drain(1000);
  const auto m = mavlink.drain(1000);
  ASSERT_EQ(b.size(), 40u);
  EXPECT_EQ(decode_pose_datagram(b[39]).record->sequence, 39u);
  ASSERT_EQ(j.size(), 40u);
  EXPECT_EQ(j[0].front(), '{');
  // The link's HEARTBEATs (1 Hz, the first at once) come with the ODOMETRY frames.
  std::size_t odometry = 0;
  for (const auto& frame : m) {
    const int id = frame[7] | (frame[8] << 8) | (frame[9] << 16);
    EXPECT_TRUE(id == 331 || id == 0) << id;
    odometry += id == 331;
  }
  EXPECT_EQ(odometry, 5u);  // t = 0, 20, 40, 60, 80 ms
  StatusBoard board;
  outputs.register_status(board);
  const std::string json_status = board.to_json();
  EXPECT_NE(json_status.find("\"outputs.udp[0]\":{\"endpoint\":\"127.0.0.1:"), std::string::npos) << json_status;
  EXPECT_NE(json_status.find("\"frames\":5"), std::string::npos) << json_status;
}

TEST(PoseOutputs, UnavailableCanIsReportedAndRetriedNotFatal) {
  DaemonConfig config;
  add_command_line_outputs(config, {}, {}, {"licdnocan0"});
  config.can[0].cycle_ms = 10;
  PoseOutputs outputs(config);
  const PoseRecord pose = test::sample_pose();
  const std::int64_t t0 = 5'000'000'000;
  EXPECT_EQ(outputs.can_cycle(pose, t0), t0 + 10'000'000);
  EXPECT_EQ(outputs.can_cycle(pose, t0 + 10'000'000), t0 + 20'000'000);
  // Far behind schedule: the next cycle is one period from now, not a burst of catch-up frames.
  EXPECT_EQ(outputs.can_cycle(pose, t0 + 500'000'000), t0 + 510'000'000);
  EXPECT_NE(outputs.can_error().find("licdnocan0"), std::string::npos) << outputs.can_error();
  StatusBoard board;
  outputs.register_status(board);
  EXPECT_NE(board.to_json().find("\"frames_unsent\":18"), std::string::npos) << board.to_json();  // 3 cycles x 6
}

TEST(OutputThreads, StreamsPublishedPosesWithoutBlockingThePublisher) {
  Receiver binary, json, mavlink;
  const DaemonConfig config = outputs_to(binary, json, mavlink);
  PoseOutputs outputs(config);
  PoseChannel channel;
  std::uint64_t published = 0, coalesced = 0;
  {
    OutputThreads threads(channel, outputs);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the thread is waiting
    for (std::uint32_t i = 0; i < 50; ++i) {
      channel.publish(test::sample_pose(i));
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    // Let the output thread catch up with the last pose before stopping it.
    for (int i = 0; i < 1000 && threads.published() + threads.coalesced() < 50; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    published = threads.published();
    coalesced = threads.coalesced();
    EXPECT_EQ(threads.realtime_error(), "");
  }
  const auto b = binary.drain(1000);
  EXPECT_EQ(published + coalesced, 50u);  // every pose either sent or counted as coalesced
  EXPECT_EQ(b.size(), published);
  ASSERT_FALSE(b.empty());
  EXPECT_EQ(decode_pose_datagram(b.back()).record->sequence, 49u);  // the newest always goes out
}

}  // namespace
}  // namespace licd::daemon
