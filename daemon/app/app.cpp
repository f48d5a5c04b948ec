#include "app.hpp"

#include <signal.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <vector>

#include "drivers.hpp"
#include "licd/daemon/exit_status.hpp"
#include "licd/daemon/instance_lock.hpp"
#include "licd/daemon/health.hpp"
#include "licd/daemon/log.hpp"
#include "licd/daemon/pose_datagram.hpp"
#include "licd/daemon/pose_outputs.hpp"
#include "licd/daemon/realtime.hpp"
#include "licd/daemon/status_board.hpp"
#include "licd/daemon/systemd_notify.hpp"
#include "licd/drivers/recording/bag_source.hpp"
#include "licd/pipeline/recording_pipeline.hpp"
#include "pipeline.hpp"
#include "pose_thread.hpp"
#include "process_control.hpp"

namespace licd::daemon {

namespace {

constexpr int kTickMs = 20;                         // main loop: status, health, watchdog
constexpr std::int64_t kHeartbeatMaxAgeNs = 2'000'000'000;  // estimator loop stuck beyond this

DaemonConfig prepare_config(const AppOptions& o) {
  DaemonConfig c = load_licd_config(o.config_file);
  add_command_line_outputs(c, o.udp_out, o.mavlink_out, o.can_out, o.mavlink_serial);
  if (!o.status_socket.empty()) c.status_socket = o.status_socket;
  return c;
}

// --topics for a bag replay (throws std::invalid_argument on a malformed list).
recording::ReplaySourceOptions source_options(const AppOptions& o) {
  recording::ReplaySourceOptions options;
  const auto choice = recording::parse_topic_choice(o.replay_topics);
  if (!choice.imu.empty()) options.topics["imu"] = choice.imu;
  if (!choice.camera.empty()) options.topics["camera"] = choice.camera;
  if (!choice.lidar.empty()) options.topics["lidar"] = choice.lidar;
  return options;
}

// A replay runs the sensors the source has (and the configuration enables).
void restrict_to_recording(DaemonConfig& c, const std::string& dir, const recording::ReplaySourceOptions& options) {
  const auto probe = recording::open_replay_source(dir, options);
  c.imu.enabled = c.imu.enabled && probe->contents().imu;
  c.lidar.enabled = c.lidar.enabled && probe->contents().lidar;
  c.camera.enabled = c.camera.enabled && !probe->contents().cameras.empty();
  if (!c.imu.enabled) throw std::runtime_error(dir + ": the recording has no IMU stream (the base sensor)");
}

// A dataset's calibration (camera-IMU extrinsics, IMU noise) where the configuration's
// estimator section is silent, as lic-replay does (pipeline::estimator_config_for_source).
void apply_source_calibration(DaemonConfig& c, const std::string& dir, const recording::ReplaySourceOptions& options) {
  const auto probe = recording::open_replay_source(dir, options);
  YAML::Emitter text;
  text << c.estimator;
  const auto result = pipeline::estimator_config_for_source(c.estimator.IsDefined() && !c.estimator.IsNull() ? text.c_str() : "",
                                                            probe->contents());
  if (!result.ok) throw std::runtime_error("estimator: " + result.error);
  c.estimator_config = result.config;
  reapply_rig_sections(c);  // the rig sections win over the dataset's calibration too
}

// The camera's intrinsics: the replay source's calibration (a recording's camchain, a
// dataset's sensor.yaml) in a replay, sensors.camera.calibration live.
CameraIntrinsics camera_intrinsics_for(const DaemonConfig& c, const AppOptions& o) {
  if (!o.replay_dir.empty()) {
    const auto probe = recording::open_replay_source(o.replay_dir, source_options(o));
    return pipeline::source_camera_intrinsics(probe->contents());
  }
  return live_camera_intrinsics(c);
}

// The daemon's sensor switches decide what the estimator uses.
estimator::EstimatorConfig estimator_config_for(const DaemonConfig& c, const std::optional<CameraIntrinsics>& intr) {
  estimator::EstimatorConfig e = c.estimator_config;
  e.camera.enabled = c.camera.enabled;
  e.lidar.enabled = c.lidar.enabled;
  if (intr) pipeline::set_camera_intrinsics(e, *intr);
  return e;
}

std::unique_ptr<recording::Recorder> open_recorder(const DaemonConfig& c, const std::string& dir) {
  recording::Manifest m;
  m.source = "live";
  m.start_monotonic_ns = monotonic_now_ns();
  if (c.imu.enabled) {
    m.imu = recording::ImuStream{};
    m.imu->rate_hz = c.imu.rate_hz;
    m.imu->baud = static_cast<std::uint32_t>(c.imu.baud);
  }
  if (c.lidar.enabled) {
    m.lidar = recording::LidarStream{};
    m.lidar->data_port = c.lidar.data_port;
    m.lidar->position_port = c.lidar.position_port;
  }
  return std::make_unique<recording::Recorder>(dir, m);
}

void register_health(StatusBoard& board, const SensorHealth& health) {
  auto add = [&board](const std::string& name, const StreamHealth& s) {
    board.add_text("health." + name, "state",
                   [&s] { return std::string(s.alive(monotonic_now_ns()) ? "alive" : "lost"); });
    board.add_number("health." + name, "silence_ms", [&s] {
      const auto ns = s.silence_ns(monotonic_now_ns());
      return ns < 0 ? -1.0 : static_cast<double>(ns) / 1e6;
    });
    board.add_number("health." + name, "outages", [&s] { return static_cast<double>(s.outages()); });
  };
  add("imu", health.imu);
  add("lidar", health.lidar);
  add("camera", health.camera);
}

// Reports sensors going silent and coming back (rate limited).
void watch_health(SensorHealth& health, const DaemonConfig& c, RateLimiter& limiter) {
  const std::int64_t now = monotonic_now_ns();
  auto watch = [&](const char* name, StreamHealth& s, bool enabled) {
    if (!enabled) return;
    const int change = s.update(now);
    if (change < 0) log_limited(limiter, LogPriority::kWarning, std::string(name) + ": lost (silent)", now);
    if (change > 0) log_limited(limiter, LogPriority::kNotice, std::string(name) + ": alive", now);
  };
  watch("imu", health.imu, c.imu.enabled);
  watch("lidar", health.lidar, c.lidar.enabled);
  watch("camera", health.camera, c.camera.enabled);
}

// The replay's damage, one warning per problem, and its verdict: nothing usable replayed (no
// IMU sample decoded: no pose can follow) is a failure, exit 1; a damaged but usable
// recording replays what it can and exits 0 (its warnings name what was skipped).
int report_replay(const std::string& dir, const std::vector<std::string>& damage, std::uint64_t imu_samples) {
  for (const std::string& line : damage) log_line(LogPriority::kWarning, "licd: replay of " + dir + ": " + line);
  log_line(damage.empty() ? LogPriority::kInfo : LogPriority::kWarning,
           "licd: replay of " + dir + ": " + std::to_string(imu_samples) + " IMU samples decoded, " +
               (damage.empty() ? std::string("no damage found") : std::to_string(damage.size()) + " problems (above)"));
  if (imu_samples > 0) return kExitOk;
  log_line(LogPriority::kError, "licd: nothing usable replayed from " + dir + ": no IMU sample decoded (the base sensor)");
  return kExitFailure;
}

// One journal line per change of the published health, with its cause.
void journal_health(const PoseChannel& channel, HealthJournal& journal) {
  const std::optional<PoseRecord> latest = channel.latest();
  if (!latest) return;
  const Health h = health_of(*latest);
  if (auto line = journal.observe(h)) {
    log_line(HealthJournal::is_warning(h) ? LogPriority::kWarning : LogPriority::kNotice, *line);
  }
}

void register_health_state(StatusBoard& board, const PoseChannel& channel, const EstimatorLoop& loop) {
  auto latest = [&channel] { return channel.latest(); };
  board.add_text("health", "state", [latest, &loop] {
    const auto p = latest();
    if (!loop.initialized() || !p) return std::string(loop.counters().resets.load() > 0 ? "recovering" : "initializing");
    return std::string(to_string(p->status));
  });
  board.add_text("health", "cause", [latest] {
    const auto p = latest();
    return p ? std::string(to_string(p->cause)) : std::string("waiting_for_init");
  });
  board.add_text("health", "sensors", [latest] {
    const auto p = latest();
    return p ? sensor_names(p->cause_sensors) : std::string();
  });
  board.add_text("health", "summary", [latest] {
    const auto p = latest();
    return p ? describe(health_of(*p)) : std::string("initializing");
  });
}

}  // namespace

int run_daemon(const AppOptions& o) {
  DaemonConfig config;
  std::unique_ptr<PoseOutputs> outputs;
  std::optional<CameraIntrinsics> intrinsics;
  try {
    // Read before SIGTERM is blocked, so that a signal during the (size-bounded) parse still
    // ends licd at once.
    config = prepare_config(o);
  } catch (const config::ConfigError& e) {  // restarting cannot help (RestartPreventExitStatus=)
    log_line(LogPriority::kError, std::string("licd: ") + e.what());
    return kExitConfigError;
  } catch (const std::exception& e) {
    log_line(LogPriority::kError, std::string("licd: ") + e.what());
    return kExitFailure;
  }
  // SIGTERM/SIGINT/SIGHUP are blocked in every thread (the mask is inherited) and taken by the
  // main loop with sigtimedwait: no async handler, a clean, ordered shutdown (process_control.hpp).
  const sigset_t signals = block_daemon_signals();
  std::vector<std::unique_ptr<ResourceLock>> instance;
  try {
    // Before anything opens a device, port or socket: a second instance stops here, and never
    // takes (or deletes) the first one's status socket.
    instance = claim_instance(config, o.replay_dir.empty());
    if (!o.replay_dir.empty()) {
      restrict_to_recording(config, o.replay_dir, source_options(o));
      apply_source_calibration(config, o.replay_dir, source_options(o));
    }
    if (config.camera.enabled) intrinsics = camera_intrinsics_for(config, o);
    outputs = std::make_unique<PoseOutputs>(config);
  } catch (const config::ConfigError& e) {  // restarting cannot help (RestartPreventExitStatus=)
    log_line(LogPriority::kError, std::string("licd: ") + e.what());
    return kExitConfigError;
  } catch (const std::exception& e) {
    log_line(LogPriority::kError, std::string("licd: ") + e.what());
    return kExitFailure;
  }
  if (config.realtime.lock_memory) {
    const std::string err = lock_all_memory();
    if (!err.empty()) log_line(LogPriority::kWarning, err);
  }

  SensorQueues queues(config);
  SensorHealth health(static_cast<std::int64_t>(config.sensor_timeout_s * 1e9));
  PoseChannel channel;
  Heartbeat heartbeat;
  StatusBoard board;
  SystemdNotifier notifier;
  try {
    const estimator::EstimatorConfig estimator_config = estimator_config_for(config, intrinsics);
    SnapshotChannel snapshots;
    EstimatorLoop loop(config, estimator_config, queues, snapshots, heartbeat, o.trajectory_out);
    PoseThread poses(config, estimator_config, queues, snapshots, channel, *outputs, health);
    OutputThreads output_threads(channel, *outputs, config.realtime.outputs, PoseSending::kByPublisher);  // CAN
    std::unique_ptr<recording::Recorder> recorder;
    std::unique_ptr<LiveImu> imu;
    std::unique_ptr<LiveLidar> lidar;
    std::unique_ptr<LiveCamera> camera;
    std::unique_ptr<CameraThread> tracker;
    std::unique_ptr<ReplaySource> replay;
    RecordingWatch recording_watch;

    register_queue_status(board, "queues.imu", queues.imu);
    register_queue_status(board, "queues.imu_poses", queues.imu_poses);
    register_queue_status(board, "queues.lidar", queues.lidar);
    register_queue_status(board, "queues.camera_images", queues.images);
    register_queue_status(board, "queues.camera_features", queues.features);
    register_health(board, health);
    loop.register_status(board);
    register_health_state(board, channel, loop);
    poses.register_status(board);
    outputs->register_status(board);
    output_threads.register_status(board);
    loop.start();
    poses.start();
    if (config.camera.enabled) {
      tracker = std::make_unique<CameraThread>(config, *intrinsics, queues);
      tracker->register_status(board);
    }

    if (!o.replay_dir.empty()) {
      replay = std::make_unique<ReplaySource>(config, ReplayOptions{o.replay_dir, o.speed, o.loops, source_options(o)}, queues, health);
      if (tracker) replay->set_camera_damage(&tracker->damage());
      replay->register_status(board);
      replay->start();
    } else {
      if (!o.record_dir.empty()) {
        recorder = open_recorder(config, o.record_dir);
        recording_watch.register_status(board, *recorder);
      }
      if (config.lidar.enabled) {
        lidar = std::make_unique<LiveLidar>(config, queues, health, recorder.get());
        lidar->register_status(board);
      }
      if (config.imu.enabled) {
        imu = std::make_unique<LiveImu>(config, queues, health, recorder.get());
        imu->register_status(board);
      }
      if (config.camera.enabled) {
        camera = std::make_unique<LiveCamera>(config, queues, health);
        camera->register_status(board);
      }
    }

    std::string status_error;
    auto status = StatusServer::open(config.status_socket, [&board] { return board.to_json(); }, status_error);
    if (!status) log_line(LogPriority::kWarning, "status socket: " + status_error);
    // READY=1: licd is up; STATUS= says how the sensors are, and follows them (a missing IMU
    // is not "sensors up").
    std::string sensor_status = replay ? "replaying " + o.replay_dir : sensor_summary(config, health, monotonic_now_ns());
    notifier.ready(sensor_status);
    log_line(LogPriority::kInfo, std::string("licd: running") + (replay ? " (replay of " + o.replay_dir + ")" : ""));

    const auto watchdog = SystemdNotifier::watchdog_interval();
    std::int64_t next_ping = 0;
    RateLimiter health_log(10, 1'000'000'000);
    HealthJournal journal;
    for (;;) {
      if (status) status->serve(kTickMs);
      else std::this_thread::sleep_for(std::chrono::milliseconds(kTickMs));
      const int signal = take_signal(signals);
      if (signal == SIGHUP) on_hangup(recorder.get());
      else if (signal != 0) break;
      queues.wake();  // keeps the estimator loop's heartbeat going while sensors are silent
      watch_health(health, config, health_log);
      if (recorder) recording_watch.check(*recorder);
      journal_health(channel, journal);
      const std::int64_t now = monotonic_now_ns();
      if (!replay) {
        std::string now_status = sensor_summary(config, health, now);
        if (now_status != sensor_status) notifier.status(sensor_status = std::move(now_status));
      }
      if (watchdog && now >= next_ping && heartbeat.healthy(now, kHeartbeatMaxAgeNs)) {
        notifier.watchdog();
        next_ping = now + std::chrono::duration_cast<std::chrono::nanoseconds>(*watchdog).count() / 2;
      }
      if (replay && replay->finished()) break;
    }
    notifier.stopping();
    imu.reset();    // drivers first, then the camera front end, then the loop drains the queues
    lidar.reset();
    camera.reset();
    std::vector<std::string> replay_damage;
    if (replay) {
      replay->stop();
      replay_damage = replay->damage();
    }
    replay.reset();
    tracker.reset();
    loop.stop(/*drain=*/true);
    poses.stop(/*drain=*/true);
    bool recording_failed = false;
    if (recorder) {
      recorder->close();
      recording_watch.check(*recorder);
      recording_failed = recorder->failed();
    }
    const EstimatorLoopCounters& n = loop.counters();
    std::fprintf(stderr, "<6>licd: stopped; %llu IMU samples, %llu LiDAR sweeps, %llu camera frames fed; %llu updates "
                 "(%llu LiDAR, %llu camera), %llu re-initializations, %llu poses (%llu coalesced by the outputs)\n",
                 static_cast<unsigned long long>(n.imu_fed.load()), static_cast<unsigned long long>(n.sweeps_fed.load()),
                 static_cast<unsigned long long>(n.frames_fed.load()), static_cast<unsigned long long>(n.updates.load()),
                 static_cast<unsigned long long>(n.lidar_updates.load()),
                 static_cast<unsigned long long>(n.camera_updates.load()), static_cast<unsigned long long>(n.resets.load()),
                 static_cast<unsigned long long>(poses.poses_published()),
                 static_cast<unsigned long long>(poses.coalesced()));
    const LatencyHistogram& lat = poses.ingest_to_send();
    std::fprintf(stderr, "<6>licd: latency IMU sample -> pose sent: %llu samples, p50 %.0f us, p99 %.0f us, max %.0f us\n",
                 static_cast<unsigned long long>(lat.count()), lat.quantile_us(0.5), lat.quantile_us(0.99), lat.max_us());
    if (!o.replay_dir.empty()) return report_replay(o.replay_dir, replay_damage, n.imu_fed.load());
    if (recording_failed) {
      log_line(LogPriority::kError, "licd: the recording in " + o.record_dir + " stopped early: " + recorder->error());
      return kExitFailure;
    }
  } catch (const std::exception& e) {
    log_line(LogPriority::kError, std::string("licd: ") + e.what());
    return kExitFailure;
  }
  return kExitOk;
}

int run_status(const std::string& socket_path) {
  std::string error;
  const auto json = query_status(socket_path, 1000, error);
  if (!json) {
    std::cerr << "licd status: " << error << "\n";
    return kExitFailure;
  }
  std::cout << *json << "\n";
  return kExitOk;
}

}  // namespace licd::daemon
