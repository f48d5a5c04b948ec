#include "licd/pipeline/lidar_input.hpp"

#include <cstdio>
#include <utility>

#include "licd/drivers/common/clock_translator.hpp"

namespace licd::pipeline {

void LidarTimeMonitor::on_backwards(bool clock_step, std::int64_t arrival_ns) {
  const std::uint64_t n = events_.fetch_add(1, std::memory_order_relaxed) + 1;
  if (clock_step) clock_steps_.fetch_add(1, std::memory_order_relaxed);
  char text[160];
  std::snprintf(text, sizeof text, "%s at arrival %.3f s (event %llu)",
                clock_step ? "sensor clock stepped back more than 0.2 s: sweep restarted"
                           : "packet older than the newest: dropped",
                static_cast<double>(arrival_ns) * 1e-9, static_cast<unsigned long long>(n));
  {
    std::lock_guard lock(mutex_);
    last_event_ = text;
  }
  if (logged_events_ != 0 && arrival_ns - last_log_ns_ < kLogEveryNs) return;
  if (log_) {
    log_(std::string("lidar: sensor time runs backwards: ") + text + " (" + std::to_string(n) +
         " such packets so far; the LiDAR contributes nothing while it lasts)");
  }
  logged_events_ = n;
  last_log_ns_ = arrival_ns;
}

std::string LidarTimeMonitor::last_event() const {
  std::lock_guard lock(mutex_);
  return last_event_;
}

struct LidarInput::Impl {
  ClockTranslator clock;
  std::unique_ptr<vlp16::Vlp16Driver> driver;
};

LidarInput::LidarInput(std::uint16_t data_port, std::uint16_t position_port, SweepSink sink,
                       LidarTimeMonitor* time_monitor)
    : impl_(std::make_unique<Impl>()), time_monitor_(time_monitor) {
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
  const vlp16::DriverStats before = impl_->driver->stats();
  impl_->driver->on_datagram(d);
  const vlp16::DriverStats after = impl_->driver->stats();
  const bool stepped_back = after.sweep.clock_steps != before.sweep.clock_steps;
  const bool older = after.sweep.out_of_order != before.sweep.out_of_order;
  if ((stepped_back || older) && time_monitor_ != nullptr) time_monitor_->on_backwards(stepped_back, d.arrival_ns);
  return after.sweep.packets != before.sweep.packets && !stepped_back;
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
