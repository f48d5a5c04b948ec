#pragma once
// One deserializer for the two wire encodings of ROS messages:
//   Ros1  ROS 1 serialization: little endian, packed, strings without NUL;
//   Cdr   XCDR1 (ROS 2): a 4-byte encapsulation header selects little or big endian, every
//         primitive aligned to its size (at most 8) from the end of that header, strings
//         with a terminating NUL counted in their length.
// Every read is bounds-checked; running past the end throws DecodeError with the offset.
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>

namespace licd::bag {

enum class Encoding : std::uint8_t { Ros1, Cdr };

class DecodeError : public std::runtime_error {
 public:
  DecodeError(const std::string& what, std::size_t offset)
      : std::runtime_error(what + " at byte " + std::to_string(offset)), offset_(offset) {}
  std::size_t offset() const { return offset_; }

 private:
  std::size_t offset_;
};

class RosCursor {
 public:
  // Cdr: reads the encapsulation header; only CDR_BE (00 00) and CDR_LE (00 01) are
  // accepted (parameter lists and XCDR2 throw DecodeError).
  RosCursor(Encoding encoding, std::span<const std::uint8_t> bytes);

  std::uint8_t u8();
  bool boolean() { return u8() != 0; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(integer(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(integer(4)); }
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  std::uint64_t u64() { return integer(8); }
  float f32();
  double f64();
  std::string string();
  // Length of a sequence whose elements take at least min_element_bytes each; throws when
  // the remaining bytes cannot hold it (a corrupt length never allocates).
  std::uint32_t sequence_length(std::size_t min_element_bytes);
  std::span<const std::uint8_t> bytes(std::size_t n);  // uint8[] contents, no alignment
  // builtin time: ROS 1 (uint32 sec, uint32 nsec), ROS 2 (int32 sec, uint32 nanosec).
  std::int64_t time_ns();
  // std_msgs/Header: ROS 1 (seq, stamp, frame_id), ROS 2 (stamp, frame_id). Returns the stamp.
  std::int64_t header_stamp_ns();

  std::size_t offset() const { return pos_; }
  bool big_endian() const { return big_endian_; }
  Encoding encoding() const { return encoding_; }

 private:
  std::uint64_t integer(std::size_t size);
  void align(std::size_t size);
  void need(std::size_t n, const char* what) const;

  Encoding encoding_;
  std::span<const std::uint8_t> bytes_;
  std::size_t pos_ = 0;
  std::size_t origin_ = 0;  // CDR alignment is relative to the end of the encapsulation
  bool big_endian_ = false;
};

}  // namespace licd::bag
