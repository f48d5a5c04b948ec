#include "process_control.hpp"

#include <unistd.h>

#include "licd/daemon/log.hpp"

namespace licd::daemon {

sigset_t block_daemon_signals() {
  ::signal(SIGXFSZ, SIG_IGN);
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  return set;
}

int take_signal(const sigset_t& set) {
  const timespec zero{0, 0};
  const int signal = sigtimedwait(&set, nullptr, &zero);
  return signal > 0 ? signal : 0;
}

void on_hangup(recording::Recorder* recorder) {
  std::string done = "nothing to flush (not recording)";
  if (recorder != nullptr && !recorder->failed()) {
    recorder->request_checkpoint();
    done = "the recording is flushed and its recording.yaml rewritten";
  }
  log_line(LogPriority::kNotice, "licd: SIGHUP: " + done + "; logs go to stderr/the journal (nothing to reopen); "
                                 "the configuration is not reloaded: restart licd to apply a changed one");
}

void RecordingWatch::register_status(StatusBoard& board, const recording::Recorder& recorder) {
  board.add_text("record", "state", [&recorder] { return std::string(recorder.failed() ? "stopped on error" : "recording"); });
  board.add_text("record", "error", [&recorder] { return recorder.error(); });
  board.add_number("record", "write_errors", [&recorder] { return static_cast<double>(recorder.stats().write_errors); });
  board.add_number("record", "not_recorded_after_error",
                   [&recorder] { return static_cast<double>(recorder.stats().after_error_dropped); });
  board.add_number("record", "imu_chunks", [&recorder] { return static_cast<double>(recorder.stats().imu_written); });
  board.add_number("record", "lidar_datagrams", [&recorder] { return static_cast<double>(recorder.stats().lidar_written); });
  board.add_number("record", "manifest_rewrites", [&recorder] { return static_cast<double>(recorder.checkpoints()); });
}

void RecordingWatch::check(const recording::Recorder& recorder) {
  if (reported_ || !recorder.failed()) return;
  reported_ = true;
  log_line(LogPriority::kError, "licd: recording stopped: " + recorder.error() +
                                    "; the files are closed and recording.yaml says what they hold; poses continue");
}

std::string sensor_summary(const DaemonConfig& c, const SensorHealth& health, std::int64_t now_ns) {
  std::string out;
  auto add = [&out, now_ns](const std::string& name, const StreamHealth& s, const std::string& waiting) {
    if (!out.empty()) out += ", ";
    out += name + " " + (s.alive(now_ns) ? std::string("up") : s.count() > 0 ? std::string("lost") : waiting);
  };
  if (c.imu.enabled) {
    const bool present = ::access(c.imu.device.c_str(), F_OK) == 0;
    add("imu", health.imu, present ? "no data yet (" + c.imu.device + ")" : "device " + c.imu.device + " missing");
  }
  if (c.lidar.enabled) add("lidar", health.lidar, "no data yet (udp " + std::to_string(c.lidar.data_port) + ")");
  if (c.camera.enabled) add("camera", health.camera, "no frame yet (" + c.camera.device + ")");
  return out.empty() ? std::string("no sensor enabled") : out;
}

}  // namespace licd::daemon
