// licd: the real-time LiDAR-inertial-camera odometry daemon (docs/daemon.md).
//   licd --config FILE [--udp-out H:P] [--mavlink-out H:P] [--mavlink-serial DEV[:BAUD]] [--can-out IFACE]
//        [--record DIR]
//   licd --config FILE --replay DIR [--speed X | --fast] [--loop N] [--topics imu=T,camera=T,lidar=T]
//   licd status [--socket PATH]
#include <CLI/CLI.hpp>

#include "app.hpp"

int main(int argc, char** argv) {
  CLI::App app{"licd: LiDAR-inertial-camera odometry daemon"};
  licd::daemon::AppOptions o;
  bool fast = false;
  std::string status_path = "/run/licd/status.sock";
  auto* status = app.add_subcommand("status", "print the running daemon's counters (JSON)");
  status->add_option("--socket", status_path, "status socket of the daemon");
  app.add_option("--config", o.config_file, "daemon or estimator configuration (YAML)");
  auto* replay = app.add_option("--replay", o.replay_dir, "replay a recording through the daemon");
  auto* speed = app.add_option("--speed", o.speed, "replay speed factor")->check(CLI::PositiveNumber)->needs(replay);
  app.add_option("--loop", o.loops, "replay the recording N times (each pass re-initializes)")
      ->check(CLI::Range(1, 100000))->needs(replay);
  app.add_option("--topics", o.replay_topics, "ROS bags: imu=TOPIC,camera=TOPIC,lidar=TOPIC")->needs(replay);
  app.add_flag("--fast", fast, "replay as fast as the estimator runs")->needs(replay)->excludes(speed);
  auto* record = app.add_option("--record", o.record_dir, "record the raw sensor streams to DIR")->excludes(replay);
  (void)record;
  app.add_option("--udp-out", o.udp_out, "pose datagrams to HOST:PORT (repeatable)");
  app.add_option("--mavlink-out", o.mavlink_out, "MAVLink companion link over UDP to HOST:PORT (repeatable)");
  app.add_option("--mavlink-serial", o.mavlink_serial,
                 "MAVLink companion link on a serial port DEVICE[:BAUD] (default 921600; repeatable)");
  app.add_option("--can-out", o.can_out, "CAN frames on IFACE (repeatable)");
  app.add_option("--status-socket", o.status_socket, "override status.socket");
  app.add_option("--trajectory-out", o.trajectory_out, "TUM file of the filter updates");
  CLI11_PARSE(app, argc, argv);
  if (*status) return licd::daemon::run_status(status_path);
  if (o.config_file.empty()) {
    std::cerr << "licd: --config FILE is required\n";
    return 2;
  }
  if (fast) o.speed = 0;
  return licd::daemon::run_daemon(o);
}
