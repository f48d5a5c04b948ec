// Sweep assembly: cut azimuth, per-point time, lost / duplicate / out-of-order packets,
// long silences, dual returns, host-time translation.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "licd/drivers/vlp16/driver.hpp"
#include "licd/drivers/vlp16/sweep.hpp"
#include "licd/drivers/vlp16/time.hpp"
#include "vlp16_test_util.hpp"

namespace licd::vlp16 {
namespace {

constexpr double kPi = std::numbers::pi;

struct Harness {
  explicit Harness(SweepConfig config = {}, HostTimeFn to_host = {},
                   ReturnSelection selection = ReturnSelection::Both)
      : decoder([&] {
          DecoderConfig c;
          c.dual_selection = selection;
          return c;
        }()),
        assembler(config, [this](LidarSweep&& s) { sweeps.push_back(std::move(s)); },
                  std::move(to_host)) {}

  void feed(const RawDataPacket& raw, std::int64_t reference_ns = 0) {
    decoder.decode(raw, decoded);
    assembler.add(decoded, resolver.resolve(raw.timestamp_us, reference_ns), reference_ns);
  }
  void feed_all(const std::vector<RawDataPacket>& packets) {
    for (const auto& p : packets) feed(p);
  }

  PacketDecoder decoder;
  HourTimeResolver resolver;
  DecodedPacket decoded;
  std::vector<LidarSweep> sweeps;
  SweepAssembler assembler;
};

double relative_deg(float azimuth_rad, double cut_deg) {
  double rel = azimuth_rad * 180.0 / kPi - cut_deg;
  return rel - 360.0 * std::floor(rel / 360.0);
}

void expect_well_formed(const LidarSweep& s, double cut_deg) {
  ASSERT_FALSE(s.points.empty());
  EXPECT_FLOAT_EQ(s.points.front().time_offset_s, 0.0f);
  float previous = 0;
  for (const LidarPoint& p : s.points) {
    EXPECT_GE(p.time_offset_s, previous - 1e-9f);
    previous = std::max(previous, p.time_offset_s);
  }
  // The sweep starts just after the cut and ends just before it.
  EXPECT_LT(relative_deg(s.points.front().azimuth_rad, cut_deg), 1.0);
  EXPECT_GT(relative_deg(s.points.back().azimuth_rad, cut_deg), 359.0);
}

TEST(Vlp16Sweep, CompleteSweepsAtTenHertz) {
  Harness h;
  h.feed_all(test::spin(400, 10.0));  // 0.53 s: 5 cuts
  ASSERT_EQ(h.sweeps.size(), 4U);  // the partial first sweep is dropped
  EXPECT_EQ(h.assembler.stats().partial_dropped, 1U);
  for (const LidarSweep& s : h.sweeps) {
    expect_well_formed(s, 0.0);
    EXPECT_FALSE(s.has_gap());
    // 754 packets/s at 10 Hz; the packet that straddles each cut counts in both sweeps.
    EXPECT_NEAR(s.packets, 76.4, 1.0);
    EXPECT_NEAR(s.points.back().time_offset_s, 0.1, 0.0015);
  }
  // Consecutive sweeps are 0.1 s apart.
  for (std::size_t i = 1; i < h.sweeps.size(); ++i) {
    EXPECT_NEAR(static_cast<double>(h.sweeps[i].stamp.sensor_ns - h.sweeps[i - 1].stamp.sensor_ns),
                1e8, 2e5);
  }
  EXPECT_EQ(h.assembler.stats().packets_lost, 0U);
}

TEST(Vlp16Sweep, ConfigurableCutAzimuth) {
  SweepConfig config;
  config.cut_azimuth_deg = 90.0;
  Harness h(config);
  h.feed_all(test::spin(300, 20.0));
  ASSERT_GE(h.sweeps.size(), 6U);
  for (const LidarSweep& s : h.sweeps) {
    expect_well_formed(s, 90.0);
    EXPECT_NEAR(s.points.front().azimuth_rad * 180.0 / kPi, 90.0, 1.0);
  }
}

TEST(Vlp16Sweep, LostPacketsFlagTheirSweep) {
  // Packets 160..162 (t = 0.212 s) fall inside the third sweep (0.2 .. 0.3 s).
  auto packets = test::spin(400, 10.0);
  packets.erase(packets.begin() + 160, packets.begin() + 163);  // 3 lost inside sweep 2
  Harness h;
  h.feed_all(packets);
  const SweepStats& st = h.assembler.stats();
  EXPECT_EQ(st.packets_lost, 3U);
  EXPECT_EQ(st.gaps, 1U);
  int flagged = 0;
  for (const LidarSweep& s : h.sweeps) {
    if (s.has_gap()) {
      ++flagged;
      EXPECT_EQ(s.packets_lost, 3U);
      EXPECT_NEAR(s.packets, 73.4, 1.0);  // delivered, with what arrived
    }
  }
  EXPECT_EQ(flagged, 1);
  ASSERT_GE(h.sweeps.size(), 2U);
  EXPECT_TRUE(h.sweeps[1].has_gap());
  EXPECT_EQ(st.sweeps_with_gap, 1U);
}

TEST(Vlp16Sweep, DuplicateAndOutOfOrderPacketsAreDroppedAndCounted) {
  auto packets = test::spin(300, 10.0);
  std::swap(packets[120], packets[121]);
  packets.insert(packets.begin() + 200, packets[199]);
  Harness h;
  h.feed_all(packets);
  const SweepStats& st = h.assembler.stats();
  EXPECT_EQ(st.out_of_order, 1U);
  EXPECT_EQ(st.duplicates, 1U);
  EXPECT_EQ(st.packets_lost, 1U);  // 121 came first, 120 then was too late
  for (const LidarSweep& s : h.sweeps) expect_well_formed(s, 0.0);
}

TEST(Vlp16Sweep, LongSilenceClosesTheSweep) {
  auto first = test::spin(130, 10.0);
  auto later = test::spin(200, 10.0, ReturnMode::Strongest, 1000 + 700'000, 9000.0);
  Harness h;
  h.feed_all(first);
  h.feed_all(later);
  const SweepStats& st = h.assembler.stats();
  EXPECT_EQ(st.long_gaps, 1U);
  ASSERT_GE(h.sweeps.size(), 2U);
  EXPECT_TRUE(h.sweeps[0].has_gap());
  EXPECT_TRUE(h.sweeps[1].has_gap());  // the partial sweep after the silence is flagged too
  EXPECT_EQ(h.sweeps[0].packets_lost, 397U);  // (700 ms - 171.2 ms) / 1.327 ms - 1
}

TEST(Vlp16Sweep, LossAcrossTheCutFlagsBothSweeps) {
  auto packets = test::spin(400, 10.0);
  packets.erase(packets.begin() + 150, packets.begin() + 152);  // 0.199 .. 0.2016 s
  Harness h;
  h.feed_all(packets);
  EXPECT_EQ(h.assembler.stats().packets_lost, 2U);
  ASSERT_GE(h.sweeps.size(), 2U);
  EXPECT_EQ(h.sweeps[0].packets_lost, 2U);
  EXPECT_EQ(h.sweeps[1].packets_lost, 2U);
}

TEST(Vlp16Sweep, DualReturnsStayInTimeOrderAroundTheCut) {
  Harness h({}, {}, ReturnSelection::Both);
  h.feed_all(test::spin(800, 10.0, ReturnMode::Dual));
  ASSERT_GE(h.sweeps.size(), 4U);
  for (const LidarSweep& s : h.sweeps) {
    ASSERT_FALSE(s.points.empty());
    for (const LidarPoint& p : s.points) EXPECT_GE(p.time_offset_s, 0.0f);
    EXPECT_NEAR(s.packets, 151.8, 2.0);  // 1508 packets/s in dual mode
    EXPECT_FALSE(s.has_gap());
  }
  EXPECT_EQ(h.assembler.stats().packets_lost, 0U);
}

TEST(Vlp16Sweep, HourRolloverInsideASweepIsSeamless) {
  const std::uint32_t t0 = kMicrosecondsPerHour - 200'000;  // roll over after 0.2 s
  Harness h;
  h.feed_all(test::spin(400, 10.0, ReturnMode::Strongest, t0));
  EXPECT_EQ(h.assembler.stats().packets_lost, 0U);
  EXPECT_EQ(h.assembler.stats().out_of_order, 0U);
  EXPECT_EQ(h.resolver.rollovers(), 1U);
  ASSERT_EQ(h.sweeps.size(), 4U);
  for (const LidarSweep& s : h.sweeps) expect_well_formed(s, 0.0);
}

TEST(Vlp16Sweep, HostTimeComesFromTheTranslator) {
  const std::int64_t offset = 12'345'678'901LL;
  int calls = 0;
  Harness h({}, [&](std::int64_t sensor_ns, std::int64_t) {
    ++calls;
    return sensor_ns + offset;
  });
  h.feed_all(test::spin(200, 10.0));
  EXPECT_EQ(calls, 200);
  ASSERT_FALSE(h.sweeps.empty());
  for (const LidarSweep& s : h.sweeps) EXPECT_EQ(s.stamp.host_ns - s.stamp.sensor_ns, offset);
}

// The driver decodes packets without the cut straight into the sweep (decode_points); the
// result must equal decoding to returns and assembling them, point for point, bit for bit.
TEST(Vlp16Sweep, DriverDirectPathEqualsDecodeThenAssemble) {
  auto packets = test::spin(800, 10.0, ReturnMode::Strongest, 1000, 12345.0);
  for (std::size_t k = 0; k < packets.size(); k += 7) {  // empty returns here and there
    packets[k].blocks[k % kBlocksPerPacket].distance_2mm.fill(0);
    packets[k].blocks[(k + 5) % kBlocksPerPacket].distance_2mm[k % kChannelsPerBlock] = 0;
  }
  packets[300].return_mode = ReturnMode::Last;
  Harness h;
  h.feed_all(packets);
  std::vector<LidarSweep> direct;
  // The consumer hands each buffer back scribbled over: stale slots must all be overwritten.
  Vlp16Driver* self = nullptr;
  Vlp16Driver driver({}, [&](LidarSweep&& s) {
    direct.push_back(s);
    for (LidarPoint& p : s.points) p = LidarPoint{-1, -1, -1, -1, -1, -1, 255, 255};
    self->recycle(std::move(s.points));
  });
  self = &driver;
  for (const auto& p : packets) {
    const auto bytes = test::encode(p);
    driver.on_datagram(Datagram{bytes, 0, 0, kDataPort});
  }
  ASSERT_EQ(direct.size(), h.sweeps.size());
  ASSERT_GE(direct.size(), 8U);
  for (std::size_t i = 0; i < direct.size(); ++i) {
    EXPECT_EQ(direct[i].stamp.sensor_ns, h.sweeps[i].stamp.sensor_ns);
    EXPECT_EQ(direct[i].packets, h.sweeps[i].packets);
    ASSERT_EQ(direct[i].points.size(), h.sweeps[i].points.size());
    for (std::size_t j = 0; j < direct[i].points.size(); ++j) {
      const LidarPoint& a = direct[i].points[j];
      const LidarPoint& b = h.sweeps[i].points[j];
      ASSERT_TRUE(a.x == b.x && a.y == b.y && a.z == b.z && a.time_offset_s == b.time_offset_s &&
                  a.azimuth_rad == b.azimuth_rad && a.range_m == b.range_m &&
                  a.intensity == b.intensity && a.ring == b.ring)
          << "sweep " << i << " point " << j;
    }
  }
  EXPECT_EQ(driver.stats().decoder.returns, h.decoder.stats().returns);
}

TEST(Vlp16Sweep, FlushDeliversTheSweepInProgress) {
  Harness h;
  h.feed_all(test::spin(100, 10.0));
  const std::size_t before = h.sweeps.size();
  h.assembler.flush();
  EXPECT_EQ(h.sweeps.size(), before + 1);
}

}  // namespace
}  // namespace licd::vlp16
