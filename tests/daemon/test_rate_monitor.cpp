// The IMU's delivered rate against the configured rate_hz: 100 Hz delivered with 400 Hz
// configured is reported once, and once more when the rate is back.
#include <gtest/gtest.h>

#include <cmath>

#include "licd/daemon/rate_monitor.hpp"

namespace licd::daemon {
namespace {

constexpr std::int64_t kS = 1'000'000'000;

// Feeds samples at hz from t0 for duration_s; returns the changes reported, in order.
std::vector<RateMonitor::Change> feed(RateMonitor& m, double hz, std::int64_t& t_ns, double duration_s) {
  std::vector<RateMonitor::Change> changes;
  const auto n = static_cast<int>(std::lround(hz * duration_s));
  for (int i = 0; i < n; ++i) {
    t_ns += static_cast<std::int64_t>(std::llround(1e9 / hz));
    const auto c = m.observe(t_ns);
    if (c != RateMonitor::Change::kNone) changes.push_back(c);
  }
  return changes;
}

TEST(RateMonitor, AQuarterOfTheConfiguredRateIsReportedOnceAndItsRecoveryToo) {
  RateMonitor m(400.0);
  EXPECT_TRUE(std::isnan(m.measured_hz()));
  std::int64_t t = 5 * kS;
  EXPECT_TRUE(feed(m, 400.0, t, 3.0).empty());
  EXPECT_NEAR(m.measured_hz(), 400.0, 1.0);
  EXPECT_FALSE(m.mismatch());

  const auto slow = feed(m, 100.0, t, 5.0);
  ASSERT_EQ(slow.size(), 1u);
  EXPECT_EQ(slow[0], RateMonitor::Change::kMismatch);
  EXPECT_TRUE(m.mismatch());
  EXPECT_NEAR(m.measured_hz(), 100.0, 1.0);
  const std::string text = m.describe("imu", RateMonitor::Change::kMismatch);
  EXPECT_NE(text.find("configured rate_hz 400 but 100.0 Hz arrive"), std::string::npos) << text;

  const auto back = feed(m, 400.0, t, 3.0);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0], RateMonitor::Change::kRecovered);
  EXPECT_FALSE(m.mismatch());
  EXPECT_EQ(m.mismatches(), 1u);
}

TEST(RateMonitor, SmallDeviationsGapsAndStepsBackAreNoMismatch) {
  RateMonitor m(400.0);
  std::int64_t t = 0;
  EXPECT_TRUE(feed(m, 390.0, t, 3.0).empty());  // 2.5 % off: within the 10 % tolerance
  t += 10 * kS;                                  // an outage is not a rate
  EXPECT_TRUE(feed(m, 400.0, t, 2.0).empty());
  t -= 30 * kS;                                  // sensor time stepped back: window restarts
  EXPECT_TRUE(feed(m, 400.0, t, 2.0).empty());
  EXPECT_EQ(m.mismatches(), 0u);
  EXPECT_NEAR(m.measured_hz(), 400.0, 1.0);
}

}  // namespace
}  // namespace licd::daemon
