#include <gtest/gtest.h>

#include <limits>

#include "licd/daemon/sensor_health.hpp"

namespace licd::daemon {
namespace {

constexpr std::int64_t kMs = 1'000'000;

TEST(StreamHealth, SilenceBeyondTheTimeoutIsLostAndRecoveryIsPickedUp) {
  StreamHealth lidar(500 * kMs);
  EXPECT_FALSE(lidar.alive(0));
  EXPECT_EQ(lidar.silence_ns(0), -1);
  for (int i = 0; i < 10; ++i) lidar.seen(i * 100 * kMs);  // 10 Hz sweeps
  EXPECT_EQ(lidar.update(900 * kMs), +1);
  EXPECT_TRUE(lidar.alive(1400 * kMs));   // 0.5 s after the last sweep: still alive
  EXPECT_EQ(lidar.update(1400 * kMs), 0);
  EXPECT_FALSE(lidar.alive(1401 * kMs));  // cable pulled: detected within 0.5 s
  EXPECT_EQ(lidar.update(1401 * kMs), -1);
  EXPECT_EQ(lidar.update(3000 * kMs), 0);
  EXPECT_EQ(lidar.silence_ns(3000 * kMs), 2100 * kMs);
  lidar.seen(3000 * kMs);                 // back, no restart needed
  EXPECT_EQ(lidar.update(3000 * kMs), +1);
  EXPECT_EQ(lidar.outages(), 1u);
  EXPECT_EQ(lidar.count(), 11u);
}

TEST(SensorHealth, StatusFollowsTheEnabledSensors) {
  SensorHealth health(500 * kMs);
  const std::uint8_t enabled = kSensorImu | kSensorLidar;
  health.imu.seen(1000 * kMs);
  health.lidar.seen(1000 * kMs);
  health.camera.seen(0);  // stale, but not enabled
  EXPECT_EQ(health.alive_mask(1100 * kMs), kSensorImu | kSensorLidar);
  EXPECT_EQ(health.status(enabled, 1100 * kMs), TrackingStatus::kTracking);
  health.imu.seen(2000 * kMs);
  EXPECT_EQ(health.status(enabled, 2000 * kMs), TrackingStatus::kDegraded);  // LiDAR silent
  EXPECT_EQ(health.status(enabled, 3000 * kMs), TrackingStatus::kLost);      // IMU silent too
  EXPECT_EQ(health.status(kSensorImu, 2000 * kMs), TrackingStatus::kTracking);
}

// The sensor bits cover a window of filter time, not just the records since the last update.
TEST(ContributingSensors, UpdatesWithinTheWindowCountNoneYetDoesNot) {
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(contributing_sensors(10.0, kNone, kNone, 1.0), kSensorImu);
  // LiDAR updated 0.4 s ago, the camera 1.0 s ago (the window's edge counts).
  EXPECT_EQ(contributing_sensors(10.0, 9.6, 9.0, 1.0), kSensorImu | kSensorLidar | kSensorCamera);
  // Every 400 Hz record between two 10 Hz LiDAR updates has the bit.
  for (int k = 0; k < 40; ++k) EXPECT_TRUE(contributing_sensors(9.6 + k * 0.0025, 9.6, kNone, 1.0) & kSensorLidar);
  // The camera silent for longer than the window: its bit clears, LiDAR's stays.
  EXPECT_EQ(contributing_sensors(10.5, 10.4, 9.0, 1.0), kSensorImu | kSensorLidar);
  // A shorter window from the configuration.
  EXPECT_EQ(contributing_sensors(10.0, 9.6, 9.95, 0.1), kSensorImu | kSensorCamera);
}

}  // namespace
}  // namespace licd::daemon
