#include "licd/daemon/mavlink_companion.hpp"

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "licd/daemon/mavlink_odometry.hpp"

namespace licd::daemon {
namespace {

constexpr std::int64_t kHeartbeatPeriodNs = 1'000'000'000;   // MAVLink's 1 Hz
constexpr std::int64_t kTimesyncPeriodNs = 250'000'000;      // 4 Hz: ~140 B/s, converges in a second
constexpr std::int64_t kPoseStaleNs = 1'000'000'000;         // no pose this long: lost
constexpr auto kReceiveSlice = std::chrono::milliseconds(20);
constexpr std::int64_t kAutopilotSilenceNs = 3'000'000'000;  // the autopilot followed is gone

bool is_autopilot(const MavlinkHeartbeat& h) {
  return h.autopilot != kMavAutopilotInvalid && h.type != kMavTypeGcs && h.type != kMavTypeOnboardController;
}

LogPriority log_priority_for(std::uint8_t mav_severity) {
  return static_cast<LogPriority>(std::min<int>(mav_severity, 7));  // both are RFC 5424 levels
}

}  // namespace

std::uint8_t mav_state_for(std::optional<TrackingStatus> status) {
  if (!status) return kMavStateCritical;
  switch (*status) {
    case TrackingStatus::kInitializing: return kMavStateStandby;
    case TrackingStatus::kTracking:
    case TrackingStatus::kDegraded:
    case TrackingStatus::kRecovering: return kMavStateActive;  // still an estimate; ODOMETRY.quality says how good
    case TrackingStatus::kLost: return kMavStateCritical;
  }
  return kMavStateCritical;
}

std::optional<MavlinkSecretKey> load_mavlink_signing_key(const MavlinkOutputConfig& config) {
  std::string path = config.signing_key_file;
  if (!config.signing_credential.empty()) {
    const char* dir = std::getenv("CREDENTIALS_DIRECTORY");
    if (dir == nullptr) {
      throw std::runtime_error("outputs.mavlink: signing_credential " + config.signing_credential +
                               ": $CREDENTIALS_DIRECTORY is not set (LoadCredential= in the unit)");
    }
    path = (std::filesystem::path(dir) / config.signing_credential).string();
  }
  if (path.empty()) return std::nullopt;
  std::string error;
  auto key = read_mavlink_key_file(path, error);
  if (!key) throw std::runtime_error("outputs.mavlink: " + error);
  return key;
}

MavlinkCompanion::MavlinkCompanion(const MavlinkOutputConfig& config, std::optional<MavlinkSecretKey> key)
    : config_(config),
      link_(open_mavlink_link(config)),
      framer_(config.system_id == 0 ? 1 : config.system_id, config.component_id),
      parser_(key),
      period_ns_(static_cast<std::int64_t>(1e9 / config.rate_hz)) {
  if (key) framer_.enable_signing(*key, config.signing_link_id);
  thread_ = std::jthread([this](std::stop_token stop) { run(stop); });
}

MavlinkCompanion::~MavlinkCompanion() {
  thread_.request_stop();
  if (thread_.joinable()) thread_.join();
}

void MavlinkCompanion::send_pose(const PoseRecord& pose, std::int64_t now_ns) {
  last_status_.store(static_cast<int>(pose.status), std::memory_order_relaxed);
  last_pose_ns_.store(now_ns, std::memory_order_relaxed);
  // A small tolerance so that 400 Hz poses and a 50 Hz rate give exactly every 8th pose.
  if (last_pose_sent_ns_ != INT64_MIN && now_ns - last_pose_sent_ns_ < period_ns_ - period_ns_ / 20) return;
  last_pose_sent_ns_ = now_ns;
  if (config_.messages != MavlinkMessages::kVisionEstimates) link_->send(frame_odometry(framer_, pose));
  if (config_.messages != MavlinkMessages::kOdometry) {
    link_->send(frame_vision_position(framer_, pose));
    link_->send(frame_vision_speed(framer_, pose));
  }
  pose_frames_.fetch_add(1, std::memory_order_relaxed);
}

TimesyncEstimate MavlinkCompanion::timesync() const {
  std::lock_guard lock(status_mutex_);
  return timesync_published_;
}

void MavlinkCompanion::run(std::stop_token stop) {
  const auto handler = [this](std::span<const std::uint8_t> bytes, std::int64_t rx_ns) { on_bytes(bytes, rx_ns); };
  while (!stop.stop_requested()) {
    link_->receive(kReceiveSlice, handler);
    send_due(monotonic_now_ns());
    std::lock_guard lock(status_mutex_);
    timesync_published_ = timesync_.estimate();
    timesync_counters_ = timesync_.counters();
    parser_published_ = parser_.counters();
  }
}

void MavlinkCompanion::on_bytes(std::span<const std::uint8_t> bytes, std::int64_t rx_ns) {
  const auto handler = [this, rx_ns](const MavlinkMessage& m) { on_message(m, rx_ns); };
  if (link_->is_datagram()) parser_.feed_datagram(bytes, handler);
  else parser_.feed(bytes, handler);
}

void MavlinkCompanion::on_message(const MavlinkMessage& m, std::int64_t rx_ns) {
  if (m.system_id == framer_.system_id() && m.component_id == framer_.component_id()) return;  // our own, looped back
  if (auto h = decode_heartbeat(m)) on_heartbeat(m, *h);
  else if (auto t = decode_timesync(m)) on_timesync(m, *t, rx_ns);
  else if (auto s = decode_statustext(m)) on_statustext(m, *s);
  // Anything else in the table (another component's ODOMETRY, ...) is not for licd.
}

void MavlinkCompanion::on_heartbeat(const MavlinkMessage& m, const MavlinkHeartbeat& h) {
  if (!is_autopilot(h)) return;
  const std::int64_t now = monotonic_now_ns();
  // While the autopilot followed is alive, another system's HEARTBEAT does not take the link
  // over (a second vehicle or a spoofer on the network); after its silence it may.
  const int current = autopilot_system_.load();
  if (current != 0 && current != m.system_id && now - last_autopilot_heartbeat_ns_ < kAutopilotSilenceNs) {
    other_autopilots_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  last_autopilot_heartbeat_ns_ = now;
  heartbeats_received_.fetch_add(1, std::memory_order_relaxed);
  if (autopilot_system_.exchange(m.system_id) != m.system_id || autopilot_component_.exchange(m.component_id) != m.component_id) {
    log_line(LogPriority::kNotice, "mavlink: autopilot system " + std::to_string(m.system_id) + " component " +
                                       std::to_string(m.component_id) + " (MAV_AUTOPILOT " + std::to_string(h.autopilot) +
                                       ", MAV_TYPE " + std::to_string(h.type) + ")");
  }
  if (config_.system_id == 0) framer_.set_system_id(m.system_id);
  if (link_->is_datagram() && config_.host.empty()) link_->adopt_sender();
}

void MavlinkCompanion::on_timesync(const MavlinkMessage& m, const MavlinkTimesync& t, std::int64_t rx_ns) {
  if (t.tc1 == 0) {  // a request: answer at once, in licd's clock
    MavlinkTimesync answer;
    answer.tc1 = monotonic_now_ns();
    answer.ts1 = t.ts1;
    answer.target_system = m.system_id;
    answer.target_component = m.component_id;
    if (link_->reply(framer_.frame(*find_mavlink_message(kMavlinkTimesyncId), encode_timesync(answer)))) {
      timesync_answered_.fetch_add(1, std::memory_order_relaxed);
    }
    return;
  }
  // An answer: to one of licd's own recent requests (other components' answers are not).
  const bool for_us = (t.target_system == 0 && t.target_component == 0) ||
                      (t.target_system == framer_.system_id() && t.target_component == framer_.component_id());
  if (!for_us || std::find(pending_ts1_.begin(), pending_ts1_.end(), t.ts1) == pending_ts1_.end()) return;
  timesync_.add(t.ts1, t.tc1, rx_ns);
}

void MavlinkCompanion::on_statustext(const MavlinkMessage& m, const MavlinkStatustext& s) {
  statustexts_.fetch_add(1, std::memory_order_relaxed);
  log_limited(statustext_log_, log_priority_for(s.severity),
              "mavlink: system " + std::to_string(m.system_id) + ": " + s.text, monotonic_now_ns());
}

void MavlinkCompanion::send_due(std::int64_t now_ns) {
  if (!link_->has_peer()) return;  // discovery: nobody to talk to yet
  if (now_ns >= next_heartbeat_ns_) send_heartbeat(now_ns);
  if (now_ns >= next_timesync_ns_ && autopilot_system_.load() != 0) send_timesync_request(now_ns);
}

void MavlinkCompanion::send_heartbeat(std::int64_t now_ns) {
  const int status = last_status_.load(std::memory_order_relaxed);
  std::optional<TrackingStatus> tracking;
  if (status < 0) tracking = TrackingStatus::kInitializing;  // no pose yet: starting
  else if (now_ns - last_pose_ns_.load(std::memory_order_relaxed) <= kPoseStaleNs) tracking = static_cast<TrackingStatus>(status);
  MavlinkHeartbeat h;
  h.system_status = mav_state_for(tracking);
  if (link_->send(framer_.frame(*find_mavlink_message(kMavlinkHeartbeatId), encode_heartbeat(h)))) {
    heartbeats_sent_.fetch_add(1, std::memory_order_relaxed);
  }
  next_heartbeat_ns_ = (next_heartbeat_ns_ == 0 ? now_ns : next_heartbeat_ns_) + kHeartbeatPeriodNs;
  if (next_heartbeat_ns_ <= now_ns) next_heartbeat_ns_ = now_ns + kHeartbeatPeriodNs;
}

void MavlinkCompanion::send_timesync_request(std::int64_t now_ns) {
  MavlinkTimesync request;
  request.ts1 = monotonic_now_ns();
  request.target_system = static_cast<std::uint8_t>(autopilot_system_.load());
  request.target_component = static_cast<std::uint8_t>(autopilot_component_.load());
  pending_ts1_[pending_next_++ % pending_ts1_.size()] = request.ts1;
  link_->send(framer_.frame(*find_mavlink_message(kMavlinkTimesyncId), encode_timesync(request)));
  next_timesync_ns_ = now_ns + kTimesyncPeriodNs;
}

void MavlinkCompanion::register_status(StatusBoard& board, const std::string& group) {
  MavlinkCompanion* c = this;
  const MavlinkLinkCounters& n = link_->counters();
  board.add_text(group, "transport", [c] { return std::string(c->link_->is_datagram() ? "udp" : "serial"); });
  board.add_text(group, "local", [c] { return c->link_->local(); });
  board.add_text(group, "peer", [c] { return c->link_->peer(); });
  board.add_counter(group, "frames", &pose_frames_);
  board.add_counter(group, "frames_sent", &n.frames_sent);
  board.add_counter(group, "bytes_sent", &n.bytes_sent);
  board.add_counter(group, "dropped", &n.dropped);
  board.add_counter(group, "errors", &n.errors);
  board.add_counter(group, "bytes_received", &n.bytes_received);
  board.add_counter(group, "reconnects", &n.reconnects);
  board.add_number(group, "system_id", [c] { return static_cast<double>(c->framer_.system_id()); });
  board.add_number(group, "autopilot_system", [c] { return static_cast<double>(c->autopilot_system_.load()); });
  board.add_counter(group, "heartbeats_received", &heartbeats_received_);
  board.add_counter(group, "heartbeats_sent", &heartbeats_sent_);
  board.add_counter(group, "other_autopilots", &other_autopilots_);  // HEARTBEATs of systems not followed
  board.add_counter(group, "timesync_answered", &timesync_answered_);
  board.add_counter(group, "statustexts", &statustexts_);
  board.add_text(group, "signing", [c] { return std::string(c->framer_.signing() ? "on" : "off"); });
  const auto parser_number = [c](std::uint64_t MavlinkParserCounters::*field) {
    return [c, field] {
      std::lock_guard lock(c->status_mutex_);
      return static_cast<double>(c->parser_published_.*field);
    };
  };
  board.add_number(group, "rx_messages", parser_number(&MavlinkParserCounters::messages));
  board.add_number(group, "rx_ignored", parser_number(&MavlinkParserCounters::ignored));
  board.add_number(group, "rx_crc_errors", parser_number(&MavlinkParserCounters::crc_errors));
  board.add_number(group, "rx_length_errors", parser_number(&MavlinkParserCounters::length_errors));
  board.add_number(group, "rx_bad_signatures", parser_number(&MavlinkParserCounters::bad_signatures));
  board.add_number(group, "rx_replayed", parser_number(&MavlinkParserCounters::replayed));
  board.add_number(group, "rx_unsigned_rejected", parser_number(&MavlinkParserCounters::unsigned_rejected));
  board.add_number(group, "rx_discarded_bytes", parser_number(&MavlinkParserCounters::discarded_bytes));
  const std::string ts = group + ".timesync";
  const auto estimate = [c](auto read) {
    return [c, read] {
      std::lock_guard lock(c->status_mutex_);
      return c->timesync_published_.valid ? read(c->timesync_published_) : std::nan("");
    };
  };
  board.add_number(ts, "offset_ms", estimate([](const TimesyncEstimate& e) { return e.offset_ns / 1e6; }));
  board.add_number(ts, "uncertainty_ms", estimate([](const TimesyncEstimate& e) { return e.uncertainty_ns / 1e6; }));
  board.add_number(ts, "asymmetry_bound_ms", estimate([](const TimesyncEstimate& e) { return e.asymmetry_bound_ns / 1e6; }));
  board.add_number(ts, "rtt_ms", estimate([](const TimesyncEstimate& e) { return e.rtt_ns / 1e6; }));
  board.add_number(ts, "skew_ppm", estimate([](const TimesyncEstimate& e) { return e.skew * 1e6; }));
  board.add_number(ts, "samples", [c] {
    std::lock_guard lock(c->status_mutex_);
    return static_cast<double>(c->timesync_published_.samples);
  });
  board.add_number(ts, "rejected_rtt", [c] {
    std::lock_guard lock(c->status_mutex_);
    return static_cast<double>(c->timesync_counters_.rejected_rtt);
  });
  board.add_number(ts, "rejected_outliers", [c] {
    std::lock_guard lock(c->status_mutex_);
    return static_cast<double>(c->timesync_counters_.rejected_outlier);
  });
}

}  // namespace licd::daemon
