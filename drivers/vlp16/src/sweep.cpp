#include "licd/drivers/vlp16/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace licd::vlp16 {

SweepAssembler::SweepAssembler(SweepConfig config, SweepCallback on_sweep, HostTimeFn to_host)
    : config_(config),
      on_sweep_(std::move(on_sweep)),
      to_host_(std::move(to_host)),
      cut_deg_(config.cut_azimuth_deg - 360.0 * std::floor(config.cut_azimuth_deg / 360.0)),
      continuity_(std::llround(config.max_gap_s * 1e9)) {}

PacketContinuity::Verdict PacketContinuity::check(ReturnMode mode, std::int64_t t_ns) {
  Verdict v;
  if (!newest_ns_) {
    take(mode, t_ns);
    return v;
  }
  v.gap_ns = t_ns - *newest_ns_;
  if (v.gap_ns < -max_step_back_ns_) {
    // Far older than reordering can make it: the sensor clock stepped back. Following it
    // beats dropping everything until the old time comes round again.
    ++clock_steps_;
    v.clock_step = true;
    v.gap_ns = 0;
    take(mode, t_ns);
    return v;
  }
  if (v.gap_ns <= 0) {
    v.accept = false;
    ++(v.gap_ns < 0 ? out_of_order_ : duplicates_);
    return v;
  }
  if (t_ns <= newest_last_firing_ns_) {
    // Its firings would interleave with the newest packet's: no real successor does that.
    v.accept = false;
    ++overlapping_;
    return v;
  }
  // The sensor stamps packets at a fixed period; rotation speed does not change it.
  const double period_ns = packet_period_us(mode) * 1e3;
  const auto periods = std::llround(static_cast<double>(v.gap_ns) / period_ns);
  v.lost = static_cast<std::uint64_t>(std::max<long long>(0, periods - 1));
  if (v.lost > 0) ++gaps_;
  lost_ += v.lost;
  take(mode, t_ns);
  return v;
}

void PacketContinuity::take(ReturnMode mode, std::int64_t t_ns) {
  newest_ns_ = t_ns;
  newest_last_firing_ns_ =
      t_ns + std::llround(firing_offset_us(mode, kBlocksPerPacket - 1, kChannelsPerBlock - 1) * 1e3);
}

void SweepAssembler::start(Building& b, std::int64_t stamp_ns, std::int64_t arrival_ns,
                           bool deliverable) {
  // Reuse a point buffer when one is at hand (left by the consumer or recycled): fresh
  // allocations of this size come as new pages, whose first touch dominates the cost.
  std::vector<LidarPoint> points = std::move(b.sweep.points);
  if (points.capacity() == 0 && !spare_points_.empty()) {
    points = std::move(spare_points_.back());
    spare_points_.pop_back();
  }
  // Not cleared: its elements become the sweep's slots (see Building).
  points.reserve(std::max(config_.reserve_points, last_sweep_size_ + last_sweep_size_ / 8));
  b.sweep = LidarSweep{};
  b.sweep.points = std::move(points);
  b.count = 0;
  b.sweep.stamp.sensor_ns = stamp_ns;
  b.sweep.stamp.arrival_ns = arrival_ns;
  b.sweep.stamp.host_ns = stamp_ns + b.host_minus_sensor_ns;
  b.active = true;
  b.deliverable = deliverable;
  b.got_points_from_packet = false;
}

void SweepAssembler::recycle(std::vector<LidarPoint>&& points) {
  if (spare_points_.size() < kMaxSpareBuffers && points.capacity() > 0) {
    spare_points_.push_back(std::move(points));
  }
}

// n writable points after the sweep's: grows the buffer only past its stale slots.
LidarPoint* SweepAssembler::slots(Building& b, std::size_t n) {
  std::vector<LidarPoint>& points = b.sweep.points;
  if (points.size() < b.count + n) points.resize(b.count + n);
  return points.data() + b.count;
}

void SweepAssembler::push(Building& b, const DecodedReturn& r, std::int64_t t_ns) {
  if (t_ns < b.sweep.stamp.sensor_ns) {
    ++stats_.returns_unplaced;  // a negative time offset would corrupt deskewing
    return;
  }
  // Filled in place: building it on the stack and copying it in stalls store forwarding.
  fill_lidar_point(*slots(b, 1), r.x, r.y, r.z, t_ns - b.sweep.stamp.sensor_ns, r.azimuth_deg,
                   r.distance_m, r.reflectivity, r.ring);
  ++b.count;
  b.got_points_from_packet = true;
}

