#pragma once
// Packets -> 360-degree sweeps cut at a configurable azimuth. Lost, duplicate and
// out-of-order packets are detected from the packet timestamps (the sensor stamps packets at
// a fixed period: 1327.104 us single return, 663.552 us dual) and counted; a sweep with a gap
// is delivered with LidarSweep::packets_lost > 0.
//
// Invariant: every delivered point has 0 <= time_offset_s <= the sweep's span (its latest
// point). Time that does not move forward is never placed:
//  - a packet stamped at or before the newest one (reordered, duplicate), or inside the
//    newest one's firings (a real sensor never overlaps its packets), is dropped and counted;
//  - a packet more than max_gap_s older than the newest one is a sensor clock step (PPS lock,
//    reboot), not reordering: counted, the sweep in progress (whose time base ended) is
//    dropped and assembly restarts as at stream start, so no sweep mixes two time bases;
//  - a return fired before the start of the only sweep it could join (dual-return blocks
//    after a cut in garbage azimuths) is dropped and counted;
//  - a sweep that has not reached the cut within max_sweep_s (stalled motor, garbage
//    azimuths) is not a turn: dropped and counted, which also bounds its memory.
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "licd/core/measurements.hpp"
#include "licd/drivers/vlp16/decoder.hpp"

namespace licd::vlp16 {

// Packet continuity from the timestamps: lost, duplicate and out-of-order packets.
class PacketContinuity {
 public:
  struct Verdict {
    bool accept = true;       // false: duplicate, older than or inside the newest packet
    bool clock_step = false;  // accepted, but the clock stepped back: a new time base
    std::uint64_t lost = 0;   // packets missing right before this one
    std::int64_t gap_ns = 0;  // time since the newest packet (0 for the first)
  };
  // A packet older than the newest by more than max_step_back_ns is a clock step.
  explicit PacketContinuity(std::int64_t max_step_back_ns = 200'000'000)
      : max_step_back_ns_(max_step_back_ns) {}
  Verdict check(ReturnMode mode, std::int64_t packet_sensor_ns);

  std::uint64_t lost() const { return lost_; }
  std::uint64_t gaps() const { return gaps_; }  // places where packets were lost
  std::uint64_t out_of_order() const { return out_of_order_; }
  std::uint64_t duplicates() const { return duplicates_; }
  std::uint64_t overlapping() const { return overlapping_; }  // inside the newest's firings
  std::uint64_t clock_steps() const { return clock_steps_; }

 private:
  void take(ReturnMode mode, std::int64_t t_ns);

  std::int64_t max_step_back_ns_;
  std::optional<std::int64_t> newest_ns_;
  std::int64_t newest_last_firing_ns_ = 0;
  std::uint64_t lost_ = 0, gaps_ = 0, out_of_order_ = 0, duplicates_ = 0, overlapping_ = 0,
                clock_steps_ = 0;
};

struct SweepConfig {
  double cut_azimuth_deg = 0.0;  // a sweep starts when the beam crosses this azimuth
  double max_gap_s = 0.2;        // a silence longer than this ends the sweep (5 Hz = 0.2 s)
  double max_sweep_s = 0.5;      // no cut for this long: not a turn (5 Hz takes 0.2 s)
  bool deliver_first_partial = false;  // the stream's first sweep starts mid-turn
  std::size_t reserve_points = 32768;
};

struct SweepStats {
  std::uint64_t packets = 0;        // accepted into sweeps
  std::uint64_t packets_lost = 0;   // missing between accepted packets
  std::uint64_t gaps = 0;           // places where packets were lost
  std::uint64_t out_of_order = 0;   // older than the newest packet: dropped
  std::uint64_t duplicates = 0;     // same timestamp as the newest packet: dropped
  std::uint64_t overlapping = 0;    // stamped inside the newest packet's firings: dropped
  std::uint64_t clock_steps = 0;    // sensor time stepped back: assembly restarted
  std::uint64_t returns_unplaced = 0;  // fired before the sweep they could join: dropped
  std::uint64_t overlong_dropped = 0;  // no cut within max_sweep_s: dropped
  std::uint64_t long_gaps = 0;      // silences longer than max_gap_s
  std::uint64_t sweeps = 0;         // delivered
  std::uint64_t sweeps_with_gap = 0;
  std::uint64_t partial_dropped = 0;  // first sweep of the stream (or after a clock step)
};

using SweepCallback = std::function<void(LidarSweep&&)>;
// Maps a sensor time onto the host monotonic base; called once per packet with the packet's
// sensor time and arrival time (so a translator can also learn from it). Empty: identity.
using HostTimeFn = std::function<std::int64_t(std::int64_t sensor_ns, std::int64_t arrival_ns)>;

class SweepAssembler {
 public:
  SweepAssembler(SweepConfig config, SweepCallback on_sweep, HostTimeFn to_host = {});

