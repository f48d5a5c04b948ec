#include "licd/drivers/vlp16/decoder.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <spdlog/spdlog.h>

namespace licd::vlp16 {
namespace {

constexpr double kRadPerTick = std::numbers::pi / 18000.0;
constexpr int kMaxRotatedAdvance = 300;  // 3 deg: the series below stays exact to ~1e-11

// sin and cos of the small in-block azimuth advance (< ~3 deg): a 5th/4th order series is
// exact to ~1e-9 rad and far cheaper than libm per return.
void small_angle_sincos(double a, double& s, double& c) {
  const double a2 = a * a;
  constexpr double k6 = 1.0 / 6.0, k20 = 1.0 / 20.0, k12 = 1.0 / 12.0;  // no divisions
  s = a * (1.0 - a2 * k6 * (1.0 - a2 * k20));
  c = 1.0 - a2 * 0.5 * (1.0 - a2 * k12);
}

// sin/cos of a block azimuth: rotated on from the previous block by the small advance (libm
// per block would cost as much as the rest of the packet), computed afresh after a jump.
// Forward azimuth difference in ticks, [0, 36000), for azimuths in [0, 36000).
int forward_ticks(int from, int to) {
  const int d = to - from;
  return d < 0 ? d + kAzimuthTicksPerTurn : d;
}

void block_sincos(int azimuth_cdeg, int& previous_cdeg, double& c, double& s) {
  const int advance = forward_ticks(previous_cdeg, azimuth_cdeg);
  if (previous_cdeg < 0 || advance > kMaxRotatedAdvance) {
    const double a = azimuth_cdeg * kRadPerTick;
    c = std::cos(a);
    s = std::sin(a);
  } else if (advance != 0) {
    double ds = 0, dc = 1;
    small_angle_sincos(advance * kRadPerTick, ds, dc);
    const double c1 = c * dc - s * ds;
    s = s * dc + c * ds;
    c = c1;
  }
  previous_cdeg = azimuth_cdeg;
}

// Pass 1 of a block, branch-free over all 32 channels: point and azimuth per channel. Cloned
// for AVX2 (4 doubles per operation instead of SSE2's 2) and picked at load time; no FMA, so
// every clone gives bit-identical results.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define LICD_VLP16_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define LICD_VLP16_CLONES
#endif
struct BlockPoints {
  alignas(32) std::array<double, kChannelsPerBlock> x, y, z, d, azimuth;
};
struct BlockGeometry {
  const double* __restrict cos_elevation;
  const double* __restrict sin_elevation;
  const double* __restrict vertical_offset_m;
  const double* __restrict cos_d;  // of each channel's azimuth advance within the block
  const double* __restrict sin_d;
  const double* __restrict block_fraction;
};
LICD_VLP16_CLONES void block_points(const std::uint16_t* __restrict distance_2mm,
                                    const BlockGeometry& g, double cos0, double sin0,
                                    double azimuth0_deg, double gap_deg,
                                    BlockPoints& __restrict out) {
  for (std::size_t c = 0; c < kChannelsPerBlock; ++c) {
    const double cos_a = cos0 * g.cos_d[c] - sin0 * g.sin_d[c];  // cos(alpha0 + delta)
    const double sin_a = sin0 * g.cos_d[c] + cos0 * g.sin_d[c];  // sin(alpha0 + delta)
    const double d = distance_2mm[c] * kDistanceUnitM;
    const double xy = d * g.cos_elevation[c];
    out.d[c] = d;
    out.x[c] = xy * cos_a;
    out.y[c] = -xy * sin_a;
    out.z[c] = d * g.sin_elevation[c] + g.vertical_offset_m[c];
    out.azimuth[c] = azimuth0_deg + gap_deg * g.block_fraction[c];  // wrapped in pass 2
  }
}

}  // namespace

// The table is the same for every decoder: built once (thread-safe static), 150 KB.
const std::vector<PacketDecoder::AdvanceRotation>& PacketDecoder::advance_rotations(
    const std::array<double, kChannelsPerBlock>& block_fraction) {
  static const std::vector<AdvanceRotation> table = [&] {
    std::vector<AdvanceRotation> t(kMaxBlockAzimuthGapCdeg + 1);
    for (std::size_t gap = 0; gap < t.size(); ++gap) {
      for (std::size_t c = 0; c < kChannelsPerBlock; ++c) {
        const double d = static_cast<double>(gap) * kRadPerTick * block_fraction[c];
        t[gap].cos_d[c] = std::cos(d);
        t[gap].sin_d[c] = std::sin(d);
      }
    }
    return t;
  }();
  return table;
}

bool parse_return_selection(const std::string& text, ReturnSelection& out) {
  if (text == "strongest") out = ReturnSelection::Strongest;
  else if (text == "last") out = ReturnSelection::Last;
  else if (text == "both") out = ReturnSelection::Both;
  else if (text == "all") out = ReturnSelection::All;
  else return false;
  return true;
}

PacketDecoder::PacketDecoder(DecoderConfig config) : config_(std::move(config)) {
  config_.max_block_azimuth_gap_cdeg =
      std::clamp(config_.max_block_azimuth_gap_cdeg, 0, kMaxBlockAzimuthGapCdeg);
  for (Model model : {Model::Vlp16, Model::PuckHiRes}) {
    const auto& lasers = laser_table(model);
    ChannelTable& table = channels_[static_cast<std::size_t>(model)];
    for (std::size_t c = 0; c < kChannelsPerBlock; ++c) {
      const LaserGeometry& g = lasers[c % kLasers];
      table.cos_elevation[c] = std::cos(g.elevation_rad);
      table.sin_elevation[c] = std::sin(g.elevation_rad);
      table.vertical_offset_m[c] = g.vertical_offset_m;
      table.ring[c] = static_cast<std::uint8_t>(ring_of_laser(static_cast<int>(c % kLasers)));
    }
  }
  // VLP-16 manual, precision azimuth: the azimuth advances linearly over the block's
  // 110.592 us, so each return sits at (its firing time within the block / block period).
  for (int c = 0; c < kChannelsPerBlock; ++c) {
    block_fraction_[static_cast<std::size_t>(c)] =
        firing_offset_us(ReturnMode::Strongest, 0, c) / kBlockPeriodUs;
  }
  // Ring order is the same for both models.
  const ChannelTable& rings = channels_[static_cast<std::size_t>(Model::Vlp16)];
  for (int dual = 0; dual < 2; ++dual) {
    const ReturnMode mode = dual ? ReturnMode::Dual : ReturnMode::Strongest;
    for (int b = 0; b < kBlocksPerPacket; ++b) {
      for (int c = 0; c < kChannelsPerBlock; ++c) {
        Firing& f = firings_[static_cast<std::size_t>(dual)]
                            [static_cast<std::size_t>(b * kChannelsPerBlock + c)];
        f.time_offset_ns = static_cast<std::int32_t>(std::lround(firing_offset_us(mode, b, c) * 1e3));
        f.block = static_cast<std::uint8_t>(b);
        f.channel = static_cast<std::uint8_t>(c);
        f.laser = static_cast<std::uint8_t>(c % kLasers);
        f.ring = rings.ring[static_cast<std::size_t>(c)];
      }
    }
  }
  advance_rotation_ = &advance_rotations(block_fraction_);
}

void PacketDecoder::warn_once(const std::string& message) {
  if (warned_) return;
  warned_ = true;
  if (config_.on_warning) config_.on_warning(message);
  else spdlog::warn("{}", message);
}

Model PacketDecoder::resolve_model(std::uint8_t product_id) {
  Model from_byte = Model::Vlp16;
  const bool known = model_from_product_id(product_id, from_byte);
  const Model model = config_.model.value_or(from_byte);
  if (!known || from_byte != model) {
    ++stats_.product_mismatch_packets;
    if (!warned_) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02x", product_id);
      warn_once(std::string("VLP-16: product id ") + hex + " does not name the " +
                to_string(model) + " model in use; decoding as " + to_string(model) +
                (config_.model ? " (configured)" : " (default)"));
    }
  }
  return model;
}

