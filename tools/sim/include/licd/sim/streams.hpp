#pragma once
// The three sensor streams of a run as wire events in arrival order: IMU serial chunks
// (Xbus MTData2 frames), VLP-16 UDP datagrams (data and position packets) and camera images.
// Arrival jitter is drawn from the seed; everything is deterministic.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "licd/core/measurements.hpp"
#include "licd/sim/faults.hpp"
#include "licd/sim/scenario.hpp"

namespace licd::sim {

struct WireEvent {
  enum class Kind : std::uint8_t { LidarData, LidarPosition, ImuBytes, CameraImage };
  Kind kind = Kind::ImuBytes;
  std::int64_t arrival_ns = 0;  // host CLOCK_MONOTONIC
  double tau_s = 0.0;           // simulation time of the measurement (progress, truth)
  std::vector<std::uint8_t> bytes;  // UDP payload or serial chunk
  std::int64_t stamp_ns = 0;        // CameraImage: the frame's host_ns (EuRoC timestamp)
  GrayImage image;
};

// Called for every IMU sample with its ground-truth time (ns, ground-truth time base).
using TruthSink = std::function<void(std::int64_t t_ns, const ImuTruthSample& sample)>;

class Simulation {
 public:
  Simulation(const Scenario& scenario, TruthSink truth);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // The next event in arrival order; false at the end of the recording.
  bool next(WireEvent& event);
  double progress() const;  // 0..1

  struct Counts {
    std::uint64_t imu_samples = 0, imu_chunks = 0, lidar_packets = 0, position_packets = 0, images = 0;
    std::uint64_t lidar_returns = 0;
    // --fault: events not sent, extra events sent (duplicates, replayed copies), events altered
    std::uint64_t fault_dropped = 0, fault_added = 0, fault_altered = 0;
  };
  const Counts& counts() const { return counts_; }

 private:
  class Stream;
  class QueuedStream;
  class ImuStream;
  class LidarStream;
  class CameraStream;
  // Applies the faults to an event popped from a stream; false: the event is not sent.
  bool apply_faults(WireEvent& event);
  void alter_image(WireEvent& event);

  std::vector<std::unique_ptr<Stream>> streams_;
  std::vector<Fault> faults_;
  std::multimap<std::int64_t, WireEvent> injected_;  // extra events by arrival (duplicates, replays)
  GrayImage last_good_image_;                        // what camera-freeze repeats
  double last_tau_ = 0.0;
  double duration_ = 0.0;
  Counts counts_;
};

// $GPRMC sentence (with checksum and CR LF) for a UTC time in ns since the epoch.
std::string gprmc_sentence(std::int64_t utc_ns);

}  // namespace licd::sim
