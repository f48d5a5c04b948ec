#pragma once
// The VLP-16 driver: datagrams (from any source) -> validated packets -> absolute time ->
// decoded returns -> sweeps, plus position packets with their NMEA sentence. Every rejection
// is counted by reason. Not thread-safe: feed it from one thread (the source's).
#include <array>
#include <cstdint>
#include <functional>

#include "licd/core/measurements.hpp"
#include "licd/drivers/vlp16/decoder.hpp"
#include "licd/drivers/vlp16/nmea.hpp"
#include "licd/drivers/vlp16/source.hpp"
#include "licd/drivers/vlp16/sweep.hpp"
#include "licd/drivers/vlp16/time.hpp"

namespace licd::vlp16 {

struct DriverConfig {
  DecoderConfig decoder;
  SweepConfig sweep;
  std::uint16_t data_port = kDataPort;
  std::uint16_t position_port = kPositionPort;
};

struct PositionMeasurement {
  Stamp stamp;  // sensor_ns = resolved packet time; host_ns with the latest data packet's
                // sensor-to-host offset (identity before the first data packet)
  RawPositionPacket raw;
  NmeaStatus nmea_status = NmeaStatus::Empty;
  NmeaSentence nmea;
  std::optional<std::int64_t> gps_utc_ns;  // from a valid $GPRMC with date
};
using PositionCallback = std::function<void(const PositionMeasurement&)>;

struct DriverStats {
  std::uint64_t data_packets = 0;      // accepted
  std::uint64_t position_packets = 0;  // accepted
  std::uint64_t other_datagrams = 0;   // neither port nor size of a VLP-16 packet
  std::array<std::uint64_t, kParseStatusCount> data_rejected{};      // by ParseStatus
  std::array<std::uint64_t, kParseStatusCount> position_rejected{};  // by ParseStatus
  std::uint64_t nmea_errors = 0;  // sentences present but not parsed (bad checksum, ...)
  std::uint64_t hour_rollovers = 0;
  DecoderStats decoder;
  SweepStats sweep;

  std::uint64_t data_rejected_total() const;
  std::uint64_t position_rejected_total() const;
};

// to_host is called once per accepted data packet with (packet sensor time, arrival time);
// a licd::ClockTranslator plugs in as [&](s, a) { return translator.observe(s, a); }.
class Vlp16Driver {
 public:
  Vlp16Driver(DriverConfig config, SweepCallback on_sweep, PositionCallback on_position = {},
              HostTimeFn to_host = {});
  Vlp16Driver(const Vlp16Driver&) = delete;  // the sweep assembler calls back into it
  Vlp16Driver& operator=(const Vlp16Driver&) = delete;

  void on_datagram(const Datagram& datagram);
  void finish();  // end of stream: deliver the sweep in progress
  // Returns a consumed sweep's point buffer for reuse (see SweepAssembler::recycle).
  void recycle(std::vector<LidarPoint>&& points) { assembler_.recycle(std::move(points)); }
  DriverStats stats() const;

 private:
  void on_data(const Datagram& datagram);
  void on_position(const Datagram& datagram);

  DriverConfig config_;
  PositionCallback on_position_;
  std::int64_t host_minus_sensor_ns_ = 0;  // of the latest data packet
  PacketDecoder decoder_;
  SweepAssembler assembler_;
  HourTimeResolver data_time_, position_time_;
  RawDataPacket raw_{};
  DecodedPacket decoded_{};
  BlockBounds bounds_{};
  PositionMeasurement position_{};
  DriverStats stats_;
};

}  // namespace licd::vlp16
