#include "licd/pipeline/lidar_input.hpp"

#include <utility>

#include "licd/drivers/common/clock_translator.hpp"

namespace licd::pipeline {

struct LidarInput::Impl {
  ClockTranslator clock;
  std::unique_ptr<vlp16::Vlp16Driver> driver;
};

LidarInput::LidarInput(std::uint16_t data_port, std::uint16_t position_port, SweepSink sink)
    : impl_(std::make_unique<Impl>()) {
  vlp16::DriverConfig config;
  config.data_port = data_port;  // the driver tells data from position packets by port
  config.position_port = position_port;
  Impl* impl = impl_.get();
  impl_->driver = std::make_unique<vlp16::Vlp16Driver>(
      config,
      [this, impl, sink = std::move(sink)](LidarSweep&& sweep) {
        ++sweeps_;
        sink(sweep);
        impl->driver->recycle(std::move(sweep.points));
      },
      vlp16::PositionCallback{},
      [impl](std::int64_t sensor_ns, std::int64_t arrival_ns) { return impl->clock.observe(sensor_ns, arrival_ns); });
}

LidarInput::~LidarInput() = default;

bool LidarInput::push(const vlp16::Datagram& d) {
  const std::uint64_t before = impl_->driver->stats().data_packets;
  impl_->driver->on_datagram(d);
  return impl_->driver->stats().data_packets != before;
}

bool LidarInput::push(const recording::Event& ev) {
  vlp16::Datagram d;
  d.payload = std::span<const std::uint8_t>(ev.bytes.data(), ev.bytes.size());
  d.arrival_ns = ev.arrival_ns;
  d.dst_port = ev.dst_port;
  return push(d);
}

void LidarInput::finish() { impl_->driver->finish(); }

std::uint64_t LidarInput::packets_rejected() const { return impl_->driver->stats().data_rejected_total(); }

}  // namespace licd::pipeline
