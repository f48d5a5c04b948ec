// Fuzzes the ROS message decoders directly: first byte = message type and encoding, the rest
// = the serialized message (ROS 1 or CDR with its encapsulation header).
#include <cstdint>
#include <span>

#include "bag_fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const auto type = static_cast<licd::bag::MessageType>(1 + data[0] % 5);
  const auto encoding = (data[0] & 0x80) != 0 ? licd::bag::Encoding::Cdr : licd::bag::Encoding::Ros1;
  bag_fuzz::decode_as(type, encoding, std::span<const std::uint8_t>(data + 1, size - 1));
  return 0;
}