// Azimuth advance from this block (pair) to the next, in ticks; the last block(s) reuse the
// previous advance, as the manual prescribes. Rejected blocks (azimuth out of range) are
// stepped over: the advance is the mean one up to the next accepted block. A rejected block
// itself advances by 0 (it has no returns).
int PacketDecoder::block_gap_cdeg(const RawDataPacket& packet, int block, int step,
                                  int& last_gap) const {
  if (packet.rejected_blocks != 0 && block_rejected(packet, block)) return 0;
  int next = block + step;
  int blocks_ahead = 1;
  while (next < kBlocksPerPacket && packet.rejected_blocks != 0 && block_rejected(packet, next)) {
    next += step;
    ++blocks_ahead;
  }
  if (next < kBlocksPerPacket) {
    const int a0 = packet.blocks[static_cast<std::size_t>(block)].azimuth_cdeg;
    const int a1 = packet.blocks[static_cast<std::size_t>(next)].azimuth_cdeg;
    last_gap = forward_ticks(a0, a1) / blocks_ahead;
  }
  return last_gap > config_.max_block_azimuth_gap_cdeg ? 0 : last_gap;
}

// Dual-return selection for a return with a non-zero distance.
bool PacketDecoder::keep_return(const RawDataPacket& packet, int block, int channel) const {
  const auto c = static_cast<std::size_t>(channel);
  const RawBlock& self = packet.blocks[static_cast<std::size_t>(block)];
  const bool is_last_block = block % 2 == 0;  // even blocks carry the last return
  const RawBlock& other = packet.blocks[static_cast<std::size_t>(block ^ 1)];
  switch (config_.dual_selection) {
    case ReturnSelection::All: return true;
    case ReturnSelection::Last: return is_last_block;
    case ReturnSelection::Both:
      return is_last_block || self.distance_2mm[c] != other.distance_2mm[c] ||
             self.reflectivity[c] != other.reflectivity[c];
    case ReturnSelection::Strongest:
      if (other.distance_2mm[c] == 0) return true;
      // Odd blocks hold the strongest return unless it is also the last one; ties go odd.
      return is_last_block ? self.reflectivity[c] > other.reflectivity[c]
                           : self.reflectivity[c] >= other.reflectivity[c];
  }
  return false;
}

