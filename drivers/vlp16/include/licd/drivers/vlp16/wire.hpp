#pragma once
// Velodyne VLP-16 / Puck Hi-Res wire formats: the raw UDP payloads, their byte-exact encoders
// and parsers, the laser geometry and the firing timing. This header is a contract: the
// simulator encodes with it and the driver decodes with it.
//
// Data packet (1206 bytes, port 2368), all integers little-endian:
//   12 blocks x 100 bytes: flag FF EE, azimuth (uint16, 0.01 deg, < 36000; real firmware
//                          writes 36000 for 0 at the wrap),
//                          32 x { distance (uint16, 2 mm, 0 = no return), reflectivity (uint8) }
//   timestamp (uint32, microseconds past the top of the hour), return mode (uint8), product id.
// Position packet (512 bytes, port 8308):
//   bytes 198..201 timestamp (uint32, us past the hour), byte 202 PPS status (0..3),
//   bytes 206.. the NMEA sentence (ASCII, NUL padded; the encoder writes at most 128 bytes).
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace licd::vlp16 {

inline constexpr std::size_t kDataPacketSize = 1206;
inline constexpr std::size_t kPositionPacketSize = 512;
inline constexpr std::uint16_t kDataPort = 2368;
inline constexpr std::uint16_t kPositionPort = 8308;

inline constexpr int kBlocksPerPacket = 12;
inline constexpr int kChannelsPerBlock = 32;  // two firing sequences of 16 lasers
inline constexpr int kLasers = 16;
inline constexpr int kReturnsPerPacket = kBlocksPerPacket * kChannelsPerBlock;
inline constexpr std::uint16_t kBlockFlag = 0xEEFF;          // bytes FF EE read little-endian
inline constexpr std::uint16_t kAzimuthTicksPerTurn = 36000;  // 0.01 degree ticks
inline constexpr double kDistanceUnitM = 0.002;
inline constexpr std::uint32_t kMicrosecondsPerHour = 3'600'000'000U;

// Firing timing (VLP-16 and Puck Hi-Res manuals, "Data Point Timing").
inline constexpr double kFiringIntervalUs = 2.304;   // between consecutive lasers
inline constexpr double kSequencePeriodUs = 55.296;  // 16 firings + recharge
inline constexpr double kBlockPeriodUs = 2.0 * kSequencePeriodUs;  // two sequences per block

inline constexpr std::size_t kPositionTimestampOffset = 198;
inline constexpr std::size_t kPositionPpsOffset = 202;
inline constexpr std::size_t kPositionNmeaOffset = 206;
inline constexpr std::size_t kPositionNmeaMaxEncoded = 128;

enum class ReturnMode : std::uint8_t { Strongest = 0x37, Last = 0x38, Dual = 0x39 };
enum class Model { Vlp16, PuckHiRes };
inline constexpr std::uint8_t kProductIdVlp16 = 0x22;
inline constexpr std::uint8_t kProductIdPuckHiRes = 0x24;

struct RawBlock {
  std::uint16_t azimuth_cdeg = 0;
  std::array<std::uint16_t, kChannelsPerBlock> distance_2mm{};
  std::array<std::uint8_t, kChannelsPerBlock> reflectivity{};
};

struct RawDataPacket {
  std::array<RawBlock, kBlocksPerPacket> blocks{};
  std::uint32_t timestamp_us = 0;  // of the first firing, microseconds past the hour
  ReturnMode return_mode = ReturnMode::Strongest;
  std::uint8_t product_id = kProductIdVlp16;
  // Bit b set: block b's azimuth was out of range (> 36000). The parser blanks such a block
  // (no returns, a neighbour's azimuth); the encoders ignore this field.
  std::uint16_t rejected_blocks = 0;
};

inline bool block_rejected(const RawDataPacket& packet, int block) {
  return (packet.rejected_blocks >> block) & 1u;
}

enum class PpsStatus { None, Synchronizing, Locked, Error };

struct RawPositionPacket {
  std::uint32_t timestamp_us = 0;
  PpsStatus pps = PpsStatus::None;
  std::string nmea;  // exactly as sent, up to the first NUL (CR LF included when sent)
};

// Why a payload was rejected. Parsers never throw on bad bytes; every rejection is counted
// by the caller under its status.
enum class ParseStatus : std::uint8_t {
  Ok,
  WrongSize,      // payload length differs from the packet size
  BadBlockFlag,   // a block does not start with FF EE
  BadAzimuth,     // every block's azimuth > 36000 (single blocks: RawDataPacket::rejected_blocks)
  BadReturnMode,  // not 0x37 / 0x38 / 0x39
  BadTimestamp,   // >= one hour of microseconds
  BadPpsStatus,   // PPS byte > 3
  BadNmea,        // non-printable bytes in the NMEA field
};
inline constexpr int kParseStatusCount = 8;
const char* to_string(ParseStatus status);
const char* to_string(ReturnMode mode);
const char* to_string(PpsStatus pps);
const char* to_string(Model model);

// Byte-exact encoders: every field is written as given (invalid values included, so tests and
// the simulator can produce malformed packets on purpose); reserved bytes are zero.
void encode_data_packet(const RawDataPacket& packet, std::span<std::uint8_t, kDataPacketSize> out);
void encode_position_packet(const RawPositionPacket& packet,
                            std::span<std::uint8_t, kPositionPacketSize> out);

// Parsers: validate everything, fill `out` only on Ok. A data packet with some blocks out of
// range is Ok: those blocks are marked in rejected_blocks and carry no returns.
ParseStatus parse_data_packet(std::span<const std::uint8_t> payload, RawDataPacket& out);
ParseStatus parse_position_packet(std::span<const std::uint8_t> payload, RawPositionPacket& out);

// Laser geometry, indexed by laser id (channel % 16), from the manuals' tables.
struct LaserGeometry {
  double elevation_rad;      // omega
  double vertical_offset_m;  // added to z
};
const std::array<LaserGeometry, kLasers>& laser_table(Model model);

// Time of a return relative to the packet timestamp, in microseconds. In dual-return mode a
// pair of blocks (2k, 2k+1) holds two returns of the same firings, so it shares the timing.
double firing_offset_us(ReturnMode mode, int block, int channel);

// Ring ordered by elevation, 0 = lowest beam (the same for both models).
int ring_of_laser(int laser);

// Duration one data packet covers: the spacing of consecutive packet timestamps.
double packet_period_us(ReturnMode mode);

// Model a product id byte names, if any.
bool model_from_product_id(std::uint8_t product_id, Model& model);
std::uint8_t product_id_of(Model model);

}  // namespace licd::vlp16
