#pragma once
// Xsens serial bytes -> ImuSample, host time from a ClockTranslator (sensor clock -> host
// monotonic base). The IMU front of lic-replay and licd --replay.
#include <cstdint>
#include <functional>
#include <span>

#include "licd/core/measurements.hpp"
#include "licd/drivers/common/clock_translator.hpp"
#include "licd/drivers/xsens/stream_decoder.hpp"

namespace licd::pipeline {

class ImuInput {
 public:
  using SampleSink = std::function<void(const ImuSample&)>;
  ImuInput();
  ImuInput(const ImuInput&) = delete;
  ImuInput& operator=(const ImuInput&) = delete;
  void push(std::span<const std::uint8_t> bytes, std::int64_t arrival_ns, const SampleSink& sink);

 private:
  ClockTranslator clock_;
  xsens::XsensStreamDecoder decoder_;
};

}  // namespace licd::pipeline
