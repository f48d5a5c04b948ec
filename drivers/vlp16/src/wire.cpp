#include "licd/drivers/vlp16/wire.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace licd::vlp16 {
namespace {

constexpr std::size_t kBlockSize = 100;
constexpr std::size_t kTimestampOffset = 1200;
constexpr std::size_t kReturnModeOffset = 1204;
constexpr std::size_t kProductIdOffset = 1205;

std::uint16_t read_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
std::uint32_t read_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
void write_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v & 0xFF);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void write_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
}

bool valid_return_mode(std::uint8_t byte) {
  return byte == static_cast<std::uint8_t>(ReturnMode::Strongest) ||
         byte == static_cast<std::uint8_t>(ReturnMode::Last) ||
         byte == static_cast<std::uint8_t>(ReturnMode::Dual);
}

// NMEA is printable ASCII terminated by CR LF.
bool valid_nmea_byte(std::uint8_t byte) {
  return (byte >= 0x20 && byte < 0x7F) || byte == '\r' || byte == '\n';
}

constexpr double deg(double d) { return d * std::numbers::pi / 180.0; }

// VLP-16 manual, Table 9-1 (elevation) and the vertical correction column (mm).
const std::array<LaserGeometry, kLasers> kVlp16Table = {{
    {deg(-15), 0.0112}, {deg(1), -0.0007},  {deg(-13), 0.0097}, {deg(3), -0.0022},
    {deg(-11), 0.0081}, {deg(5), -0.0037},  {deg(-9), 0.0066},  {deg(7), -0.0051},
    {deg(-7), 0.0051},  {deg(9), -0.0066},  {deg(-5), 0.0037},  {deg(11), -0.0081},
    {deg(-3), 0.0022},  {deg(13), -0.0097}, {deg(-1), 0.0007},  {deg(15), -0.0112},
}};

// Puck Hi-Res manual, Table 9-1: 20 degrees in 15 steps of 4/3 degree, listed to two decimals.
const std::array<LaserGeometry, kLasers> kPuckHiResTable = {{
    {deg(-10.00), 0.0074}, {deg(0.67), -0.0009},  {deg(-8.67), 0.0065}, {deg(2.00), -0.0018},
    {deg(-7.33), 0.0055},  {deg(3.33), -0.0027},  {deg(-6.00), 0.0046}, {deg(4.67), -0.0037},
    {deg(-4.67), 0.0037},  {deg(6.00), -0.0046},  {deg(-3.33), 0.0027}, {deg(7.33), -0.0055},
    {deg(-2.00), 0.0018},  {deg(8.67), -0.0065},  {deg(-0.67), 0.0009}, {deg(10.00), -0.0074},
}};

}  // namespace

const char* to_string(ParseStatus status) {
  switch (status) {
    case ParseStatus::Ok: return "ok";
    case ParseStatus::WrongSize: return "wrong size";
    case ParseStatus::BadBlockFlag: return "bad block flag";
    case ParseStatus::BadAzimuth: return "azimuth > 36000 in every block";
    case ParseStatus::BadReturnMode: return "bad return mode";
    case ParseStatus::BadTimestamp: return "timestamp >= 1 h";
    case ParseStatus::BadPpsStatus: return "bad PPS status";
    case ParseStatus::BadNmea: return "non-printable NMEA";
  }
  return "unknown";
}

const char* to_string(ReturnMode mode) {
  switch (mode) {
    case ReturnMode::Strongest: return "strongest";
    case ReturnMode::Last: return "last";
    case ReturnMode::Dual: return "dual";
  }
  return "unknown";
}

const char* to_string(PpsStatus pps) {
  switch (pps) {
    case PpsStatus::None: return "none";
    case PpsStatus::Synchronizing: return "synchronizing";
    case PpsStatus::Locked: return "locked";
    case PpsStatus::Error: return "error";
  }
  return "unknown";
}

const char* to_string(Model model) {
  return model == Model::PuckHiRes ? "puck-hires" : "vlp16";
}