// Inlined into each caller: the sink's count and output pointer then stay in registers
// (out of line, every byte store of a point could alias them, forcing reloads per return).
template <class Sink>
[[gnu::always_inline]] inline void PacketDecoder::decode_block(const RawDataPacket& packet, int block, int gap_cdeg,
                                 const ChannelTable& table, double cos0, double sin0,
                                 Sink& sink) const {
  const RawBlock& raw = packet.blocks[static_cast<std::size_t>(block)];
  const AdvanceRotation& rot = (*advance_rotation_)[static_cast<std::size_t>(gap_cdeg)];
  // Every element is written by block_points: no value-initialization (it showed up as rep stos).
  BlockPoints pts;
  const BlockGeometry geometry{table.cos_elevation.data(), table.sin_elevation.data(),
                               table.vertical_offset_m.data(), rot.cos_d.data(),
                               rot.sin_d.data(), block_fraction_.data()};
  block_points(raw.distance_2mm.data(), geometry, cos0, sin0, raw.azimuth_cdeg * 0.01,
               gap_cdeg * 0.01, pts);
  // Pass 2: keep the returns (distance > 0, dual-return selection), in order.
  const bool dual = packet.return_mode == ReturnMode::Dual;
  const bool last_return = packet.return_mode == ReturnMode::Last || (dual && block % 2 == 0);
  const Firing* firing = &firings_[dual ? 1 : 0][static_cast<std::size_t>(block * kChannelsPerBlock)];
  for (std::size_t c = 0; c < kChannelsPerBlock; ++c) {
    const bool keep = raw.distance_2mm[c] != 0 &&
                      (!dual || keep_return(packet, block, static_cast<int>(c)));
    const double azimuth = pts.azimuth[c] >= 360.0 ? pts.azimuth[c] - 360.0 : pts.azimuth[c];
    sink(keep, pts.x[c], pts.y[c], pts.z[c], azimuth, pts.d[c], firing[c], raw.reflectivity[c],
         last_return);
  }
}

