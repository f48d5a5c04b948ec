// licd: the real-time LiDAR-inertial-camera odometry daemon (docs/licd.md).
//   licd --config FILE [--udp-out H:P] [--mavlink-out H:P] [--mavlink-serial DEV[:BAUD]] [--can-out IFACE]
//        [--record DIR]
//   licd --config FILE --replay DIR [--speed X | --fast] [--loop N] [--topics imu=T,camera=T,lidar=T]
//   licd check-config FILE
//   licd status [--socket PATH]
//   licd --version
// Exit statuses: licd/daemon/exit_status.hpp.
#include <sys/stat.h>

#include <CLI/CLI.hpp>

#include "app.hpp"
#include "licd/daemon/exit_status.hpp"
#include "licd/version.hpp"

int main(int argc, char** argv) {
  using namespace licd::daemon;
  CLI::App app{"licd: LiDAR-inertial-camera odometry daemon"};
  app.set_version_flag("--version", licd::version_text("licd"));
  const std::string config_error = std::to_string(kExitConfigError);
  app.footer("Exit status: " + std::to_string(kExitOk) + " success, " + std::to_string(kExitFailure) +
             " run-time failure, " + std::to_string(kExitUsage) + " bad command line, " + config_error +
             " bad configuration\n(also from check-config; systemd does not restart the service after " +
             config_error + ").\n");
  AppOptions o;
  bool fast = false;
  std::string status_path = "/run/licd/status.sock";
  std::string check_file;
  auto* status = app.add_subcommand("status", "print the running daemon's counters (JSON)");
  status->add_option("--socket", status_path, "status socket of the daemon");
  auto* check = app.add_subcommand("check-config", "check a configuration file and the files it names (exit 0, or 78 with the errors)");
  check->add_option("FILE", check_file, "daemon or estimator configuration (YAML)")->required();
  app.add_option("--config", o.config_file, "daemon or estimator configuration (YAML)");
  auto* replay = app.add_option("--replay", o.replay_dir, "replay a recording through the daemon");
  auto* speed = app.add_option("--speed", o.speed, "replay speed factor")->check(CLI::PositiveNumber)->needs(replay);
  app.add_option("--loop", o.loops, "replay the recording N times (each pass re-initializes)")
      ->check(CLI::Range(1, 100000))->needs(replay);
  app.add_option("--topics", o.replay_topics, "ROS bags: imu=TOPIC,camera=TOPIC,lidar=TOPIC")->needs(replay);
  app.add_flag("--fast", fast, "replay as fast as the estimator runs")->needs(replay)->excludes(speed);
  app.add_option("--record", o.record_dir, "record the raw sensor streams to DIR")->excludes(replay);
  app.add_option("--udp-out", o.udp_out, "pose datagrams to HOST:PORT (repeatable)");
  app.add_option("--mavlink-out", o.mavlink_out, "MAVLink companion link over UDP to HOST:PORT (repeatable)");
  app.add_option("--mavlink-serial", o.mavlink_serial,
                 "MAVLink companion link on a serial port DEVICE[:BAUD] (default 921600; repeatable)");
  app.add_option("--can-out", o.can_out, "CAN frames on IFACE (repeatable)");
  app.add_option("--status-socket", o.status_socket, "override status.socket");
  app.add_option("--trajectory-out", o.trajectory_out, "TUM file of the filter updates");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints help, version or the error
    return rc == 0 ? kExitOk : kExitUsage;
  }
  if (*status) return run_status(status_path);
  if (*check) return run_check_config(check_file);
  if (o.config_file.empty()) {
    std::cerr << "licd: --config FILE is required\n";
    return kExitUsage;
  }
  if (fast) o.speed = 0;
  // Nothing licd creates is for others, whatever the caller's umask (a shell's 000 would make
  // recordings world-writable); the writers set their modes explicitly as well.
  ::umask(027);
  return run_daemon(o);
}
