#pragma once
// VLP-16 datagrams -> Vlp16Driver -> LidarSweep, host time from a ClockTranslator of its own
// (the same sensor-clock model as the IMU path). Used by lic-replay, licd --replay and licd's
// live LiDAR thread alike. The sink sees each sweep once; its point buffer is recycled after.
#include <cstdint>
#include <functional>
#include <memory>

#include "licd/core/measurements.hpp"
#include "licd/drivers/recording/recording_reader.hpp"
#include "licd/drivers/vlp16/driver.hpp"

namespace licd::pipeline {

class LidarInput {
 public:
  using SweepSink = std::function<void(LidarSweep&)>;
  LidarInput(std::uint16_t data_port, std::uint16_t position_port, SweepSink sink);
  ~LidarInput();
  LidarInput(const LidarInput&) = delete;
  LidarInput& operator=(const LidarInput&) = delete;

  // True when the datagram was an accepted data packet (liveness of the stream).
  bool push(const vlp16::Datagram& d);
  bool push(const recording::Event& ev);  // a LidarUdp event
  void finish();                          // end of the stream: the sweep in progress
  std::uint64_t sweeps() const { return sweeps_; }
  std::uint64_t packets_rejected() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::uint64_t sweeps_ = 0;
};

}  // namespace licd::pipeline
