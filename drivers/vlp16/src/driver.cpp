#include "licd/drivers/vlp16/driver.hpp"

#include <numeric>

namespace licd::vlp16 {

std::uint64_t DriverStats::data_rejected_total() const {
  return std::accumulate(data_rejected.begin(), data_rejected.end(), std::uint64_t{0});
}
std::uint64_t DriverStats::position_rejected_total() const {
  return std::accumulate(position_rejected.begin(), position_rejected.end(), std::uint64_t{0});
}

Vlp16Driver::Vlp16Driver(DriverConfig config, SweepCallback on_sweep,
                         PositionCallback on_position, HostTimeFn to_host)
    : config_(config),
      on_position_(std::move(on_position)),
      decoder_(config.decoder),
      assembler_(config.sweep, std::move(on_sweep),
                 [this, to_host = std::move(to_host)](std::int64_t sensor_ns, std::int64_t arrival_ns) {
                   const std::int64_t host_ns = to_host ? to_host(sensor_ns, arrival_ns) : sensor_ns;
                   host_minus_sensor_ns_ = host_ns - sensor_ns;
                   return host_ns;
                 }) {}

void Vlp16Driver::on_datagram(const Datagram& datagram) {
  // The port decides when known; otherwise (raw files) the size does.
  const bool data = datagram.dst_port != 0 ? datagram.dst_port == config_.data_port
                                           : datagram.payload.size() == kDataPacketSize;
  const bool position = datagram.dst_port != 0
                            ? datagram.dst_port == config_.position_port
                            : datagram.payload.size() == kPositionPacketSize;
  if (data) on_data(datagram);
  else if (position) on_position(datagram);
  else ++stats_.other_datagrams;
}

void Vlp16Driver::on_data(const Datagram& datagram) {
  const ParseStatus status = parse_data_packet(datagram.payload, raw_);
  if (status != ParseStatus::Ok) {
    ++stats_.data_rejected[static_cast<std::size_t>(status)];
    return;
  }
  ++stats_.data_packets;
  const std::int64_t t_ns = data_time_.resolve(raw_.timestamp_us, datagram.utc_ns);
  decoder_.block_bounds(raw_, bounds_);
  switch (assembler_.begin(raw_.return_mode, bounds_, t_ns, datagram.arrival_ns)) {
    case SweepAssembler::Placement::Uncut: {
      // Most packets: straight from the wire into the sweep, no DecodedReturns in between.
      const AppendedPoints appended = decoder_.decode_points(
          raw_, assembler_.uncut_time_base_ns(t_ns), assembler_.uncut_slots());
      assembler_.end_uncut(appended, t_ns);
      break;
    }
    case SweepAssembler::Placement::PerReturn:
      decoder_.decode(raw_, decoded_);
      assembler_.place(decoded_, t_ns, datagram.arrival_ns);
      break;
    case SweepAssembler::Placement::Dropped:
      decoder_.decode(raw_, decoded_);  // still decoded: the decoder's counts cover every packet
      break;
  }
}

void Vlp16Driver::on_position(const Datagram& datagram) {
  const ParseStatus status = parse_position_packet(datagram.payload, position_.raw);
  if (status != ParseStatus::Ok) {
    ++stats_.position_rejected[static_cast<std::size_t>(status)];
    return;
  }
  ++stats_.position_packets;
  const std::int64_t t_ns = position_time_.resolve(position_.raw.timestamp_us, datagram.utc_ns);
  position_.stamp.sensor_ns = t_ns;
  position_.stamp.arrival_ns = datagram.arrival_ns;
  // Same clock as the data packets: reuse their translation rather than feeding the
  // translator a second stream with another latency.
  position_.stamp.host_ns = t_ns + host_minus_sensor_ns_;
  position_.nmea_status = parse_nmea(position_.raw.nmea, position_.nmea);
  if (position_.nmea_status != NmeaStatus::Ok && position_.nmea_status != NmeaStatus::Empty) {
    ++stats_.nmea_errors;
  }
  position_.gps_utc_ns.reset();
  if (position_.nmea.kind == NmeaSentence::Kind::Rmc) {
    position_.gps_utc_ns = rmc_utc_ns(position_.nmea.rmc);
  }
  if (on_position_) on_position_(position_);
}

void Vlp16Driver::finish() { assembler_.flush(); }

DriverStats Vlp16Driver::stats() const {
  DriverStats s = stats_;
  s.decoder = decoder_.stats();
  s.sweep = assembler_.stats();
  s.hour_rollovers = data_time_.rollovers();
  return s;
}

}  // namespace licd::vlp16
