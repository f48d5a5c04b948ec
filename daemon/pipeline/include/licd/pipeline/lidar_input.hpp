#pragma once
// VLP-16 datagrams -> Vlp16Driver -> LidarSweep, host time from a ClockTranslator of its own
// (the same sensor-clock model as the IMU path). Used by lic-replay, licd --replay and licd's
// live LiDAR thread alike. The sink sees each sweep once; its point buffer is recycled after.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "licd/core/measurements.hpp"
#include "licd/drivers/recording/recording_reader.hpp"
#include "licd/drivers/vlp16/driver.hpp"

namespace licd::pipeline {

// LiDAR sensor time running backwards: a packet older than the newest (dropped by sweep
// assembly) or a clock step back (assembly restarted). Counted, the latest event described,
// logged (through `log`) at the first event and then at most every 10 s with the count.
// Written by the LiDAR thread, readable from any thread (status).
class LidarTimeMonitor {
 public:
  explicit LidarTimeMonitor(std::function<void(const std::string&)> log = {}) : log_(std::move(log)) {}
  void on_backwards(bool clock_step, std::int64_t arrival_ns);
  std::uint64_t events() const { return events_.load(std::memory_order_relaxed); }
  std::uint64_t clock_steps() const { return clock_steps_.load(std::memory_order_relaxed); }
  std::string last_event() const;

 private:
  static constexpr std::int64_t kLogEveryNs = 10'000'000'000;
  std::function<void(const std::string&)> log_;
  std::atomic<std::uint64_t> events_{0}, clock_steps_{0};
  std::uint64_t logged_events_ = 0;
  std::int64_t last_log_ns_ = 0;
  mutable std::mutex mutex_;
  std::string last_event_;
};

class LidarInput {
 public:
  using SweepSink = std::function<void(LidarSweep&)>;
  // time_monitor (optional, outlives this) hears of sensor time running backwards.
  LidarInput(std::uint16_t data_port, std::uint16_t position_port, SweepSink sink,
             LidarTimeMonitor* time_monitor = nullptr);
  ~LidarInput();
  LidarInput(const LidarInput&) = delete;
  LidarInput& operator=(const LidarInput&) = delete;

  // True when the datagram was a data packet that advanced the stream: accepted into sweep
  // assembly and not a step back of the sensor clock (liveness of the stream: a LiDAR whose
  // time runs backwards contributes nothing and is not alive).
  bool push(const vlp16::Datagram& d);
  bool push(const recording::Event& ev);  // a LidarUdp event
  void finish();                          // end of the stream: the sweep in progress
  std::uint64_t sweeps() const { return sweeps_; }
  std::uint64_t packets_rejected() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  LidarTimeMonitor* time_monitor_;
  std::uint64_t sweeps_ = 0;
};

}  // namespace licd::pipeline
