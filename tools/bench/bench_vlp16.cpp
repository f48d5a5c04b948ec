// VLP-16 packet -> points throughput. Goal: >= 1000 x the sensor's 754 packets/s on one core
// (754,000 packets/s, i.e. <= 1.326 us per packet of 384 returns), with no heap allocation
// per packet in steady state. Measured (2.6 GHz Xeon, 2 shared vCPUs, loaded, medians of 9,
// CPU time): parse+decode 1.11 us (1190x, was 1.30), dual 1.79 us, whole driver to sweep
// points 1.54 us (860x, was 1.86); 0 allocations per packet on both paths.
#include <benchmark/benchmark.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <vector>

#include "licd/drivers/vlp16/driver.hpp"

// Counting global operator new: the benchmarks report heap allocations per packet.
namespace {
std::atomic<std::uint64_t> g_allocations{0};
}  // namespace
// Replacing both sides with malloc/free is consistent; GCC's check sees only the inlined free.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace {

void report_allocations(benchmark::State& state, std::uint64_t before) {
  state.counters["allocs_per_packet"] =
      static_cast<double>(g_allocations.load() - before) / static_cast<double>(state.iterations());
}

using namespace licd::vlp16;

// A 10 Hz sensor seeing something at every firing (the worst case: 384 returns per packet).
std::vector<std::array<std::uint8_t, kDataPacketSize>> make_stream(int n, ReturnMode mode) {
  std::vector<std::array<std::uint8_t, kDataPacketSize>> out(static_cast<std::size_t>(n));
  const double period = packet_period_us(mode);
  for (int k = 0; k < n; ++k) {
    RawDataPacket p;
    p.return_mode = mode;
    p.timestamp_us = static_cast<std::uint32_t>(std::llround(1000 + k * period));
    for (int b = 0; b < kBlocksPerPacket; ++b) {
      auto& block = p.blocks[static_cast<std::size_t>(b)];
      const double t = k * period + firing_offset_us(mode, b, 0);
      block.azimuth_cdeg = static_cast<std::uint16_t>(std::llround(t * 0.36) % 36000);
      for (int c = 0; c < kChannelsPerBlock; ++c) {
        block.distance_2mm[static_cast<std::size_t>(c)] = static_cast<std::uint16_t>(1000 + 37 * c + k % 100);
        block.reflectivity[static_cast<std::size_t>(c)] = static_cast<std::uint8_t>(c + b);
      }
    }
    encode_data_packet(p, out[static_cast<std::size_t>(k)]);
  }
  return out;
}

// Parse + decode to Cartesian points with time and azimuth: the "packet to points" rate.
void BM_ParseAndDecode(benchmark::State& state) {
  const auto stream = make_stream(754, static_cast<ReturnMode>(state.range(0)));
  PacketDecoder decoder;
  RawDataPacket raw;
  DecodedPacket decoded;
  std::size_t i = 0;
  const std::uint64_t allocations_before = g_allocations.load();
  for (auto _ : state) {
    const auto& bytes = stream[i++ % stream.size()];
    if (parse_data_packet(bytes, raw) == ParseStatus::Ok) decoder.decode(raw, decoded);
    benchmark::DoNotOptimize(decoded.returns[decoded.count - 1].z);
  }
  report_allocations(state, allocations_before);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.counters["packets_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["x_sensor_rate"] = benchmark::Counter(
      static_cast<double>(state.iterations()) / 754.0, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ParseAndDecode)
    ->Arg(static_cast<int>(ReturnMode::Strongest))
    ->Arg(static_cast<int>(ReturnMode::Dual));

// The whole driver: datagram -> parse -> time -> decode -> sweep assembly (LidarPoints). The
// consumer hands each sweep's buffer back (Vlp16Driver::recycle), as the daemon does; a
// warm-up sizes the buffers, then steady state is measured.
// Moves every packet of the stream on by its duration, in place, so time keeps going forward.
void advance_stream(std::vector<std::array<std::uint8_t, kDataPacketSize>>& stream) {
  const auto duration_us = static_cast<std::uint32_t>(
      std::llround(static_cast<double>(stream.size()) * packet_period_us(ReturnMode::Strongest)));
  for (auto& bytes : stream) {
    std::uint32_t t = 0;
    for (int b = 0; b < 4; ++b) t |= static_cast<std::uint32_t>(bytes[1200 + static_cast<std::size_t>(b)]) << (8 * b);
    t = (t + duration_us) % kMicrosecondsPerHour;
    for (int b = 0; b < 4; ++b) bytes[1200 + static_cast<std::size_t>(b)] = static_cast<std::uint8_t>(t >> (8 * b));
  }
}

void BM_DriverToSweeps(benchmark::State& state) {
  auto stream = make_stream(754 * 4, ReturnMode::Strongest);
  std::size_t points = 0;
  Vlp16Driver* self = nullptr;
  Vlp16Driver driver({}, [&](licd::LidarSweep&& s) {
    points += s.points.size();
    self->recycle(std::move(s.points));
  });
  self = &driver;
  // Warm-up: two passes, so that the wrap (its sweep is a little longer) has sized the buffers.
  for (int pass = 0; pass < 2; ++pass) {
    for (const auto& bytes : stream) driver.on_datagram(Datagram{bytes, 0, 0, kDataPort});
    advance_stream(stream);
  }
  const std::uint64_t allocations_before = g_allocations.load();
  std::uint64_t paused_allocations = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    // The datagram points into the stream, as a UDP source's into its receive buffer.
    driver.on_datagram(Datagram{stream[i], 0, 0, kDataPort});
    if (++i == stream.size()) {
      const std::uint64_t before_pause = g_allocations.load();
      state.PauseTiming();
      advance_stream(stream);
      i = 0;
      state.ResumeTiming();
      paused_allocations += g_allocations.load() - before_pause;  // the timer's, not ours
    }
  }
  const DriverStats st = driver.stats();
  if (st.sweep.out_of_order + st.sweep.overlapping + st.sweep.duplicates > 0) {
    state.SkipWithError("stream time did not move forward");
  }
  benchmark::DoNotOptimize(points);
  report_allocations(state, allocations_before + paused_allocations);
  state.counters["packets_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["x_sensor_rate"] = benchmark::Counter(
      static_cast<double>(state.iterations()) / 754.0, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DriverToSweeps);

}  // namespace

BENCHMARK_MAIN();
