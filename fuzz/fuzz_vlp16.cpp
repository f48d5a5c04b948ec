// libFuzzer target: VLP-16 datagrams through the whole driver (parse, time, decode, sweeps,
// position packets, NMEA), plus the byte-exact round trip of every accepted data packet.
//
// Input: a sequence of records [port selector][length hi][length lo][payload...]; selector
// % 3 picks the data port, the position port or "unknown" (raw-file classification by size).
#include <array>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>

#include "licd/drivers/vlp16/driver.hpp"

namespace {

using namespace licd::vlp16;

// Every accepted packet re-encodes to its bytes, but for the parser's two normalizations:
// azimuth 36000 (real firmware at the wrap) reads as 0, and a block with an out-of-range
// azimuth is blanked (such packets are not compared).
void check_round_trip(std::span<const std::uint8_t> payload) {
  RawDataPacket raw;
  if (parse_data_packet(payload, raw) != ParseStatus::Ok || raw.rejected_blocks != 0) return;
  std::array<std::uint8_t, kDataPacketSize> expected{};
  std::memcpy(expected.data(), payload.data(), kDataPacketSize);
  constexpr std::size_t kBlockBytes = 100;  // flag (2), azimuth (2), 32 returns x 3
  for (std::size_t b = 0; b < kBlocksPerPacket; ++b) {
    std::uint8_t* azimuth = expected.data() + b * kBlockBytes + 2;
    if ((azimuth[0] | (azimuth[1] << 8)) == 36000) azimuth[0] = azimuth[1] = 0;
  }
  std::array<std::uint8_t, kDataPacketSize> again{};
  encode_data_packet(raw, again);
  if (std::memcmp(again.data(), expected.data(), kDataPacketSize) != 0) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::size_t points = 0;
  DriverConfig config;
  config.sweep.reserve_points = 1024;
  constexpr float kMaxOffsetS = 0.5f + 0.0014f;
  config.sweep.max_sweep_s = 0.5;
  config.decoder.on_warning = [](const std::string&) {};
  config.decoder.dual_selection = static_cast<ReturnSelection>(size % 4);
  Vlp16Driver driver(
      config, [&](licd::LidarSweep&& s) {
        // Placed in time: finite, >= 0, within max_sweep_s plus one packet's firings.
        for (const auto& p : s.points) {
          if (!(p.time_offset_s >= 0.0f) || !(p.time_offset_s <= kMaxOffsetS) || p.ring >= kLasers) {
            std::abort();
          }
        }
        points += s.points.size();
      },
      [](const PositionMeasurement&) {});
  std::size_t i = 0;
  while (i + 3 <= size) {
    const std::uint8_t selector = data[i];
    const std::size_t len = ((static_cast<std::size_t>(data[i + 1]) << 8) | data[i + 2]) % 1400;
    i += 3;
    const std::size_t n = std::min(len, size - i);
    const std::span<const std::uint8_t> payload(data + i, n);
    i += n;
    const std::uint16_t port = selector % 3 == 0   ? kDataPort
                               : selector % 3 == 1 ? kPositionPort
                                                   : std::uint16_t{0};
    check_round_trip(payload);
    driver.on_datagram(Datagram{payload, static_cast<std::int64_t>(i) * 1000, 0, port});
  }
  driver.finish();
  const DriverStats st = driver.stats();
  if (st.decoder.returns < points) std::abort();  // sweeps hold only decoded returns
  return 0;
}
