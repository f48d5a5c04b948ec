// Regressions for time that does not move forward (found by fuzz/fuzz_vlp16.cpp): every
// delivered point has 0 <= time_offset_s <= its sweep's span, whatever the packet stamps do.
// The packets go through the byte-exact encoder and the whole driver, as on the wire.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "licd/drivers/vlp16/driver.hpp"
#include "vlp16_test_util.hpp"

namespace licd::vlp16 {
namespace {

struct Rig {
  explicit Rig(DriverConfig config = {})
      : driver(config, [this](LidarSweep&& s) { sweeps.push_back(std::move(s)); }) {}
  void send(const RawDataPacket& p) {
    const auto bytes = test::encode(p);
    driver.on_datagram(Datagram{bytes, 0, 0, kDataPort});
  }
  void send_all(const std::vector<RawDataPacket>& packets) {
    for (const auto& p : packets) send(p);
  }
  std::vector<LidarSweep> sweeps;
  Vlp16Driver driver;
};

// Offsets finite, >= 0 and no later than the sweep's latest point plus nothing.
void expect_placed(const std::vector<LidarSweep>& sweeps) {
  for (const LidarSweep& s : sweeps) {
    ASSERT_FALSE(s.points.empty());
    float span = 0;
    for (const LidarPoint& p : s.points) span = std::max(span, p.time_offset_s);
    EXPECT_LT(span, 0.21f);  // 10 Hz: one turn (+ one packet)
    for (const LidarPoint& p : s.points) {
      ASSERT_TRUE(std::isfinite(p.time_offset_s));
      ASSERT_GE(p.time_offset_s, 0.0f);
      ASSERT_LE(p.time_offset_s, span);
    }
  }
}

// Packet A crosses the cut (azimuth 0) at block 6; packet B is stamped 100 us after A, inside
// A's firings, so its first returns were fired before the sweep that began at A's cut. Before
// the fix they joined that sweep with negative time offsets (-0.56 ms).
TEST(Vlp16TimePlacement, PacketInsideThePreviousPacketsFiringsIsDroppedAndCounted) {
  const std::uint32_t t_a = 5'000'000;
  RawDataPacket a = test::make_packet(35760, t_a);  // 40 ticks per block: 0 at block 6
  RawDataPacket b = test::make_packet(300, t_a + 100);
  Rig rig;
  rig.send(a);
  rig.send(b);
  // The sweep goes on normally after B.
  for (int k = 1; k <= 10; ++k) {
    rig.send(test::make_packet(static_cast<std::uint16_t>(200 + 480 * k),
                               t_a + static_cast<std::uint32_t>(std::lround(k * 1327.104))));
  }
  rig.driver.finish();
  const DriverStats st = rig.driver.stats();
  EXPECT_EQ(st.sweep.overlapping, 1U);
  EXPECT_EQ(st.sweep.packets, 11U);  // A and the 10 after B
  ASSERT_EQ(rig.sweeps.size(), 1U);
  // Every point of B is absent: 384 (half of A) + 10 * 384 minus A's 6 blocks before the cut.
  EXPECT_EQ(rig.sweeps[0].points.size(), 6U * 32U + 10U * 384U);
  expect_placed(rig.sweeps);
}

// A sensor clock stepping back by 10 s (PPS lock, reboot) is not reordering: followed, counted,
// and the sweeps after it are whole again (before the fix every later packet was "out of order").
TEST(Vlp16TimePlacement, ClockSteppingBackRestartsAssembly) {
  Rig rig;
  rig.send_all(test::spin(300, 10.0, ReturnMode::Strongest, 20'000'000));
  const std::size_t before = rig.sweeps.size();
  rig.send_all(test::spin(600, 10.0, ReturnMode::Strongest, 10'000'000));
  const DriverStats st = rig.driver.stats();
  EXPECT_EQ(st.sweep.clock_steps, 1U);
  EXPECT_EQ(st.sweep.out_of_order, 0U);
  EXPECT_EQ(st.sweep.packets, 900U);
  EXPECT_GE(rig.sweeps.size(), before + 6U);  // 0.8 s after the step: 7 cuts, first dropped
  expect_placed(rig.sweeps);
  for (std::size_t i = before; i < rig.sweeps.size(); ++i) {
    EXPECT_LT(rig.sweeps[i].stamp.sensor_ns, 11'000'000'000LL);  // in the new time base
    EXPECT_FALSE(rig.sweeps[i].has_gap());
  }
}

// Dual return: after a sweep without a cut was dropped, the next cut falls mid-block in an
// empty sweep (channel 5 of block 0); block 1 repeats the firing times, so its channels 0..4
// were fired before the new sweep began and belong to no sweep: dropped and counted.
TEST(Vlp16TimePlacement, DualReturnsBeforeACutInAnEmptySweepAreUnplaced) {
  Rig rig;
  const double period = packet_period_us(ReturnMode::Dual);
  std::uint32_t t = 1000;
  for (int k = 0; k < 754; ++k) {  // 0.4997 s standing at 359 deg

    t = 1000 + static_cast<std::uint32_t>(std::lround(k * period));
    rig.send(test::make_packet(35900, t, ReturnMode::Dual, 0));
  }
  ASSERT_EQ(rig.driver.stats().sweep.overlong_dropped, 0U);
  // The next packet, past 0.5 s, drops the standstill and crosses the cut at its 6th return.
  for (int k = 1; k <= 20; ++k) {
    RawDataPacket p = test::make_packet(static_cast<std::uint16_t>(100 + 240 * (k - 1)),
                                        t + static_cast<std::uint32_t>(std::lround(k * period)),
                                        ReturnMode::Dual);
    if (k == 1) std::fill_n(p.blocks[0].distance_2mm.begin(), 5, std::uint16_t{0});
    rig.send(p);
  }
  rig.driver.finish();
  const DriverStats st = rig.driver.stats();
  EXPECT_EQ(st.sweep.overlong_dropped, 1U);
  EXPECT_EQ(st.sweep.returns_unplaced, 5U);
  ASSERT_EQ(rig.sweeps.size(), 1U);
  expect_placed(rig.sweeps);
}

// Garbage azimuths that cross the cut twice inside one packet: the first sweep is delivered
// (it was silently overwritten before) and nothing lands before its sweep's start.
TEST(Vlp16TimePlacement, TwoCutsInOnePacketDeliverBothSweeps) {
  DriverConfig config;
  config.sweep.deliver_first_partial = true;
  Rig rig(config);
  RawDataPacket p = test::make_packet(0, 1000);
  const std::uint16_t az[kBlocksPerPacket] = {35000, 35500, 100, 200, 35000, 35500,
                                              100,   200,   300, 400, 500,   600};
  for (int blk = 0; blk < kBlocksPerPacket; ++blk) p.blocks[static_cast<std::size_t>(blk)].azimuth_cdeg = az[blk];
  rig.send(p);
  rig.driver.finish();
  EXPECT_EQ(rig.driver.stats().sweep.sweeps, 3U);  // before the 1st cut, between, after
  std::size_t points = 0;
  for (const auto& s : rig.sweeps) points += s.points.size();
  EXPECT_EQ(points, 384U);
  expect_placed(rig.sweeps);
}

// An azimuth that never reaches the cut (stalled motor, garbage): not a turn, so not a sweep;
// dropped and counted, and memory stays bounded.
TEST(Vlp16TimePlacement, SweepWithoutACutIsDroppedAfterMaxSweep) {
  Rig rig;
  for (int k = 0; k < 1000; ++k) {  // 1.3 s at a standstill
    rig.send(test::make_packet(9000, 1000 + static_cast<std::uint32_t>(std::lround(k * 1327.104)), ReturnMode::Strongest, 0));
  }
  const DriverStats st = rig.driver.stats();
  EXPECT_EQ(st.sweep.overlong_dropped, 2U);  // at 0.5 s and 1.0 s
  EXPECT_TRUE(rig.sweeps.empty());
}

}  // namespace
}  // namespace licd::vlp16
