// Fuzzes the MCAP reader (records, chunks, zstd/lz4, summary, resync) and the message
// decoders on what it delivers. The magic is prepended when missing.
#include <cstdint>
#include <vector>

#include "bag_fuzz_common.hpp"
#include "licd/drivers/bag/mcap.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static constexpr std::uint8_t kMagic[] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
  std::vector<std::uint8_t> bytes(data, data + size);
  if (!licd::bag::is_mcap(bytes)) bytes.insert(bytes.begin(), kMagic, kMagic + sizeof kMagic);
  try {
    licd::bag::McapReader reader(bytes, "fuzz.mcap");
    bag_fuzz::drain(reader);
  } catch (const std::runtime_error&) {
  }
  return 0;
}
