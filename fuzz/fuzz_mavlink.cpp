// Fuzz the MAVLink receive side (what an autopilot or anyone on the link can send licd): the
// stream parser unsigned and with a signing key, fed whole and in two pieces, and as a
// datagram; the decoders of what it delivers. Invariants: no crash/UB; a delivered message has
// a known id and a length within its bounds; counters account for every byte (the split feed
// delivers the same messages as the whole feed).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "licd/daemon/mavlink_messages.hpp"
#include "licd/daemon/mavlink_wire.hpp"

namespace {

using namespace licd::daemon;

std::vector<std::uint32_t> parse(MavlinkParser& parser, std::span<const std::uint8_t> bytes, std::size_t split) {
  std::vector<std::uint32_t> ids;
  const auto handler = [&ids](const MavlinkMessage& m) {
    const MavlinkMessageInfo* info = find_mavlink_message(m.id);
    if (info == nullptr || m.length > info->max_length || m.length == 0) std::abort();
    (void)decode_heartbeat(m);
    (void)decode_timesync(m);
    (void)decode_statustext(m);
    ids.push_back(m.id);
  };
  parser.feed(bytes.first(split), handler);
  parser.feed(bytes.subspan(split), handler);
  return ids;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  MavlinkParser whole, split;
  const auto a = parse(whole, bytes, size);
  const auto b = parse(split, bytes, size / 2);
  if (a != b || whole.counters().bytes != size) std::abort();

  MavlinkSecretKey key{};
  key.fill(0x42);
  MavlinkParser signed_only(key);
  (void)parse(signed_only, bytes, size / 3);
  if (signed_only.counters().messages > whole.counters().messages) std::abort();

  MavlinkParser datagram;
  datagram.feed_datagram(bytes, [](const MavlinkMessage&) {});
  return 0;
}
