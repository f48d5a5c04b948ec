#include "decompress.hpp"

#include <bzlib.h>
#include <lz4frame.h>
#include <zstd.h>

#include <algorithm>
#include <cstring>
#include <limits>

namespace licd::bag {
namespace {

// The output grows as the stream actually yields bytes, up to the size the chunk claims: a
// lying size field costs only what the compressed bytes really expand to.
void grow(std::vector<std::uint8_t>& out, std::size_t used, std::uint64_t expected) {
  const std::size_t next = std::max<std::size_t>(64 * 1024, 2 * out.size());
  out.resize(static_cast<std::size_t>(std::min<std::uint64_t>(expected, std::max(next, used + 1))));
}

bool finished(std::size_t produced, std::uint64_t expected, const char* codec, std::string& error) {
  if (produced == expected) return true;
  error = std::string(codec) + ": " + std::to_string(produced) + " bytes decompressed, the chunk claims " +
          std::to_string(expected);
  return false;
}

bool bz2(std::span<const std::uint8_t> in, std::uint64_t expected, std::vector<std::uint8_t>& out, std::string& error) {
  if (in.size() > std::numeric_limits<unsigned>::max()) {
    error = "bz2 chunk too large";
    return false;
  }
  bz_stream stream{};
  if (BZ2_bzDecompressInit(&stream, 0, 0) != BZ_OK) {
    error = "bz2: no decompression stream";
    return false;
  }
  stream.next_in = const_cast<char*>(reinterpret_cast<const char*>(in.data()));
  stream.avail_in = static_cast<unsigned>(in.size());
  std::size_t produced = 0;
  int rc = BZ_OK;
  while (rc == BZ_OK) {
    if (produced == out.size() && out.size() < expected) grow(out, produced, expected);
    const std::size_t room = std::min<std::size_t>(out.size() - produced, std::numeric_limits<unsigned>::max());
    const unsigned in_before = stream.avail_in;
    stream.next_out = reinterpret_cast<char*>(out.data() + produced);
    stream.avail_out = static_cast<unsigned>(room);
    rc = BZ2_bzDecompress(&stream);
    produced += room - stream.avail_out;
    if (rc == BZ_OK && stream.avail_out == room && stream.avail_in == in_before) break;  // no progress
  }
  BZ2_bzDecompressEnd(&stream);
  if (rc != BZ_STREAM_END && rc != BZ_OK) {
    error = "bz2 decompression failed (code " + std::to_string(rc) + ")";
    return false;
  }
  if (rc != BZ_STREAM_END) {
    error = "bz2: stream incomplete or longer than the chunk claims (" + std::to_string(expected) + " bytes)";
    return false;
  }
  return finished(produced, expected, "bz2", error);
}

bool lz4(std::span<const std::uint8_t> in, std::uint64_t expected, std::vector<std::uint8_t>& out, std::string& error) {
  LZ4F_dctx* ctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) {
    error = "lz4: no decompression context";
    return false;
  }
  std::size_t in_at = 0, produced = 0;
  std::size_t hint = 1;
  while (hint != 0 && in_at < in.size()) {
    if (produced == out.size() && out.size() < expected) grow(out, produced, expected);
    std::size_t out_n = out.size() - produced;
    std::size_t in_n = in.size() - in_at;
    hint = LZ4F_decompress(ctx, out.data() + produced, &out_n, in.data() + in_at, &in_n, nullptr);
    if (LZ4F_isError(hint)) {
      error = std::string("lz4: ") + LZ4F_getErrorName(hint);
      LZ4F_freeDecompressionContext(ctx);
      return false;
    }
    in_at += in_n;
    produced += out_n;
    if (in_n == 0 && out_n == 0) break;  // no progress: output full
  }
  LZ4F_freeDecompressionContext(ctx);
  if (hint != 0) {
    error = "lz4: frame incomplete or longer than the chunk claims (" + std::to_string(expected) + " bytes)";
    return false;
  }
  return finished(produced, expected, "lz4", error);
}

bool zstd(std::span<const std::uint8_t> in, std::uint64_t expected, std::vector<std::uint8_t>& out, std::string& error) {
  ZSTD_DStream* stream = ZSTD_createDStream();
  if (stream == nullptr) {
    error = "zstd: no decompression stream";
    return false;
  }
  ZSTD_inBuffer input{in.data(), in.size(), 0};
  std::size_t produced = 0;
  std::size_t rc = 1;
  while (rc != 0) {
    if (produced == out.size() && out.size() < expected) grow(out, produced, expected);
    ZSTD_outBuffer output{out.data(), out.size(), produced};
    const std::size_t in_before = input.pos;
    rc = ZSTD_decompressStream(stream, &output, &input);
    if (ZSTD_isError(rc)) {
      error = std::string("zstd: ") + ZSTD_getErrorName(rc);
      ZSTD_freeDStream(stream);
      return false;
    }
    const bool progress = output.pos != produced || input.pos != in_before;
    produced = output.pos;
    if (!progress) break;  // input ended early or output full
  }
  ZSTD_freeDStream(stream);
  if (rc != 0) {
    error = "zstd: frame incomplete or longer than the chunk claims (" + std::to_string(expected) + " bytes)";
    return false;
  }
  return finished(produced, expected, "zstd", error);
}

}  // namespace

bool decompress(std::string_view method, std::span<const std::uint8_t> in, std::uint64_t expected_size,
                std::vector<std::uint8_t>& out, std::string& error) {
  if (expected_size > kMaxChunkBytes) {
    error = "chunk claims " + std::to_string(expected_size) + " bytes uncompressed";
    return false;
  }
  if (method.empty() || method == "none") {
    if (in.size() != expected_size) {
      error = "stored chunk of " + std::to_string(in.size()) + " bytes, header says " + std::to_string(expected_size);
      return false;
    }
    out.assign(in.begin(), in.end());
    return true;
  }
  if (expected_size == 0) {
    error = "compressed chunk claims 0 bytes";
    return false;
  }
  out.clear();
  bool ok = false;
  if (method == "bz2") ok = bz2(in, expected_size, out, error);
  else if (method == "lz4") ok = lz4(in, expected_size, out, error);
  else if (method == "zstd") ok = zstd(in, expected_size, out, error);
  else error = "unknown compression '" + std::string(method) + "'";
  if (ok) out.resize(static_cast<std::size_t>(expected_size));
  return ok;
}

}  // namespace licd::bag
