// Fuzz the authenticated pose stream's receiving side: trailer parsing and HMAC verification.
// Invariants: no crash/UB; nothing that was not signed with the key verifies (the fuzzer
// cannot find an HMAC-SHA256 collision); a datagram signed here always verifies.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string>
#include <vector>

#include "licd/daemon/pose_auth.hpp"
#include "licd/daemon/pose_stream_checker.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace licd::daemon;
  static const PoseAuthKey key = [] {
    std::string error;
    const std::string secret = "fuzzing-key-0123456789abcdef";
    return *make_pose_auth_key({reinterpret_cast<const std::uint8_t*>(secret.data()), secret.size()}, error);
  }();
  const std::span<const std::uint8_t> bytes(data, size);
  if (verify_pose_auth(bytes, key).verdict == PoseAuthVerdict::kAuthentic) std::abort();
  PoseStreamChecker checker;
  checker.require_key(key);
  checker.feed(bytes);
  if (checker.stats().valid != 0) std::abort();
  // Signed with the key (length field patched to the size), it verifies.
  if (size >= 8 && size <= 0xFFFF) {
    std::vector<std::uint8_t> own(data, data + size);
    own[6] = static_cast<std::uint8_t>(size & 0xFF);
    own[7] = static_cast<std::uint8_t>(size >> 8);
    append_pose_auth(own, key);
    const PoseAuthResult r = verify_pose_auth(own, key);
    if (r.verdict != PoseAuthVerdict::kAuthentic || r.datagram.size() != size) std::abort();
  }
  return 0;
}
