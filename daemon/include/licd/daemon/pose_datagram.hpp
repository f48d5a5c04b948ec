#pragma once
// The licd pose datagram: versioned binary format (docs/pose-protocol.md) and its JSON-lines
// alternative. Encoding and decoding are pure functions; UdpSender puts the bytes on the wire.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "licd/daemon/pose_record.hpp"

namespace licd::daemon {

inline constexpr std::uint32_t kPoseMagic = 0x5043494Cu;  // bytes "LICP" on the wire
inline constexpr std::uint16_t kPoseVersion = 1;
// Version 1 revision 2 (what licd sends): revision 1's 224 bytes, then the health block
// (state incl. recovering, cause, sensors, unmeasured directions) before the CRC.
inline constexpr std::size_t kPoseDatagramSize = 232;
inline constexpr std::size_t kPoseDatagramMinSize = 224;   // revision 1, CRC included
inline constexpr std::uint8_t kMaxLegacyStatus = 3;        // the revision-1 status byte
inline constexpr std::size_t kPoseCovarianceUpper = 21;    // upper triangle of 6x6

enum class PoseDecodeError {
  kNone,
  kTooShort,            // fewer bytes than the version-1 layout
  kBadMagic,            // not a licd pose datagram
  kUnsupportedVersion,  // a version this decoder does not know
  kLengthMismatch,      // the length field disagrees with the datagram size
  kBadCrc,              // CRC32 over the datagram does not match
  kBadStatus,           // status or health cause outside its enumeration
};
std::string_view to_string(PoseDecodeError error);

struct PoseDecodeResult {
  std::optional<PoseRecord> record;
  PoseDecodeError error = PoseDecodeError::kNone;
};

// CRC-32 (IEEE 802.3, as zlib) over the bytes.
std::uint32_t crc32(std::span<const std::uint8_t> bytes);

// std::string of the SensorBit mask: "imu,lidar".
std::string sensor_names(std::uint8_t mask);

// Appends the version-1 (revision 2) binary datagram for the record to out.
void encode_pose_datagram(const PoseRecord& record, std::vector<std::uint8_t>& out);
std::vector<std::uint8_t> encode_pose_datagram(const PoseRecord& record);

// Accepts version 1 datagrams of at least kPoseDatagramMinSize bytes whose length field equals
// the datagram size (later revisions may append fields before the CRC). From a revision-1
// datagram (224 bytes) the cause is kNone and the status the legacy byte's.
PoseDecodeResult decode_pose_datagram(std::span<const std::uint8_t> bytes);

// One JSON object on one line, terminated by '\n' (NaN becomes null).
std::string encode_pose_json(const PoseRecord& record);

// Index of element (row, col), row <= col, of a 6x6 matrix in its row-major upper triangle.
constexpr std::size_t upper_triangle_index(std::size_t row, std::size_t col) {
  return row * 6 - row * (row - 1) / 2 + (col - row);
}

}  // namespace licd::daemon
