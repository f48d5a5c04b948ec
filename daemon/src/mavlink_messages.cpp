#include "licd/daemon/mavlink_messages.hpp"

#include <algorithm>

#include "licd/daemon/wire.hpp"

namespace licd::daemon {

std::vector<std::uint8_t> encode_heartbeat(const MavlinkHeartbeat& m) {
  std::vector<std::uint8_t> out;
  wire::Writer w(out);
  w.put(m.custom_mode);
  w.put(m.type);
  w.put(m.autopilot);
  w.put(m.base_mode);
  w.put(m.system_status);
  w.put(m.mavlink_version);
  return out;
}

std::vector<std::uint8_t> encode_timesync(const MavlinkTimesync& m) {
  std::vector<std::uint8_t> out;
  wire::Writer w(out);
  w.put(m.tc1);
  w.put(m.ts1);
  w.put(m.target_system);  // extensions
  w.put(m.target_component);
  return out;
}

std::vector<std::uint8_t> encode_statustext(const MavlinkStatustext& m) {
  std::vector<std::uint8_t> out{m.severity};
  for (std::size_t i = 0; i < 50; ++i) out.push_back(i < m.text.size() ? static_cast<std::uint8_t>(m.text[i]) : 0);
  out.insert(out.end(), {0, 0, 0});  // extensions: id, chunk_seq (a single chunk)
  return out;
}

std::vector<std::uint8_t> encode_vision_position(const MavlinkVisionPosition& m) {
  std::vector<std::uint8_t> out;
  wire::Writer w(out);
  w.put(m.usec);
  for (float f : {m.x, m.y, m.z, m.roll, m.pitch, m.yaw}) w.put(f);
  for (float f : m.covariance) w.put(f);  // extensions
  w.put(m.reset_counter);
  return out;
}

std::vector<std::uint8_t> encode_vision_speed(const MavlinkVisionSpeed& m) {
  std::vector<std::uint8_t> out;
  wire::Writer w(out);
  w.put(m.usec);
  for (float f : {m.x, m.y, m.z}) w.put(f);
  for (float f : m.covariance) w.put(f);  // extensions
  w.put(m.reset_counter);
  return out;
}

std::optional<MavlinkHeartbeat> decode_heartbeat(const MavlinkMessage& m) {
  if (m.id != kMavlinkHeartbeatId) return std::nullopt;
  wire::Reader r(m.payload);
  MavlinkHeartbeat h;
  h.custom_mode = r.get<std::uint32_t>();
  h.type = r.get<std::uint8_t>();
  h.autopilot = r.get<std::uint8_t>();
  h.base_mode = r.get<std::uint8_t>();
  h.system_status = r.get<std::uint8_t>();
  h.mavlink_version = r.get<std::uint8_t>();
  return h;
}

std::optional<MavlinkTimesync> decode_timesync(const MavlinkMessage& m) {
  if (m.id != kMavlinkTimesyncId) return std::nullopt;
  wire::Reader r(m.payload);
  MavlinkTimesync t;
  t.tc1 = r.get<std::int64_t>();
  t.ts1 = r.get<std::int64_t>();
  t.target_system = r.get<std::uint8_t>();
  t.target_component = r.get<std::uint8_t>();
  return t;
}

std::optional<MavlinkStatustext> decode_statustext(const MavlinkMessage& m) {
  if (m.id != kMavlinkStatustextId) return std::nullopt;
  MavlinkStatustext s;
  s.severity = m.payload[0];
  const auto* text = reinterpret_cast<const char*>(m.payload.data() + 1);
  s.text.assign(text, std::find(text, text + 50, '\0'));
  return s;
}

}  // namespace licd::daemon
