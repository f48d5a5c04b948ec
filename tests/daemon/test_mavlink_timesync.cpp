// TimesyncEstimator on simulated exchanges: an autopilot clock with an offset and a skew,
// random (and asymmetric) link delays, late answers and outliers.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "licd/daemon/mavlink_timesync.hpp"

using namespace licd::daemon;

namespace {

struct SimulatedLink {
  double offset_ns;      // autopilot - licd at t = 0
  double skew;           // autopilot clock rate - 1
  std::mt19937 rng{7};
  std::int64_t autopilot_at(std::int64_t licd_ns) const {
    return static_cast<std::int64_t>(static_cast<double>(licd_ns) * (1 + skew) + offset_ns);
  }
  double true_offset(std::int64_t licd_ns) const { return static_cast<double>(autopilot_at(licd_ns) - licd_ns); }
  // One exchange started at licd time t: up and down delays drawn from [lo, hi] us.
  bool exchange(TimesyncEstimator& e, std::int64_t t, double lo_us, double hi_us) {
    std::uniform_real_distribution<double> d(lo_us * 1e3, hi_us * 1e3);
    const auto up = static_cast<std::int64_t>(d(rng)), down = static_cast<std::int64_t>(d(rng));
    return e.add(t, autopilot_at(t + up), t + up + down);
  }
};

}  // namespace

TEST(Timesync, OffsetOfASymmetricLinkIsFoundWithinTheRoundTripBound) {
  SimulatedLink link{123'456'789'000.0, 0.0};
  TimesyncEstimator e;
  std::int64_t t = 5'000'000'000;
  for (int i = 0; i < 40; ++i, t += 250'000'000) link.exchange(e, t, 200, 400);
  ASSERT_TRUE(e.estimate().valid);
  // Each answer's error is at most (up - down) / 2 <= 100 us; the fit averages them.
  EXPECT_NEAR(e.estimate().offset_ns, link.true_offset(t), 50'000);
  EXPECT_GT(e.estimate().uncertainty_ns, 0);
  EXPECT_LT(e.estimate().uncertainty_ns, 100'000);
  EXPECT_NEAR(e.estimate().asymmetry_bound_ns, 200'000, 20'000);  // min rtt / 2 ~ (200 + 200) / 2 us
}

TEST(Timesync, SkewIsEstimatedAndExtrapolated) {
  SimulatedLink link{-2'000'000'000.0, 50e-6};  // 50 ppm: 0.5 ms drift over 10 s
  TimesyncEstimator e;
  std::int64_t t = 1'000'000'000;
  for (int i = 0; i < 32; ++i, t += 250'000'000) link.exchange(e, t, 50, 60);
  ASSERT_TRUE(e.estimate().valid);
  EXPECT_NEAR(e.estimate().skew * 1e6, 50.0, 5.0);
  const std::int64_t later = t + 2'000'000'000;  // 2 s past the last sample
  EXPECT_NEAR(static_cast<double>(e.to_autopilot_ns(later)), static_cast<double>(link.autopilot_at(later)), 50'000);
}

TEST(Timesync, LateAnswersAndOutliersAreRejected) {
  SimulatedLink link{1e9, 0.0};
  TimesyncEstimator e;
  std::int64_t t = 1'000'000'000;
  for (int i = 0; i < 10; ++i, t += 100'000'000) link.exchange(e, t, 100, 150);
  // An answer after 30 ms (rtt above 10 ms): rejected; one 3 ms off with a 1 ms round trip
  // (impossible for a true clock reading: the responder stamped it late): an outlier.
  EXPECT_FALSE(e.add(t, link.autopilot_at(t + 15'000'000), t + 30'000'000));
  EXPECT_FALSE(e.add(t, link.autopilot_at(t + 500'000) + 3'000'000, t + 1'000'000));
  // A very asymmetric but possible one (5 ms up, 0.1 ms down) is used, with little weight.
  EXPECT_TRUE(e.add(t, link.autopilot_at(t + 5'000'000), t + 5'100'000));
  EXPECT_EQ(e.counters().rejected_rtt, 1u);
  EXPECT_EQ(e.counters().rejected_outlier, 1u);
  EXPECT_NEAR(e.estimate().offset_ns, link.true_offset(t), 30'000);
  EXPECT_FALSE(e.add(t + 10, 5, t + 5));  // an answer before its request: impossible, rejected
}

TEST(Timesync, AClockJumpRestartsTheEstimate) {
  SimulatedLink link{100e9, 0.0};
  TimesyncEstimator e;
  std::int64_t t = 1'000'000'000;
  for (int i = 0; i < 10; ++i, t += 100'000'000) link.exchange(e, t, 100, 150);
  link.offset_ns -= 99e9;  // the autopilot rebooted: its clock restarted near 0
  for (int i = 0; i < 12; ++i, t += 100'000'000) link.exchange(e, t, 100, 150);
  EXPECT_EQ(e.counters().restarts, 1u);
  EXPECT_NEAR(e.estimate().offset_ns, link.true_offset(t), 30'000);
}

TEST(Timesync, NoEstimateMeansIdentity) {
  TimesyncEstimator e;
  EXPECT_FALSE(e.estimate().valid);
  EXPECT_EQ(e.to_autopilot_ns(12345), 12345);
}
