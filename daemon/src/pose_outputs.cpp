#include "licd/daemon/pose_outputs.hpp"

#include <chrono>
#include <mutex>
#include <stdexcept>

#include "licd/daemon/can_encoder.hpp"
#include "licd/daemon/log.hpp"
#include "licd/daemon/mavlink_companion.hpp"
#include "licd/daemon/pose_auth.hpp"
#include "licd/daemon/pose_datagram.hpp"
#include "licd/daemon/realtime.hpp"
#include "licd/daemon/socketcan_writer.hpp"
#include "licd/daemon/udp_sender.hpp"

namespace licd::daemon {
namespace {

constexpr std::int64_t kCanReopenNs = 5'000'000'000;  // retry a missing CAN interface every 5 s

UdpDestination destination(const std::string& host, std::uint16_t port, int ttl, const std::string& iface) {
  UdpDestination d;
  d.host = host;
  d.port = port;
  d.multicast_ttl = ttl;
  d.multicast_interface = iface;
  return d;
}

}  // namespace

struct PoseOutputs::Udp {
  PoseFormat format;
  UdpSender sender;
  std::vector<std::uint8_t> buffer;
  std::optional<PoseAuthKey> key;  // signs every datagram when set
};

namespace {
// Throws std::runtime_error naming the output when the key cannot be loaded (or is refused).
std::optional<PoseAuthKey> output_key(const UdpOutputConfig& u) {
  if (u.auth_key.empty()) return std::nullopt;
  std::string error;
  auto key = load_pose_auth_key(u.auth_key, error);
  if (!key) throw std::runtime_error("outputs.udp " + u.host + ":" + std::to_string(u.port) + ": " + error);
  return key;
}
}  // namespace

struct PoseOutputs::Mavlink {
  MavlinkCompanion companion;
};

struct PoseOutputs::Can {
  CanOutputConfig config;
  CanEncoder encoder;
  std::unique_ptr<SocketCanWriter> writer;
  std::int64_t next_due_ns = 0;
  std::int64_t next_open_ns = 0;
  mutable std::mutex error_mutex;
  std::string error;
  std::atomic<std::uint64_t> frames_sent{0}, frames_unsent{0};
};

PoseOutputs::PoseOutputs(const DaemonConfig& config) {
  for (const UdpOutputConfig& u : config.udp) {
    udp_.push_back(std::unique_ptr<Udp>(
        new Udp{u.format, UdpSender({destination(u.host, u.port, u.multicast_ttl, u.multicast_interface)}), {},
                output_key(u)}));
  }
  for (const MavlinkOutputConfig& m : config.mavlink) {
    mavlink_.push_back(std::unique_ptr<Mavlink>(new Mavlink{{m, load_mavlink_signing_key(m)}}));
  }
  for (const CanOutputConfig& c : config.can) {
    auto can = std::make_unique<Can>();
    can->config = c;
    can->encoder = CanEncoder({.fd = c.fd});
    can_.push_back(std::move(can));
  }
}

PoseOutputs::~PoseOutputs() = default;

void PoseOutputs::publish(const PoseRecord& pose, std::int64_t now_ns) {
  for (auto& u : udp_) {
    if (u->format == PoseFormat::kJson) {
      const std::string line = encode_pose_json(pose);
      u->sender.send({reinterpret_cast<const std::uint8_t*>(line.data()), line.size()});
    } else {
      u->buffer.clear();
      encode_pose_datagram(pose, u->buffer);
      if (u->key) append_pose_auth(u->buffer, *u->key);
      u->sender.send(u->buffer);
    }
  }
  for (auto& m : mavlink_) m->companion.send_pose(pose, now_ns);
}

std::int64_t PoseOutputs::can_cycle(const std::optional<PoseRecord>& pose, std::int64_t now_ns) {
  std::int64_t next = now_ns + 1'000'000'000;
  for (auto& c : can_) {
    if (now_ns >= c->next_due_ns) {
      if (!c->writer && now_ns >= c->next_open_ns) {
        std::string error;
        c->writer = SocketCanWriter::open(c->config.interface, c->config.fd, error);
        c->next_open_ns = now_ns + kCanReopenNs;
        std::lock_guard lock(c->error_mutex);
        if (!c->writer && error != c->error) log_line(LogPriority::kError, error);
        c->error = error;
      }
      if (pose) {
        for (const CanFrame& f : c->encoder.encode(*pose)) {
          const bool sent = c->writer && c->writer->write(f);
          (sent ? c->frames_sent : c->frames_unsent).fetch_add(1, std::memory_order_relaxed);
        }
      }
      const std::int64_t cycle = static_cast<std::int64_t>(c->config.cycle_ms) * 1'000'000;
      c->next_due_ns = (c->next_due_ns == 0 ? now_ns : c->next_due_ns) + cycle;
      if (c->next_due_ns <= now_ns) c->next_due_ns = now_ns + cycle;  // fell behind: no burst
    }
    next = std::min(next, c->next_due_ns);
  }
  return next;
}

std::string PoseOutputs::can_error() const {
  std::string out;
  for (const auto& c : can_) {
    std::lock_guard lock(c->error_mutex);
    if (!c->error.empty()) out += (out.empty() ? "" : "; ") + c->error;
  }
  return out;
}

void PoseOutputs::register_status(StatusBoard& board) {
  for (std::size_t i = 0; i < udp_.size(); ++i) {
    const std::string group = "outputs.udp[" + std::to_string(i) + "]";
    UdpSender* sender = &udp_[i]->sender;
    board.add_text(group, "endpoint", [sender] { return sender->counters()[0].endpoint; });
    board.add_number(group, "sent", [sender] { return static_cast<double>(sender->counters()[0].sent); });
    board.add_number(group, "dropped", [sender] { return static_cast<double>(sender->counters()[0].dropped); });
    board.add_number(group, "errors", [sender] { return static_cast<double>(sender->counters()[0].errors); });
  }
  for (std::size_t i = 0; i < mavlink_.size(); ++i) {
    mavlink_[i]->companion.register_status(board, "outputs.mavlink[" + std::to_string(i) + "]");
  }
  for (std::size_t i = 0; i < can_.size(); ++i) {
    const std::string group = "outputs.can[" + std::to_string(i) + "]";
    Can* c = can_[i].get();
    board.add_counter(group, "frames_sent", &c->frames_sent);
    board.add_counter(group, "frames_unsent", &c->frames_unsent);
    board.add_text(group, "error", [c] {
      std::lock_guard lock(c->error_mutex);
      return c->error;
    });
  }
}

OutputThreads::OutputThreads(PoseChannel& channel, PoseOutputs& outputs, ThreadRealtime realtime,
                             PoseSending sending)
    : channel_(channel), outputs_(outputs), realtime_(std::move(realtime)), sending_(sending) {
  if (sending_ == PoseSending::kOutputThread) pose_thread_ = std::thread([this] { pose_loop(); });
  if (outputs_.has_can()) can_thread_ = std::thread([this] { can_loop(); });
}

OutputThreads::~OutputThreads() {
  stop_.store(true);
  channel_.wake();
  if (pose_thread_.joinable()) pose_thread_.join();
  if (can_thread_.joinable()) can_thread_.join();
}

std::string OutputThreads::realtime_error() const {
  return realtime_done_.load(std::memory_order_acquire) ? realtime_error_ : std::string();
}

void OutputThreads::pose_loop() {
  realtime_error_ = apply_thread_realtime("outputs", realtime_);
  realtime_done_.store(true, std::memory_order_release);
  std::uint32_t seen = 0;  // the initial ticket: poses published before the thread ran are picked up
  std::optional<std::uint32_t> last_sequence;
  while (!stop_.load(std::memory_order_acquire)) {
    channel_.wait(seen);
    seen = channel_.ticket();
    const auto pose = channel_.latest();
    if (!pose || (last_sequence && pose->sequence == *last_sequence)) continue;
    // Sequences start at 0 (pose_record.hpp), so poses overwritten before this thread's first
    // read (a slow start under load) are counted as coalesced too.
    const std::uint32_t expected = last_sequence ? *last_sequence + 1 : 0;
    const std::uint32_t skipped = pose->sequence - expected;
    if (skipped < 0x80000000u) coalesced_.fetch_add(skipped, std::memory_order_relaxed);
    last_sequence = pose->sequence;
    outputs_.publish(*pose, monotonic_now_ns());
    if (pose->ingest_ns > 0) ingest_to_send_.add(monotonic_now_ns() - pose->ingest_ns);
    published_.fetch_add(1, std::memory_order_relaxed);
  }
}

void OutputThreads::can_loop() {
  apply_thread_realtime_or_warn("can", realtime_);  // its own thread: a refusal is logged here
  while (!stop_.load(std::memory_order_acquire)) {
    const std::int64_t next = outputs_.can_cycle(channel_.latest(), monotonic_now_ns());
    // Sleep in short slices so that stopping is prompt.
    const std::int64_t wait = std::min<std::int64_t>(next - monotonic_now_ns(), 50'000'000);
    if (wait > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(wait));
  }
}

void OutputThreads::register_status(StatusBoard& board) {
  if (sending_ == PoseSending::kByPublisher) return;  // the publisher reports what it sent
  board.add_counter("outputs", "published", &published_);
  board.add_counter("outputs", "coalesced", &coalesced_);
  register_latency_status(board, "latency.imu_to_send", &ingest_to_send_);
}

}  // namespace licd::daemon
