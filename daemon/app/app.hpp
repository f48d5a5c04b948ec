#pragma once
// licd's modes, called by main(): the daemon (live, replay, record) and `licd status`.
#include <string>
#include <vector>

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

// Loads a daemon configuration (config/licd.yaml) or an estimator-only one (the keys of
// config/estimator/*.yaml, as lic-sim writes next to a recording): a file without any of the
// daemon's top-level sections is taken as the `estimator:` section of a default daemon config.
// Throws config::ConfigError naming the key.
DaemonConfig load_licd_config(const std::string& file);

int run_daemon(const AppOptions& options);
int run_status(const std::string& socket_path);

}  // namespace licd::daemon