void encode_data_packet(const RawDataPacket& packet,
                        std::span<std::uint8_t, kDataPacketSize> out) {
  for (int b = 0; b < kBlocksPerPacket; ++b) {
    const RawBlock& block = packet.blocks[static_cast<std::size_t>(b)];
    std::uint8_t* p = out.data() + static_cast<std::size_t>(b) * kBlockSize;
    write_u16(p, kBlockFlag);
    write_u16(p + 2, block.azimuth_cdeg);
    for (std::size_t c = 0; c < kChannelsPerBlock; ++c) {
      write_u16(p + 4 + 3 * c, block.distance_2mm[c]);
      p[4 + 3 * c + 2] = block.reflectivity[c];
    }
  }
  write_u32(out.data() + kTimestampOffset, packet.timestamp_us);
  out[kReturnModeOffset] = static_cast<std::uint8_t>(packet.return_mode);
  out[kProductIdOffset] = packet.product_id;
}

void encode_position_packet(const RawPositionPacket& packet,
                            std::span<std::uint8_t, kPositionPacketSize> out) {
  std::fill(out.begin(), out.end(), std::uint8_t{0});
  write_u32(out.data() + kPositionTimestampOffset, packet.timestamp_us);
  out[kPositionPpsOffset] = static_cast<std::uint8_t>(packet.pps);
  const std::size_t n = std::min(packet.nmea.size(), kPositionNmeaMaxEncoded);
  for (std::size_t i = 0; i < n; ++i) {
    out[kPositionNmeaOffset + i] = static_cast<std::uint8_t>(packet.nmea[i]);
  }
}

namespace {
// The 32 (distance, reflectivity) triplets of a block, de-interleaved. Cloned for AVX2: the
// byte shuffles vectorize there (scalar, this copy was ~0.2 us of a packet).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void copy_returns(const std::uint8_t* __restrict p, std::uint16_t* __restrict distance_2mm,
                  std::uint8_t* __restrict reflectivity) {
  for (std::size_t c = 0; c < kChannelsPerBlock; ++c) {
    distance_2mm[c] = static_cast<std::uint16_t>(p[3 * c] | (p[3 * c + 1] << 8));
    reflectivity[c] = p[3 * c + 2];
  }
}
}  // namespace

// Real firmware writes 36000 at the wrap (one block of a 1200 rpm capture): it is 0 degrees.
// Anything above is out of range: that block alone is dropped.
namespace {
constexpr std::uint16_t kAzimuthAtWrap = 36000;

// A rejected block carries no returns and the azimuth of its nearest accepted neighbour
// (earlier first), so interpolation across it stays within the accepted blocks.
void blank_rejected_blocks(RawDataPacket& out) {
  int previous_accepted = -1;
  for (int b = 0; b < kBlocksPerPacket; ++b) {
    if (!block_rejected(out, b)) {
      previous_accepted = b;
      continue;
    }
    int source = previous_accepted;
    for (int n = b + 1; source < 0 && n < kBlocksPerPacket; ++n) {
      if (!block_rejected(out, n)) source = n;
    }
    RawBlock& blank = out.blocks[static_cast<std::size_t>(b)];
    blank.azimuth_cdeg = out.blocks[static_cast<std::size_t>(source)].azimuth_cdeg;
    blank.distance_2mm.fill(0);
    blank.reflectivity.fill(0);
  }
}
}  // namespace

