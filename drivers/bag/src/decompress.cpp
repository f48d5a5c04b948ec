#include "decompress.hpp"

#include <bzlib.h>
#include <lz4frame.h>
#include <zstd.h>

#include <cstring>
#include <limits>

namespace licd::bag {
namespace {

bool bz2(std::span<const std::uint8_t> in, std::vector<std::uint8_t>& out, std::string& error) {
  if (in.size() > std::numeric_limits<unsigned>::max()) {
    error = "bz2 chunk too large";
    return false;
  }
  auto out_size = static_cast<unsigned>(out.size());
  const int rc = BZ2_bzBuffToBuffDecompress(reinterpret_cast<char*>(out.data()), &out_size,
                                            const_cast<char*>(reinterpret_cast<const char*>(in.data())),
                                            static_cast<unsigned>(in.size()), 0, 0);
  if (rc != BZ_OK || out_size != out.size()) {
    error = "bz2 decompression failed (code " + std::to_string(rc) + ", " + std::to_string(out_size) + " of " +
            std::to_string(out.size()) + " bytes)";
    return false;
  }
  return true;
}

bool lz4(std::span<const std::uint8_t> in, std::vector<std::uint8_t>& out, std::string& error) {
  LZ4F_dctx* ctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) {
    error = "lz4: no decompression context";
    return false;
  }
  std::size_t in_at = 0, out_at = 0;
  std::size_t hint = 1;
  while (hint != 0 && in_at < in.size()) {
    std::size_t out_n = out.size() - out_at;
    std::size_t in_n = in.size() - in_at;
    hint = LZ4F_decompress(ctx, out.data() + out_at, &out_n, in.data() + in_at, &in_n, nullptr);
    if (LZ4F_isError(hint)) {
      error = std::string("lz4: ") + LZ4F_getErrorName(hint);
      LZ4F_freeDecompressionContext(ctx);
      return false;
    }
    in_at += in_n;
    out_at += out_n;
    if (in_n == 0 && out_n == 0) break;  // no progress: the output is full
  }
  LZ4F_freeDecompressionContext(ctx);
  if (hint != 0 || out_at != out.size()) {
    error = "lz4: frame incomplete or of the wrong size (" + std::to_string(out_at) + " of " +
            std::to_string(out.size()) + " bytes)";
    return false;
  }
  return true;
}

bool zstd(std::span<const std::uint8_t> in, std::vector<std::uint8_t>& out, std::string& error) {
  const std::size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
  if (ZSTD_isError(n) || n != out.size()) {
    error = std::string("zstd: ") + (ZSTD_isError(n) ? ZSTD_getErrorName(n) : "wrong decompressed size");
    return false;
  }
  return true;
}

}  // namespace

bool decompress(std::string_view method, std::span<const std::uint8_t> in, std::uint64_t expected_size,
                std::vector<std::uint8_t>& out, std::string& error) {
  if (expected_size > kMaxChunkBytes) {
    error = "chunk claims " + std::to_string(expected_size) + " bytes uncompressed";
    return false;
  }
  out.resize(static_cast<std::size_t>(expected_size));
  if (method.empty() || method == "none") {
    if (in.size() != expected_size) {
      error = "stored chunk of " + std::to_string(in.size()) + " bytes, header says " + std::to_string(expected_size);
      return false;
    }
    if (!in.empty()) std::memcpy(out.data(), in.data(), in.size());
    return true;
  }
  if (expected_size == 0) {
    error = "compressed chunk claims 0 bytes";
    return false;
  }
  if (method == "bz2") return bz2(in, out, error);
  if (method == "lz4") return lz4(in, out, error);
  if (method == "zstd") return zstd(in, out, error);
  error = "unknown compression '" + std::string(method) + "'";
  return false;
}

}  // namespace licd::bag