// Blocks in order with their azimuth sin/cos and advance; gaps beyond the limit count as
// anomalies (decoded without interpolation).
template <class Sink>
[[gnu::always_inline]] inline void PacketDecoder::decode_blocks(const RawDataPacket& packet, Model model, Sink& sink,
                                  BlockBounds* bounds) {
  const ChannelTable& table = channels_[static_cast<std::size_t>(model)];
  // In dual mode blocks 2k and 2k+1 share one azimuth; the advance spans a pair.
  const int step = packet.return_mode == ReturnMode::Dual ? 2 : 1;
  int last_gap = 0;
  double cos0 = 1, sin0 = 0;
  int previous_azimuth = -1;
  for (int b = 0; b < kBlocksPerPacket; ++b) {
    const int gap = block_gap_cdeg(packet, b, step, last_gap);
    if (last_gap > config_.max_block_azimuth_gap_cdeg && !block_rejected(packet, b)) {
      ++stats_.azimuth_gap_anomalies;
    }
    block_sincos(packet.blocks[static_cast<std::size_t>(b)].azimuth_cdeg, previous_azimuth, cos0,
                 sin0);
    decode_block(packet, b, gap, table, cos0, sin0, sink);
    if (bounds) set_bounds(packet, b, gap, *bounds);
  }
  ++stats_.packets;
  stats_.rejected_blocks += static_cast<std::uint64_t>(std::popcount(packet.rejected_blocks));
}

void PacketDecoder::set_bounds(const RawDataPacket& packet, int block, int gap_cdeg,
                               BlockBounds& out) const {
  const auto i = static_cast<std::size_t>(block);
  out.azimuth_deg[i] = packet.blocks[i].azimuth_cdeg * 0.01;
  out.advance_deg[i] = gap_cdeg * 0.01 * block_fraction_[kChannelsPerBlock - 1];
}

void PacketDecoder::block_bounds(const RawDataPacket& packet, BlockBounds& out) const {
  const int step = packet.return_mode == ReturnMode::Dual ? 2 : 1;
  int last_gap = 0;
  for (int b = 0; b < kBlocksPerPacket; ++b) {
    set_bounds(packet, b, block_gap_cdeg(packet, b, step, last_gap), out);
  }
}

void PacketDecoder::decode(const RawDataPacket& packet, DecodedPacket& out) {
  out.timestamp_us = packet.timestamp_us;
  out.return_mode = packet.return_mode;
  out.product_id = packet.product_id;
  out.model = resolve_model(packet.product_id);
  // Every slot is written and the count advances by the verdict: no branch on the data
  // (real sweeps have many empty returns, in no predictable pattern).
  std::size_t n = 0;
  auto sink = [&](bool keep, double x, double y, double z, double azimuth, double d,
                  const Firing& f, std::uint8_t reflectivity, bool last_return) {
    DecodedReturn& r = out.returns[n];
    r.x = x;
    r.y = y;
    r.z = z;
    r.azimuth_deg = azimuth;
    r.distance_m = d;
    r.time_offset_ns = f.time_offset_ns;  // adjacent fields: one move
    r.block = f.block;
    r.channel = f.channel;
    r.laser = f.laser;
    r.ring = f.ring;
    r.reflectivity = reflectivity;
    r.last_return = last_return;
    n += keep ? 1 : 0;
  };
  decode_blocks(packet, out.model, sink, &out.bounds);
  out.count = n;
  stats_.returns += n;
}

AppendedPoints PacketDecoder::decode_points(const RawDataPacket& packet,
                                            std::int64_t time_base_ns,
                                            LidarPoint* out) {
  AppendedPoints appended;
  // Every slot is written, the count advances by the verdict (as in decode()).
  std::size_t n = 0;
  auto sink = [&](bool keep, double x, double y, double z, double azimuth, double d,
                  const Firing& f, std::uint8_t reflectivity, bool) {
    fill_lidar_point(out[n], x, y, z, time_base_ns + f.time_offset_ns, azimuth, d, reflectivity,
                     f.ring);
    if (!keep) return;
    ++n;
    appended.last_time_offset_ns = f.time_offset_ns;
    appended.last_azimuth_deg = azimuth;
  };
  decode_blocks(packet, resolve_model(packet.product_id), sink, nullptr);
  appended.count = n;
  stats_.returns += appended.count;
  return appended;
}

}  // namespace licd::vlp16
