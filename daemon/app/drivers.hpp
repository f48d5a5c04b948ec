#pragma once
// The daemon's driver threads, each pushing into its own SensorQueue and never blocking:
//   LiveImu      Xsens serial (XsensSerialSource: reconnects on its own) -> ImuSample
//   LiveLidar    VLP-16 UDP (UdpSource) -> pipeline::LidarInput -> LidarSweep
//   LiveCamera   V4L2 (camera::V4l2Camera; reopened when the device fails) -> CameraFrame
//   CameraThread the camera's KLT front end (pipeline::CameraFrontEnd): images -> feature frames
//   ReplaySource a recording::ReplaySource (recording, dataset) read in arrival order and paced at real time, scaled (--speed)
//                or as fast as the estimator takes it (--fast), decoded by the same
//                pipeline::RecordingDecoder as lic-replay's and pushed into the same queues.
//                Unlike a live driver it waits for room instead of dropping: a replay loses
//                nothing. With --fast it also waits for the camera thread after each image, so
//                that the estimator sees lic-replay's feeding order.
// With a Recorder, the live IMU and LiDAR drivers also hand their raw bytes to it (--record).
#include <atomic>
#include <cstdint>
#include <memory>
#include <stop_token>
#include <string>
#include <thread>
#include <vector>

#include "licd/daemon/health.hpp"
#include "camera_damage.hpp"
#include "licd/daemon/rate_monitor.hpp"
#include "licd/daemon/sensor_health.hpp"
#include "licd/daemon/status_board.hpp"
#include "licd/drivers/common/clock_translator.hpp"
#include "licd/drivers/recording/recorder.hpp"
#include "licd/drivers/recording/replay_source.hpp"
#include "licd/drivers/vlp16/driver.hpp"
#include "licd/drivers/xsens/serial_source.hpp"
#include "licd/pipeline/camera_front_end.hpp"
#include "licd/pipeline/lidar_input.hpp"
#include "licd/pipeline/recording_decoder.hpp"
#include "pipeline.hpp"

namespace licd::daemon {

// The journal line of a LiDAR whose time runs backwards (pipeline::LidarTimeMonitor).
void log_lidar_time(const std::string& message);

class LiveImu {
 public:
  LiveImu(const DaemonConfig& config, SensorQueues& queues, SensorHealth& health,
          recording::Recorder* recorder);
  ~LiveImu();
  void register_status(StatusBoard& board);

 private:
  SensorQueues& queues_;
  StreamHealth& health_;
  RateMonitor rate_;
  ClockTranslator clock_;
  xsens::XsensSerialSource source_;
  std::jthread thread_;
};

class LiveLidar {
 public:
  // Throws std::runtime_error when the socket cannot be bound.
  LiveLidar(const DaemonConfig& config, SensorQueues& queues, SensorHealth& health,
            recording::Recorder* recorder);
  ~LiveLidar();
  std::uint16_t data_port() const { return source_->data_port(); }
  void register_status(StatusBoard& board);

 private:
  void on_datagram(const vlp16::Datagram& d);

  SensorQueues& queues_;
  StreamHealth& health_;
  recording::Recorder* recorder_;
  pipeline::LidarTimeMonitor time_monitor_{log_lidar_time};
  pipeline::LidarInput input_;
  std::unique_ptr<vlp16::UdpSource> source_;
  std::thread thread_;
};

class LiveCamera {
 public:
  LiveCamera(const DaemonConfig& config, SensorQueues& queues, SensorHealth& health);
  ~LiveCamera();
  void register_status(StatusBoard& board);

 private:
  void run(std::stop_token stop);

  const DaemonConfig& config_;
  SensorQueues& queues_;
  StreamHealth& health_;
  std::atomic<std::uint64_t> frames_{0}, failures_{0}, reopens_{0};
  std::jthread thread_;
};

class CameraThread {
 public:
  CameraThread(const DaemonConfig& config, const CameraIntrinsics& intrinsics, SensorQueues& queues);
  ~CameraThread();  // stops and joins
  void register_status(StatusBoard& board);
  // Damaged frames, counted here (empty, wrong size, out of order) and by a replay's reader.
  CameraDamage& damage() { return damage_; }

 private:
  void run(std::stop_token stop);
  bool image_faulty(const CameraFrame& frame);
  bool frame_usable(const CameraFrame& frame);

  const DaemonConfig& config_;
  SensorQueues& queues_;
  const int width_, height_;  // the calibration's image size
  std::int64_t last_stamp_ns_ = INT64_MIN;
  CameraDamage damage_;
  pipeline::CameraFrontEnd front_end_;
  ImageMonitor image_monitor_;
  std::atomic<std::uint64_t> frames_rejected_{0};
  std::atomic<std::uint64_t> frames_frozen_{0}, frames_dark_{0};
  std::jthread thread_;
};

struct ReplayOptions {
  std::string dir;
  double speed = 1.0;  // 0 = as fast as possible
  int loops = 1;       // --loop N: the recording N times, each pass 1 s after the previous one
  recording::ReplaySourceOptions source;  // --topics (bags)
};

class ReplaySource {
 public:
  // Throws std::runtime_error (recording::ManifestError) when the path is no replay source.
  ReplaySource(const DaemonConfig& config, ReplayOptions options, SensorQueues& queues, SensorHealth& health);
  ~ReplaySource();
  void start();
  void stop();  // stops and joins the replay thread (idempotent)
  // Where damaged images of the recording are counted (set before start(); none: not counted).
  void set_camera_damage(CameraDamage* damage) { camera_damage_ = damage; }
  bool finished() const { return finished_.load(std::memory_order_acquire); }
  // What the reader skipped and where (recording::damage_summary); call after stop().
  std::vector<std::string> damage() const;
  void register_status(StatusBoard& board);
  const recording::SourceContents& contents() const { return reader_->contents(); }

 private:
  void open_pass();  // a fresh reader and decoder (the decoders' clock translators start over)
  void run(std::stop_token stop);
  void pace(std::stop_token& stop, std::int64_t arrival_ns);
  void on_image(const CameraFrame& frame);
  void report_camera_damage();
  template <typename T>
  void wait_for_room(const SensorQueue<Queued<T>>& q);
  template <typename T>
  void push_waiting(SensorQueue<Queued<T>>& q, T item);

  const DaemonConfig& config_;
  ReplayOptions options_;
  SensorQueues& queues_;
  SensorHealth& health_;
  std::unique_ptr<recording::ReplaySource> reader_;
  std::unique_ptr<pipeline::RecordingDecoder> decoder_;
  std::stop_token stop_;  // run()'s token (the decoder's sinks use it)
  pipeline::LidarTimeMonitor lidar_time_{log_lidar_time};
  RateMonitor imu_rate_;
  CameraDamage* camera_damage_ = nullptr;
  camera::EurocReaderStats camera_reported_;  // the reader's counts already reported
  std::int64_t first_arrival_ns_ = INT64_MIN, start_ns_ = 0;
  std::atomic<std::uint64_t> events_{0};
  std::atomic<bool> finished_{false};
  std::jthread thread_;
};

}  // namespace licd::daemon
