// LiDAR sensor time running backwards: the packets stop counting as liveness (the status no
// longer says the LiDAR is fine), every event is counted and the latest described.
#include <gtest/gtest.h>

#include "licd/pipeline/lidar_input.hpp"
#include "vlp16_test_util.hpp"

namespace licd::pipeline {
namespace {

using licd::vlp16::test::encode;
using licd::vlp16::test::spin;

struct Fed {
  int advanced = 0, held = 0;
};

Fed feed(LidarInput& input, const std::vector<vlp16::RawDataPacket>& packets, std::int64_t& arrival_ns) {
  Fed fed;
  for (const auto& p : packets) {
    const auto bytes = encode(p);
    arrival_ns += 1'327'000;
    vlp16::Datagram d{bytes, arrival_ns, 0, vlp16::kDataPort};
    (input.push(d) ? fed.advanced : fed.held) += 1;
  }
  return fed;
}

TEST(LidarInput, TimeRunningBackwardsIsCountedAndNotLiveness) {
  LidarTimeMonitor monitor;
  int sweeps = 0;
  LidarInput input(vlp16::kDataPort, vlp16::kPositionPort, [&](LidarSweep&) { ++sweeps; }, &monitor);
  const auto packets = spin(2000, 10.0);
  std::int64_t arrival = 0;
  const std::vector<vlp16::RawDataPacket> forward(packets.begin() + 1000, packets.end());
  const Fed ok = feed(input, forward, arrival);
  EXPECT_EQ(ok.advanced, 1000);
  EXPECT_EQ(monitor.events(), 0u);
  EXPECT_EQ(monitor.last_event(), "");
  EXPECT_GT(sweeps, 5);

  // The sensor clock runs backwards: every packet older than the one before.
  const std::vector<vlp16::RawDataPacket> backwards(packets.rbegin() + 1000, packets.rend());
  const Fed back = feed(input, backwards, arrival);
  EXPECT_EQ(back.advanced, 0) << "a LiDAR whose time runs backwards must not look alive";
  EXPECT_EQ(back.held, 1000);
  EXPECT_EQ(monitor.events(), 1000u);
  EXPECT_GE(monitor.clock_steps(), 1u);  // 1.3 s back: steps beyond 0.2 s restart assembly
  EXPECT_NE(monitor.last_event().find("event 1000"), std::string::npos) << monitor.last_event();

  // Forward again, later than anything since the last step back: alive again.
  const std::vector<vlp16::RawDataPacket> again(packets.begin() + 1100, packets.begin() + 1200);
  const Fed resumed = feed(input, again, arrival);
  EXPECT_EQ(resumed.advanced, 100);
  EXPECT_EQ(monitor.events(), 1000u);
}

}  // namespace
}  // namespace licd::pipeline
