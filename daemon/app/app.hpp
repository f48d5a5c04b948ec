#pragma once
// licd's modes, called by main(): the daemon (live, replay, record) and `licd status`.
#include <string>
#include <vector>

#include "licd/core/camera_model.hpp"
#include "licd/daemon/daemon_config.hpp"

namespace licd::daemon {

struct AppOptions {
  std::string config_file;
  std::string replay_dir;     // --replay DIR
  std::string replay_topics;  // --topics imu=T,camera=T,lidar=T (ROS bags)
  double speed = 1.0;         // --speed X; 0 with --fast
  int loops = 1;              // --loop N: replay the recording N times (benchmarks)
  std::string record_dir;     // --record DIR
  std::vector<std::string> udp_out, mavlink_out, can_out, mavlink_serial;
  std::string status_socket;  // --status-socket PATH: overrides status.socket
  std::string trajectory_out; // --trajectory-out FILE: TUM lines of the filter updates
};

// load_licd_config (daemon_config.hpp) reads --config.

// The live camera's intrinsics from sensors.camera.calibration (Kalibr camchain, entry
// sensors.camera.name). Throws config::ConfigError naming that key.
CameraIntrinsics live_camera_intrinsics(const DaemonConfig& config);

// Return exit statuses (licd/daemon/exit_status.hpp): a configuration error is kExitConfigError.
int run_daemon(const AppOptions& options);
int run_status(const std::string& socket_path);
// `licd check-config FILE`: loads FILE as the daemon would and checks the files it names;
// prints "FILE: configuration OK" (stdout) or every error (stderr, one per line).
int run_check_config(const std::string& file);

}  // namespace licd::daemon
