#pragma once
// Internal: chunk decompression for both bag formats (libbz2, liblz4 frames, libzstd).
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace licd::bag {

// Largest chunk accepted: a corrupt size field must not allocate gigabytes.
inline constexpr std::uint64_t kMaxChunkBytes = 1ull << 30;

// method: "none" or "" (stored), "bz2", "lz4" (LZ4 frame format, as ROS 1 and MCAP use),
// "zstd". The output must be exactly expected_size bytes. False with `error` otherwise.
bool decompress(std::string_view method, std::span<const std::uint8_t> in, std::uint64_t expected_size,
                std::vector<std::uint8_t>& out, std::string& error);

}  // namespace licd::bag
