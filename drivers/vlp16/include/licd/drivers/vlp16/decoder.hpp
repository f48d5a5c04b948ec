#pragma once
// VLP-16 data packet -> returns with exact time, interpolated azimuth and Cartesian point.
// Works in a caller-owned fixed buffer: no heap allocation per packet.
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "licd/core/measurements.hpp"
#include "licd/drivers/vlp16/wire.hpp"

namespace licd::vlp16 {

// Which returns of a dual-return block pair to keep (single-return packets keep everything).
enum class ReturnSelection {
  Strongest,  // per laser firing, the return with the higher reflectivity
  Last,       // the last return (even blocks)
  Both,       // both returns, the second only when it differs from the first
  All,        // every block as sent, duplicates included (inspection)
};
bool parse_return_selection(const std::string& text, ReturnSelection& out);

inline constexpr int kMaxBlockAzimuthGapCdeg = 300;  // 3 deg per 110.592 us: 75 Hz

struct DecoderConfig {
  std::optional<Model> model;  // configured model; wins over the product id byte
  ReturnSelection dual_selection = ReturnSelection::Both;
  // Azimuth advance between blocks above this is not a spinning sensor (20 Hz gives ~80
  // ticks per 110.592 us); such blocks are decoded without interpolation and counted.
  int max_block_azimuth_gap_cdeg = 300;  // clamped to [0, kMaxBlockAzimuthGapCdeg]
  // Called once with a human-readable warning (model mismatch). Empty: spdlog::warn.
  std::function<void(const std::string&)> on_warning;
};

struct DecodedReturn {
  double x = 0, y = 0, z = 0;  // m, LiDAR frame L (x forward, y left, z up)
  double azimuth_deg = 0;      // interpolated azimuth, [0, 360), clockwise seen from above
  double distance_m = 0;
  // The firing (contiguous, so the decoder copies them from its table in one move).
  std::int32_t time_offset_ns = 0;  // firing time minus the packet timestamp (exact: the
                                    // firing grid is whole nanoseconds)
  std::uint8_t block = 0;
  std::uint8_t channel = 0;  // 0..31 within the block
  std::uint8_t laser = 0;    // channel % 16
  std::uint8_t ring = 0;     // 0 = lowest beam
  std::uint8_t reflectivity = 0;
  bool last_return = false;  // from a last-return block (dual mode) or a last-return packet

  double time_offset_us() const { return time_offset_ns * 1e-3; }
};

// Every return of block b has an azimuth in [azimuth_deg[b], + advance_deg[b]] (before
// wrapping at 360): lets sweep assembly rule out a cut without looking at returns.
struct BlockBounds {
  std::array<double, kBlocksPerPacket> azimuth_deg{}, advance_deg{};
};

// The one conversion of a return to a sweep point (sweep assembly and decode_points).
inline void fill_lidar_point(LidarPoint& p, double x, double y, double z,
                             std::int64_t time_from_stamp_ns, double azimuth_deg,
                             double distance_m, std::uint8_t reflectivity, std::uint8_t ring) {
  constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;
  p.x = static_cast<float>(x);
  p.y = static_cast<float>(y);
  p.z = static_cast<float>(z);
  p.time_offset_s = static_cast<float>(static_cast<double>(time_from_stamp_ns) * 1e-9);
  p.azimuth_rad = static_cast<float>(azimuth_deg * kRadPerDeg);
  p.range_m = static_cast<float>(distance_m);
  p.intensity = reflectivity;
  p.ring = ring;
}

// What decode_points appended: the count and the last (latest) return.
struct AppendedPoints {
  std::size_t count = 0;
  std::int32_t last_time_offset_ns = 0;
  double last_azimuth_deg = 0;
};

struct DecodedPacket {
  std::uint32_t timestamp_us = 0;
  ReturnMode return_mode = ReturnMode::Strongest;
  std::uint8_t product_id = 0;
  Model model = Model::Vlp16;
  std::size_t count = 0;
  std::array<DecodedReturn, kReturnsPerPacket> returns{};
  BlockBounds bounds;

  std::span<const DecodedReturn> view() const { return {returns.data(), count}; }
};

struct DecoderStats {
  std::uint64_t packets = 0;
  std::uint64_t returns = 0;                   // returns emitted (after selection)
  std::uint64_t product_mismatch_packets = 0;  // product id unknown or not the configured model
  std::uint64_t azimuth_gap_anomalies = 0;     // blocks decoded without interpolation
  std::uint64_t rejected_blocks = 0;  // blocks with an azimuth > 36000: no returns, rest decoded
};

class PacketDecoder {
 public:
  explicit PacketDecoder(DecoderConfig config = {});

  void decode(const RawDataPacket& packet, DecodedPacket& out);
  // The block bounds decode() reports, without decoding (anomalies are counted by decoding).
  void block_bounds(const RawDataPacket& packet, BlockBounds& out) const;
  // Single- and last-return packets only: writes the returns straight into a sweep's slots
  // (room for kReturnsPerPacket), with time_offset_s = (time_base_ns + firing offset) * 1e-9;
  // same points as decode() gives.
  AppendedPoints decode_points(const RawDataPacket& packet, std::int64_t time_base_ns,
                               LidarPoint* out);
  const DecoderStats& stats() const { return stats_; }

 private:
  // Per-channel geometry (structure of arrays, so the per-block math vectorizes).
  struct ChannelTable {
    std::array<double, kChannelsPerBlock> cos_elevation, sin_elevation, vertical_offset_m;
    std::array<std::uint8_t, kChannelsPerBlock> ring;
  };
  // cos/sin of each channel's in-block azimuth advance, for one block advance in ticks.
  struct AdvanceRotation {
    std::array<double, kChannelsPerBlock> cos_d, sin_d;
  };

  Model resolve_model(std::uint8_t product_id);
  int block_gap_cdeg(const RawDataPacket& packet, int block, int step, int& last_gap) const;
  template <class Sink>
  void decode_blocks(const RawDataPacket& packet, Model model, Sink& sink, BlockBounds* bounds);
  void set_bounds(const RawDataPacket& packet, int block, int gap_cdeg, BlockBounds& out) const;
  bool keep_return(const RawDataPacket& packet, int block, int channel) const;
  template <class Sink>
  void decode_block(const RawDataPacket& packet, int block, int gap_cdeg,
                    const ChannelTable& table, double cos0, double sin0, Sink& sink) const;
  void warn_once(const std::string& message);

  DecoderConfig config_;
  std::array<ChannelTable, 2> channels_{};  // per Model
  std::array<double, kChannelsPerBlock> block_fraction_{};  // firing time / block period
  // A return's firing fields by [dual][block * 32 + channel], laid out as in DecodedReturn.
  struct Firing {
    std::int32_t time_offset_ns;
    std::uint8_t block, channel, laser, ring;
  };
  std::array<std::array<Firing, kReturnsPerPacket>, 2> firings_{};
  static const std::vector<AdvanceRotation>& advance_rotations(
      const std::array<double, kChannelsPerBlock>& block_fraction);
  const std::vector<AdvanceRotation>* advance_rotation_ = nullptr;  // index: block advance
  DecoderStats stats_;
  bool warned_ = false;
};

}  // namespace licd::vlp16
