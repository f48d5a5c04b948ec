#pragma once
// Sensor faults lic-sim injects into the wire streams (`--fault KIND@START+DURATION`, START and
// DURATION in seconds of the run). The ground truth is never affected: a fault changes only
// what the sensors put on the wire, in recordings and live streams alike.
//
//   imu-gap          no Xbus bytes (the serial device silent)
//   camera-freeze    the last image before the fault is sent again and again (stamps advance)
//   camera-dark      every pixel divided by 32 (lens covered, exposure lost)
//   lidar-gap        no VLP-16 datagrams (data and position)
//   lidar-duplicate  every data packet sent twice (the copy 20 us after the original)
//   lidar-replay     a second, older copy of the data stream (kLidarReplayDelay_s behind)
//                    interleaved with the live one, same port
//   clock-step       the IMU's SampleTimeFine and the VLP-16's timestamps read kClockStep_s
//                    ahead while the fault lasts (a clock that jumps, and jumps back)
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace licd::sim {

enum class FaultKind : std::uint8_t { ImuGap, CameraFreeze, CameraDark, LidarGap, LidarDuplicate, LidarReplay, ClockStep };

inline constexpr double kLidarReplayDelay_s = 5.0;
inline constexpr double kClockStep_s = 0.5;
inline constexpr std::int64_t kDuplicateDelay_ns = 20'000;

struct Fault {
  FaultKind kind = FaultKind::ImuGap;
  double start_s = 0.0;
  double duration_s = 0.0;
  // Whether the fault affects a measurement of simulation time tau.
  bool active(double tau_s) const { return tau_s >= start_s && tau_s < start_s + duration_s; }
};

// "imu-gap@20+1" -> {ImuGap, 20, 1}. Throws std::invalid_argument naming what is wrong.
Fault parse_fault(std::string_view spec);
std::string fault_name(FaultKind kind);
std::string fault_spec(const Fault& fault);  // the inverse of parse_fault

// Whether any fault of `kind` is active at tau.
bool fault_active(const std::vector<Fault>& faults, FaultKind kind, double tau_s);

}  // namespace licd::sim