void SweepAssembler::deliver(Building& b) {
  if (!b.active) return;
  b.active = false;
  if (!b.deliverable) {
    ++stats_.partial_dropped;
    return;
  }
  ++stats_.sweeps;
  if (b.sweep.has_gap()) ++stats_.sweeps_with_gap;
  b.sweep.points.resize(b.count);  // drops the stale slots; shrinking writes nothing
  last_sweep_size_ = b.count;
  if (on_sweep_) on_sweep_(std::move(b.sweep));
}

// True when the beam passes the cut azimuth at this return. Only returns later than every
// earlier one take part: in dual mode the second block of a pair repeats the firing times.
bool SweepAssembler::crosses_cut(const DecodedReturn& r, std::int64_t t_ns) {
  if (t_ns <= newest_return_ns_ && prev_rel_deg_ >= 0.0) return false;
  newest_return_ns_ = t_ns;
  double rel = r.azimuth_deg - cut_deg_;  // both in [0, 360)
  if (rel < 0.0) rel += 360.0;
  const bool crossed = prev_rel_deg_ >= 0.0 && prev_rel_deg_ - rel > 180.0;
  prev_rel_deg_ = rel;
  return crossed;
}

// Conservative: false only when no return of the packet can be the one that crosses the cut.
// Each block's returns lie in [rel0, rel0 + advance] (relative to the cut); if all of them and
// the previous return fit in less than 180 degrees without wrapping past 360, no step between
// consecutive returns drops by more than 180 degrees, which a crossing needs (crosses_cut).
bool SweepAssembler::may_cross_cut(const BlockBounds& bounds) const {
  if (prev_rel_deg_ < 0.0) return true;
  double lo = prev_rel_deg_, hi = prev_rel_deg_;
  for (std::size_t b = 0; b < kBlocksPerPacket; ++b) {
    double rel0 = bounds.azimuth_deg[b] - cut_deg_;
    if (rel0 < 0.0) rel0 += 360.0;
    const double rel1 = rel0 + bounds.advance_deg[b];
    if (rel1 >= 359.9) return true;  // margin for rounding: the exact path decides
    lo = std::min(lo, rel0);
    hi = std::max(hi, rel1);
  }
  return hi - lo > 179.9;
}

// Single-return packet without a cut: every return joins the current sweep in order (their
// times increase and follow every earlier firing), exactly as the per-return path would place
// them; the cut detector's state ends at the last return.
void SweepAssembler::append_uncut(const DecodedPacket& packet, std::int64_t packet_sensor_ns) {
  if (packet.count == 0) {
    end_uncut({}, packet_sensor_ns);
    return;
  }
  LidarPoint* out = uncut_slots();
  const std::int64_t base_ns = uncut_time_base_ns(packet_sensor_ns);
  for (const DecodedReturn& r : packet.view()) {
    fill_lidar_point(*out++, r.x, r.y, r.z, base_ns + r.time_offset_ns, r.azimuth_deg,
                     r.distance_m, r.reflectivity, r.ring);
  }
  const DecodedReturn& last = packet.returns[packet.count - 1];
  end_uncut(AppendedPoints{packet.count, last.time_offset_ns, last.azimuth_deg}, packet_sensor_ns);
}

void SweepAssembler::add(const DecodedPacket& packet, std::int64_t packet_sensor_ns,
                         std::int64_t arrival_ns) {
  switch (begin(packet.return_mode, packet.bounds, packet_sensor_ns, arrival_ns)) {
    case Placement::Dropped: return;
    case Placement::Uncut: append_uncut(packet, packet_sensor_ns); return;
    case Placement::PerReturn: place(packet, packet_sensor_ns, arrival_ns); return;
  }
}

