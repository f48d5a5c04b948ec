#pragma once
// Liveness of each sensor stream: the driver thread calls seen() for every measurement (or
// packet); the estimator loop or status reader asks alive(now). A stream that stays silent for
// longer than the timeout (status.sensor_timeout_s, 0.5 s by default) is reported lost, and is
// alive again with its next measurement, without a restart. Only CLOCK_MONOTONIC times enter,
// so wall-clock steps change nothing. Lock free; readable from any thread.
#include <atomic>
#include <cstdint>

#include "licd/daemon/pose_record.hpp"

namespace licd::daemon {

class StreamHealth {
 public:
  explicit StreamHealth(std::int64_t timeout_ns) : timeout_ns_(timeout_ns) {}

  void seen(std::int64_t now_ns) {
    last_ns_.store(now_ns, std::memory_order_release);
    count_.fetch_add(1, std::memory_order_relaxed);
  }
  bool alive(std::int64_t now_ns) const {
    const std::int64_t last = last_ns_.load(std::memory_order_acquire);
    return last != kNever && now_ns - last <= timeout_ns_;
  }
  // Silence so far (ns), or -1 before the first measurement.
  std::int64_t silence_ns(std::int64_t now_ns) const {
    const std::int64_t last = last_ns_.load(std::memory_order_acquire);
    return last == kNever ? -1 : now_ns - last;
  }
  std::uint64_t count() const { return count_.load(std::memory_order_relaxed); }

  // Call periodically (e.g. from the estimator loop): returns +1 when the stream just came
  // back, -1 when it just went silent, 0 otherwise; counts the outages.
  int update(std::int64_t now_ns) {
    const bool now_alive = alive(now_ns);
    const bool was_alive = was_alive_.exchange(now_alive, std::memory_order_acq_rel);
    if (now_alive == was_alive) return 0;
    if (!now_alive) outages_.fetch_add(1, std::memory_order_relaxed);
    return now_alive ? +1 : -1;
  }
  std::uint64_t outages() const { return outages_.load(std::memory_order_relaxed); }

 private:
  static constexpr std::int64_t kNever = INT64_MIN;
  const std::int64_t timeout_ns_;
  std::atomic<std::int64_t> last_ns_{kNever};
  std::atomic<std::uint64_t> count_{0};
  std::atomic<bool> was_alive_{false};
  std::atomic<std::uint64_t> outages_{0};
};

// The SensorBit mask of an estimate at filter time t (s): the IMU always (it propagates every
// pose), LiDAR / camera when their latest filter update (filter time, s; -inf: none yet) is at
// most window_s older than t. A window, not "since the previous record": at 400 Hz poses and
// 10-20 Hz updates the latter would clear the bits in nearly every record.
inline std::uint8_t contributing_sensors(double t, double lidar_update_t, double camera_update_t, double window_s) {
  auto recent = [&](double update_t) { return t - update_t <= window_s; };
  return static_cast<std::uint8_t>(kSensorImu | (recent(lidar_update_t) ? kSensorLidar : 0) |
                                   (recent(camera_update_t) ? kSensorCamera : 0));
}

// The three streams of the daemon and the status they imply.
struct SensorHealth {
  explicit SensorHealth(std::int64_t timeout_ns) : imu(timeout_ns), lidar(timeout_ns), camera(timeout_ns) {}

  // SensorBit mask of the streams alive at now_ns.
  std::uint8_t alive_mask(std::int64_t now_ns) const {
    return static_cast<std::uint8_t>((imu.alive(now_ns) ? kSensorImu : 0) |
                                     (lidar.alive(now_ns) ? kSensorLidar : 0) |
                                     (camera.alive(now_ns) ? kSensorCamera : 0));
  }
  // Tracking status once the estimator tracks: lost without the IMU (nothing propagates),
  // degraded when any enabled sensor is silent, tracking otherwise.
  TrackingStatus status(std::uint8_t enabled_mask, std::int64_t now_ns) const {
    const std::uint8_t alive = alive_mask(now_ns);
    if ((enabled_mask & kSensorImu) && !(alive & kSensorImu)) return TrackingStatus::kLost;
    return (alive & enabled_mask) == enabled_mask ? TrackingStatus::kTracking : TrackingStatus::kDegraded;
  }

  StreamHealth imu, lidar, camera;
};

}  // namespace licd::daemon