  // packet_sensor_ns: absolute sensor time of the packet timestamp (HourTimeResolver).
  void add(const DecodedPacket& packet, std::int64_t packet_sensor_ns, std::int64_t arrival_ns);

  // The same in two steps, so that a packet without the cut goes straight from the wire into
  // the sweep (PacketDecoder::decode_points) without DecodedReturns:
  //   switch (begin(...)) { Dropped: nothing; Uncut: decode_points into uncut_slots() from
  //   uncut_time_base_ns(), then end_uncut(); PerReturn: decode, then place(). }
  enum class Placement { Dropped, Uncut, PerReturn };
  Placement begin(ReturnMode mode, const BlockBounds& bounds, std::int64_t packet_sensor_ns,
                  std::int64_t arrival_ns);
  // Room for one packet's returns after the points of the sweep in progress (not
  // zero-filled: slots left from a recycled buffer are overwritten); end_uncut() keeps them.
  LidarPoint* uncut_slots() { return slots(current_, kReturnsPerPacket); }
  std::int64_t uncut_time_base_ns(std::int64_t packet_sensor_ns) const {
    return packet_sensor_ns - current_.sweep.stamp.sensor_ns;
  }
  void end_uncut(const AppendedPoints& appended, std::int64_t packet_sensor_ns);
  void place(const DecodedPacket& packet, std::int64_t packet_sensor_ns, std::int64_t arrival_ns);
  // Delivers the sweep in progress (end of stream), flagged as it stands.
  void flush();
  // Optional: hand a consumed sweep's point buffer back, so that steady state allocates
  // nothing at all (a buffer the consumer leaves in the delivered sweep is reused too).
  void recycle(std::vector<LidarPoint>&& points);
  const SweepStats& stats() const { return stats_; }

 private:
  struct Building {
    // sweep.points is kept at least `count` long while building, and trimmed to it when
    // delivered: points past `count` are stale slots, overwritten rather than zero-filled
    // (value-initializing ~10 KB per packet cost ~0.2 us).
    LidarSweep sweep;
    std::size_t count = 0;  // points of the sweep so far
    std::int64_t host_minus_sensor_ns = 0;
    bool active = false;
    bool deliverable = false;  // began at the cut or after a counted gap
    bool got_points_from_packet = false;
  };

  void start(Building& b, std::int64_t stamp_ns, std::int64_t arrival_ns, bool deliverable);
  static LidarPoint* slots(Building& b, std::size_t n);
  void push(Building& b, const DecodedReturn& r, std::int64_t t_ns);
  void deliver(Building& b);
  bool crosses_cut(const DecodedReturn& r, std::int64_t t_ns);
  bool may_cross_cut(const BlockBounds& bounds) const;
  void append_uncut(const DecodedPacket& packet, std::int64_t packet_sensor_ns);
  void begin_at_cut(std::int64_t t_ns, std::int64_t arrival_ns, std::uint64_t lost_just_before);
  void restart();

  SweepConfig config_;
  SweepCallback on_sweep_;
  HostTimeFn to_host_;
  double cut_deg_;  // cut azimuth in [0, 360)
  SweepStats stats_;
  Building current_;
  Building finished_;  // cut inside the current packet: kept until the packet ends
  PacketContinuity continuity_;
  static constexpr std::size_t kMaxSpareBuffers = 4;
  std::vector<std::vector<LidarPoint>> spare_points_;
  std::int64_t cut_time_ns_ = 0;  // of a cut inside the packet being added
  std::int64_t newest_return_ns_ = 0;
  double prev_rel_deg_ = -1.0;  // < 0: no previous return
  std::size_t last_sweep_size_ = 0;
  std::uint64_t lost_before_packet_ = 0;  // between begin() and place()
};

}  // namespace licd::vlp16