ParseStatus parse_data_packet(std::span<const std::uint8_t> payload, RawDataPacket& out) {
  if (payload.size() != kDataPacketSize) return ParseStatus::WrongSize;
  const std::uint8_t* bytes = payload.data();
  // Validate before writing so that `out` is untouched on rejection.
  std::uint16_t rejected_blocks = 0;
  for (std::size_t b = 0; b < kBlocksPerPacket; ++b) {
    const std::uint8_t* p = bytes + b * kBlockSize;
    if (read_u16(p) != kBlockFlag) return ParseStatus::BadBlockFlag;
    if (read_u16(p + 2) > kAzimuthAtWrap) rejected_blocks |= static_cast<std::uint16_t>(1u << b);
  }
  if (rejected_blocks == (1u << kBlocksPerPacket) - 1) return ParseStatus::BadAzimuth;
  const std::uint32_t timestamp_us = read_u32(bytes + kTimestampOffset);
  if (timestamp_us >= kMicrosecondsPerHour) return ParseStatus::BadTimestamp;
  if (!valid_return_mode(bytes[kReturnModeOffset])) return ParseStatus::BadReturnMode;

  for (std::size_t b = 0; b < kBlocksPerPacket; ++b) {
    const std::uint8_t* p = bytes + b * kBlockSize;
    const std::uint16_t azimuth = read_u16(p + 2);
    out.blocks[b].azimuth_cdeg = azimuth == kAzimuthAtWrap ? 0 : azimuth;
    copy_returns(p + 4, out.blocks[b].distance_2mm.data(), out.blocks[b].reflectivity.data());
  }
  out.rejected_blocks = rejected_blocks;
  if (rejected_blocks != 0) blank_rejected_blocks(out);
  out.timestamp_us = timestamp_us;
  out.return_mode = static_cast<ReturnMode>(bytes[kReturnModeOffset]);
  out.product_id = bytes[kProductIdOffset];
  return ParseStatus::Ok;
}

ParseStatus parse_position_packet(std::span<const std::uint8_t> payload,
                                  RawPositionPacket& out) {
  if (payload.size() != kPositionPacketSize) return ParseStatus::WrongSize;
  const std::uint32_t timestamp_us = read_u32(payload.data() + kPositionTimestampOffset);
  if (timestamp_us >= kMicrosecondsPerHour) return ParseStatus::BadTimestamp;
  const std::uint8_t pps = payload[kPositionPpsOffset];
  if (pps > static_cast<std::uint8_t>(PpsStatus::Error)) return ParseStatus::BadPpsStatus;
  std::size_t end = kPositionNmeaOffset;
  while (end < kPositionPacketSize && payload[end] != 0) {
    if (!valid_nmea_byte(payload[end])) return ParseStatus::BadNmea;
    ++end;
  }
  out.timestamp_us = timestamp_us;
  out.pps = static_cast<PpsStatus>(pps);
  out.nmea.assign(reinterpret_cast<const char*>(payload.data() + kPositionNmeaOffset),
                  end - kPositionNmeaOffset);
  return ParseStatus::Ok;
}

const std::array<LaserGeometry, kLasers>& laser_table(Model model) {
  return model == Model::PuckHiRes ? kPuckHiResTable : kVlp16Table;
}

double firing_offset_us(ReturnMode mode, int block, int channel) {
  // Manual: TimeOffset = 55.296 us * SequenceIndex + 2.304 us * DataPointIndex.
  const int pair_start = mode == ReturnMode::Dual ? block - block % 2 : 2 * block;
  const int sequence = pair_start + channel / kLasers;
  return kSequencePeriodUs * sequence + kFiringIntervalUs * (channel % kLasers);
}

int ring_of_laser(int laser) {
  // Even lasers point down (-15, -13, ...), odd lasers up (+1, +3, ...).
  return laser % 2 == 0 ? laser / 2 : kLasers / 2 + laser / 2;
}

double packet_period_us(ReturnMode mode) {
  const int blocks_in_time = mode == ReturnMode::Dual ? kBlocksPerPacket / 2 : kBlocksPerPacket;
  return kBlockPeriodUs * blocks_in_time;
}

bool model_from_product_id(std::uint8_t product_id, Model& model) {
  if (product_id == kProductIdVlp16) {
    model = Model::Vlp16;
    return true;
  }
  if (product_id == kProductIdPuckHiRes) {
    model = Model::PuckHiRes;
    return true;
  }
  return false;
}

std::uint8_t product_id_of(Model model) {
  return model == Model::PuckHiRes ? kProductIdPuckHiRes : kProductIdVlp16;
}

}  // namespace licd::vlp16
