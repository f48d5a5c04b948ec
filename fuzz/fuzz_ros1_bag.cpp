// Fuzzes the ROS 1 bag reader (records, chunks, bz2/lz4, resync) and the message decoders on
// what it delivers. Input: the bag's bytes (the magic is prepended when missing, so the
// fuzzer spends its time past it).
#include <cstdint>
#include <cstring>
#include <vector>

#include "bag_fuzz_common.hpp"
#include "licd/drivers/bag/ros1_bag.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static constexpr char kMagic[] = "#ROSBAG V2.0\n";
  std::vector<std::uint8_t> bytes(data, data + size);
  if (!licd::bag::is_ros1_bag(bytes)) bytes.insert(bytes.begin(), kMagic, kMagic + sizeof kMagic - 1);
  try {
    licd::bag::Ros1BagReader reader(bytes, "fuzz.bag");
    bag_fuzz::drain(reader);
  } catch (const std::runtime_error&) {
  }
  return 0;
}