SweepAssembler::Placement SweepAssembler::begin(ReturnMode mode, const BlockBounds& bounds,
                                                std::int64_t packet_sensor_ns,
                                                std::int64_t arrival_ns) {
  const PacketContinuity::Verdict verdict = continuity_.check(mode, packet_sensor_ns);
  stats_.out_of_order = continuity_.out_of_order();
  stats_.duplicates = continuity_.duplicates();
  stats_.overlapping = continuity_.overlapping();
  stats_.clock_steps = continuity_.clock_steps();
  if (!verdict.accept) return Placement::Dropped;
  if (verdict.clock_step) restart();
  const std::uint64_t lost = verdict.lost;
  const bool long_gap = static_cast<double>(verdict.gap_ns) > config_.max_gap_s * 1e9;
  ++stats_.packets;
  stats_.packets_lost = continuity_.lost();
  stats_.gaps = continuity_.gaps();

  const std::int64_t host_ns = to_host_ ? to_host_(packet_sensor_ns, arrival_ns) : packet_sensor_ns;
  current_.host_minus_sensor_ns = host_ns - packet_sensor_ns;
  if (!long_gap && current_.active &&
      static_cast<double>(packet_sensor_ns - current_.sweep.stamp.sensor_ns) > config_.max_sweep_s * 1e9) {
    ++stats_.overlong_dropped;
    current_.active = false;
  }
  if (long_gap) {
    // The beam may have turned past the cut unseen: close the sweep and restart here.
    ++stats_.long_gaps;
    current_.sweep.packets_lost += static_cast<std::uint32_t>(lost);
    deliver(current_);
    prev_rel_deg_ = -1.0;
  }
  if (!current_.active) {
    start(current_, packet_sensor_ns, arrival_ns, long_gap || config_.deliver_first_partial);
    if (long_gap) current_.sweep.packets_lost += static_cast<std::uint32_t>(lost);
  } else {
    current_.sweep.packets_lost += static_cast<std::uint32_t>(lost);
  }
  current_.got_points_from_packet = false;
  lost_before_packet_ = lost;
  // ~99% of packets: no per-return cut logic.
  return mode != ReturnMode::Dual && !may_cross_cut(bounds) ? Placement::Uncut
                                                            : Placement::PerReturn;
}

void SweepAssembler::end_uncut(const AppendedPoints& appended, std::int64_t packet_sensor_ns) {
  ++current_.sweep.packets;
  current_.count += appended.count;
  if (appended.count == 0) return;
  newest_return_ns_ = packet_sensor_ns + appended.last_time_offset_ns;
  double rel = appended.last_azimuth_deg - cut_deg_;
  if (rel < 0.0) rel += 360.0;
  prev_rel_deg_ = rel;
  current_.got_points_from_packet = true;
}

void SweepAssembler::place(const DecodedPacket& packet, std::int64_t packet_sensor_ns,
                           std::int64_t arrival_ns) {
  const std::uint64_t lost = lost_before_packet_;
  bool first_checked = true;
  for (const DecodedReturn& r : packet.view()) {
    const std::int64_t t_ns = packet_sensor_ns + r.time_offset_ns;
    const bool checked = t_ns > newest_return_ns_ || prev_rel_deg_ < 0.0;
    if (crosses_cut(r, t_ns)) begin_at_cut(t_ns, arrival_ns, first_checked ? lost : 0);
    if (checked) first_checked = false;
    Building& target = (finished_.active && t_ns < cut_time_ns_) ? finished_ : current_;
    push(target, r, t_ns);
  }
  const bool finished_got_points = finished_.active && finished_.got_points_from_packet;
  if (finished_.active) {
    if (finished_got_points) ++finished_.sweep.packets;
    deliver(finished_);
  }
  if (current_.got_points_from_packet || !finished_got_points) ++current_.sweep.packets;
}

// The beam crossed the cut at t_ns: the sweep in progress is complete (it is delivered when
// the packet ends, so that dual-return blocks fired before the cut still join it).
void SweepAssembler::begin_at_cut(std::int64_t t_ns, std::int64_t arrival_ns,
                                  std::uint64_t lost_just_before) {
  cut_time_ns_ = t_ns;
  if (finished_.active) {
    // A second cut inside one packet (garbage azimuths): the first sweep is complete.
    if (finished_.got_points_from_packet) ++finished_.sweep.packets;
    deliver(finished_);
  }
  if (current_.count == 0) {
    // Nothing before the cut in this sweep (it began with this packet): it starts here.
    current_.deliverable = true;
    current_.sweep.stamp.sensor_ns = t_ns;
    current_.sweep.stamp.host_ns = t_ns + current_.host_minus_sensor_ns;
    return;
  }
  std::swap(finished_, current_);
  current_.host_minus_sensor_ns = finished_.host_minus_sensor_ns;
  start(current_, t_ns, arrival_ns, true);
  // A gap right before the cut left both sweeps incomplete.
  current_.sweep.packets_lost += static_cast<std::uint32_t>(lost_just_before);
}

// The sensor clock stepped back: the sweep in progress lost its time base.
void SweepAssembler::restart() {
  if (current_.active) ++stats_.partial_dropped;
  current_.active = false;
  prev_rel_deg_ = -1.0;
}

void SweepAssembler::flush() {
  if (current_.active) current_.deliverable = true;
  deliver(current_);
}

}  // namespace licd::vlp16
