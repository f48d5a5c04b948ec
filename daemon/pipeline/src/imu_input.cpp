#include "licd/pipeline/imu_input.hpp"

namespace licd::pipeline {

ImuInput::ImuInput()
    : decoder_([this](std::int64_t sensor_ns, std::int64_t arrival_ns) { return clock_.observe(sensor_ns, arrival_ns); }) {}

void ImuInput::push(std::span<const std::uint8_t> bytes, std::int64_t arrival_ns, const SampleSink& sink) {
  decoder_.push(bytes, arrival_ns, [&sink](const xsens::MtData2Packet&, const std::optional<ImuSample>& s) {
    if (s) sink(*s);
  });
}

}  // namespace licd::pipeline
