#pragma once
// The daemon's answers to process-level events (docs/robustness.md): signals, a recording that
// fails, the truth about the sensors in the systemd status.
//   SIGTERM, SIGINT  clean, ordered shutdown (taken by the main loop with sigtimedwait)
//   SIGHUP           logged; the recording is flushed and its manifest rewritten; the
//                    configuration is not reloaded (said in the log): nothing is lost to it
//   SIGXFSZ          ignored, so a file size limit is a failed write (EFBIG), not a crash
#include <signal.h>

#include <cstdint>
#include <string>

#include "licd/daemon/daemon_config.hpp"
#include "licd/daemon/sensor_health.hpp"
#include "licd/daemon/status_board.hpp"
#include "licd/drivers/recording/recorder.hpp"

namespace licd::daemon {

// Blocks SIGTERM, SIGINT and SIGHUP in this thread and every thread started after it (the mask
// is inherited) and ignores SIGXFSZ. Returns the set the main loop takes them from.
sigset_t block_daemon_signals();
// The pending signal of the set (0 when none), taken without waiting.
int take_signal(const sigset_t& set);
// SIGHUP: what can be done is done (the recording checkpointed) and what cannot is said.
void on_hangup(recording::Recorder* recorder);

// Reports the recorder's first failed write once, at once (log and status), and its counters.
class RecordingWatch {
 public:
  void register_status(StatusBoard& board, const recording::Recorder& recorder);
  void check(const recording::Recorder& recorder);

 private:
  bool reported_ = false;
};

// "imu up, lidar no data yet (udp 2368)", "imu device /dev/xsens missing, ...": the sensors as
// they are, for READY=1's STATUS= and its updates.
std::string sensor_summary(const DaemonConfig& config, const SensorHealth& health, std::int64_t now_ns);

}  // namespace licd::daemon
