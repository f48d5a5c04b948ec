#include "licd/drivers/bag/ros_cursor.hpp"

#include <bit>
#include <cstring>

namespace licd::bag {

RosCursor::RosCursor(Encoding encoding, std::span<const std::uint8_t> bytes)
    : encoding_(encoding), bytes_(bytes) {
  if (encoding_ != Encoding::Cdr) return;
  need(4, "CDR encapsulation header");
  if (bytes_[0] != 0 || bytes_[1] > 1) {
    throw DecodeError("unsupported CDR encapsulation " + std::to_string(bytes_[0]) + "." +
                          std::to_string(bytes_[1]) + " (only plain CDR big/little endian)",
                      0);
  }
  big_endian_ = bytes_[1] == 0;
  pos_ = origin_ = 4;
}

void RosCursor::need(std::size_t n, const char* what) const {
  if (n > bytes_.size() - pos_) {
    throw DecodeError(std::string("message ends inside ") + what + " (" + std::to_string(bytes_.size()) +
                          " bytes)",
                      pos_);
  }
}

void RosCursor::align(std::size_t size) {
  if (encoding_ != Encoding::Cdr) return;
  const std::size_t rel = pos_ - origin_;
  const std::size_t padded = (rel + size - 1) / size * size;
  need(padded - rel, "alignment padding");
  pos_ = origin_ + padded;
}

std::uint64_t RosCursor::integer(std::size_t size) {
  align(size);
  need(size, "an integer");
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < size; ++i) {
    const std::size_t at = big_endian_ ? i : size - 1 - i;
    v = v << 8 | bytes_[pos_ + at];
  }
  pos_ += size;
  return v;
}

std::uint8_t RosCursor::u8() {
  need(1, "a byte");
  return bytes_[pos_++];
}

float RosCursor::f32() { return std::bit_cast<float>(u32()); }
double RosCursor::f64() { return std::bit_cast<double>(u64()); }

std::string RosCursor::string() {
  const std::uint32_t length = u32();
  need(length, "a string");
  std::size_t n = length;
  if (encoding_ == Encoding::Cdr && n > 0 && bytes_[pos_ + n - 1] == 0) --n;  // the NUL
  std::string s(reinterpret_cast<const char*>(bytes_.data() + pos_), n);
  pos_ += length;
  return s;
}

std::uint32_t RosCursor::sequence_length(std::size_t min_element_bytes) {
  const std::size_t at = pos_;
  const std::uint32_t n = u32();
  if (min_element_bytes > 0 && n > (bytes_.size() - pos_) / min_element_bytes) {
    throw DecodeError("sequence of " + std::to_string(n) + " elements longer than the message", at);
  }
  return n;
}

std::span<const std::uint8_t> RosCursor::bytes(std::size_t n) {
  need(n, "a byte array");
  const auto out = bytes_.subspan(pos_, n);
  pos_ += n;
  return out;
}

std::int64_t RosCursor::time_ns() {
  const std::int64_t sec = encoding_ == Encoding::Cdr ? std::int64_t{i32()} : std::int64_t{u32()};
  const std::int64_t nsec = u32();
  return sec * 1'000'000'000 + nsec;
}

std::int64_t RosCursor::header_stamp_ns() {
  if (encoding_ == Encoding::Ros1) u32();  // seq
  const std::int64_t stamp = time_ns();
  string();  // frame_id
  return stamp;
}

}  // namespace licd::bag
