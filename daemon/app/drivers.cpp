#include "drivers.hpp"

#include <algorithm>
#include <chrono>

#include "licd/daemon/log.hpp"
#include "licd/daemon/realtime.hpp"
#include "licd/drivers/camera/v4l2_camera.hpp"
#include "licd/vision/klt_tracker.hpp"

namespace licd::daemon {

namespace {

xsens::XsensSerialSourceOptions serial_options(const ImuConfig& c) {
  xsens::XsensSerialSourceOptions o;
  o.port.device = c.device;
  o.port.baud = static_cast<std::uint32_t>(c.baud);
  return o;
}

vlp16::UdpSourceConfig udp_options(const LidarConfig& c) {
  vlp16::UdpSourceConfig o;
  o.bind_address = c.bind_address;
  o.data_port = c.data_port;
  o.position_port = c.position_port;
  o.source_address = c.source_address;
  o.on_source_event = [](bool warning, const std::string& message) {
    log_line(warning ? LogPriority::kWarning : LogPriority::kNotice, message);
  };
  return o;
}

camera::V4l2CameraOptions v4l2_options(const CameraConfig& c) {
  camera::V4l2CameraOptions o;
  o.device = c.device;
  o.width = c.width;
  o.height = c.height;
  o.fps = c.fps;
  return o;
}

// The IMU's delivered rate against rate_hz: a warning when it is off, a notice when it is back.
void observe_imu_rate(RateMonitor& rate, const ImuSample& s) {
  const RateMonitor::Change change = rate.observe(s.stamp.sensor_ns);
  if (change == RateMonitor::Change::kNone) return;
  log_line(change == RateMonitor::Change::kMismatch ? LogPriority::kWarning : LogPriority::kNotice,
           rate.describe("imu", change));
}

void register_imu_rate_status(StatusBoard& board, const RateMonitor& rate) {
  board.add_number("imu", "configured_rate_hz", [&rate] { return rate.configured_hz(); });
  board.add_number("imu", "measured_rate_hz", [&rate] { return rate.measured_hz(); });
  board.add_text("imu", "rate_mismatch", [&rate] { return std::string(rate.mismatch() ? "yes" : "no"); });
}

void register_lidar_time_status(StatusBoard& board, const pipeline::LidarTimeMonitor& monitor) {
  board.add_number("lidar", "time_backwards", [&monitor] { return static_cast<double>(monitor.events()); });
  board.add_number("lidar", "clock_steps_back", [&monitor] { return static_cast<double>(monitor.clock_steps()); });
  board.add_text("lidar", "time_backwards_last", [&monitor] { return monitor.last_event(); });
}

// Sleeps up to ns in short slices; false when stopped meanwhile.
bool sleep_unless_stopped(const std::stop_token& stop, std::int64_t ns) {
  for (std::int64_t left = ns; left > 0 && !stop.stop_requested(); left -= 50'000'000) {
    std::this_thread::sleep_for(std::chrono::nanoseconds(std::min<std::int64_t>(left, 50'000'000)));
  }
  return !stop.stop_requested();
}

}  // namespace

void log_lidar_time(const std::string& message) { log_line(LogPriority::kWarning, message); }

// --- live IMU ---------------------------------------------------------------------------------

LiveImu::LiveImu(const DaemonConfig& config, SensorQueues& queues, SensorHealth& health,
                 recording::Recorder* recorder)
    : queues_(queues),
      health_(health.imu),
      rate_(config.imu.rate_hz),
      source_(serial_options(config.imu),
              [this](std::int64_t sensor_ns, std::int64_t arrival_ns) { return clock_.observe(sensor_ns, arrival_ns); }) {
  if (recorder != nullptr) {
    source_.set_bytes_handler([recorder](std::span<const std::uint8_t> bytes, std::int64_t arrival_ns) {
      recorder->push_imu(arrival_ns, bytes);
    });
  }
  const ThreadRealtime rt = config.realtime.imu;
  thread_ = std::jthread([this, rt](std::stop_token stop) {
    apply_thread_realtime_or_warn("imu", rt);
    source_.run(stop, [this](const xsens::MtData2Packet&, const std::optional<ImuSample>& s) {
      if (!s) return;
      health_.seen(monotonic_now_ns());
      observe_imu_rate(rate_, *s);
      queues_.push_imu(queues_.tag(*s, s->stamp.arrival_ns));  // wakes the pose thread first
    });
  });
}

LiveImu::~LiveImu() {
  thread_.request_stop();  // run() checks the token every read timeout (100 ms)
}

void LiveImu::register_status(StatusBoard& board) {
  board.add_number("imu", "connects", [this] { return static_cast<double>(source_.stats().connects); });
  board.add_number("imu", "disconnects", [this] { return static_cast<double>(source_.stats().disconnects); });
  board.add_number("imu", "bytes", [this] { return static_cast<double>(source_.stats().bytes); });
  board.add_number("imu", "samples", [this] { return static_cast<double>(health_.count()); });
  register_imu_rate_status(board, rate_);
}

// --- live LiDAR -------------------------------------------------------------------------------

LiveLidar::LiveLidar(const DaemonConfig& config, SensorQueues& queues, SensorHealth& health,
                     recording::Recorder* recorder)
    : queues_(queues),
      health_(health.lidar),
      recorder_(recorder),
      input_(config.lidar.data_port, config.lidar.position_port,
             [this](LidarSweep& sweep) {
               queues_.lidar.push(queues_.tag(std::move(sweep)));
               queues_.wake();
             },
             &time_monitor_) {
  source_ = std::make_unique<vlp16::UdpSource>(udp_options(config.lidar),
                                               [this](const vlp16::Datagram& d) { on_datagram(d); });
  const ThreadRealtime rt = config.realtime.lidar;
  thread_ = std::thread([this, rt] {
    apply_thread_realtime_or_warn("lidar", rt);
    source_->run();
  });
}

LiveLidar::~LiveLidar() {
  source_->stop();
  if (thread_.joinable()) thread_.join();
}

// Health counts every accepted VLP-16 packet, so a silent sensor is seen within the timeout
// even though sweeps arrive only at 10 Hz.
void LiveLidar::on_datagram(const vlp16::Datagram& d) {
  if (recorder_ != nullptr) {
    recording::Endpoint dst;  // the sender's address is not passed up by UdpSource; the port is
    dst.port = d.dst_port;
    recorder_->push_lidar(d.arrival_ns, recording::Endpoint{}, dst, d.payload);
  }
  if (input_.push(d)) health_.seen(monotonic_now_ns());
}

void LiveLidar::register_status(StatusBoard& board) {
  board.add_number("lidar", "datagrams", [this] { return static_cast<double>(source_->stats().received); });
  board.add_number("lidar", "filtered", [this] { return static_cast<double>(source_->stats().filtered); });
  board.add_text("lidar", "source", [this] { return source_->source(); });
  board.add_number("lidar", "source_relocks", [this] { return static_cast<double>(source_->stats().relocks); });
  register_lidar_time_status(board, time_monitor_);
  board.add_number("lidar", "data_packets", [this] { return static_cast<double>(health_.count()); });
}

// --- live camera ------------------------------------------------------------------------------

LiveCamera::LiveCamera(const DaemonConfig& config, SensorQueues& queues, SensorHealth& health)
    : config_(config), queues_(queues), health_(health.camera) {
  thread_ = std::jthread([this](std::stop_token stop) { run(stop); });
}

LiveCamera::~LiveCamera() {
  thread_.request_stop();  // read() returns with the next frame or the device's timeout
}

// A device that fails (unplugged, timeouts) is closed and reopened every second, so a camera
// that returns is picked up without a restart.
void LiveCamera::run(std::stop_token stop) {
  apply_thread_realtime_or_warn("camera", config_.realtime.camera);
  camera::V4l2Camera cam(v4l2_options(config_.camera));
  while (!stop.stop_requested()) {
    if (!cam.is_open() && !cam.open()) {
      failures_.fetch_add(1, std::memory_order_relaxed);
      if (!sleep_unless_stopped(stop, 1'000'000'000)) break;
      reopens_.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    auto frame = cam.read();
    if (!frame) {
      cam.close();
      continue;
    }
    health_.seen(monotonic_now_ns());
    frames_.fetch_add(1, std::memory_order_relaxed);
    queues_.images.push(queues_.tag(std::move(*frame)));
    queues_.camera_wake.wake();
  }
}

void LiveCamera::register_status(StatusBoard& board) {
  board.add_counter("camera", "frames", &frames_);
  board.add_counter("camera", "open_failures", &failures_);
  board.add_counter("camera", "reopens", &reopens_);
}

// --- camera front end -------------------------------------------------------------------------

CameraThread::CameraThread(const DaemonConfig& config, const CameraIntrinsics& intrinsics, SensorQueues& queues)
    : config_(config), queues_(queues), width_(intrinsics.width), height_(intrinsics.height), front_end_(intrinsics),
      image_monitor_(config.health) {
  vision::set_vision_threads(1);  // the tracker stays on this thread's core (and deterministic)
  thread_ = std::jthread([this](std::stop_token stop) { run(stop); });
}

CameraThread::~CameraThread() {
  thread_.request_stop();
  queues_.camera_wake.wake();
  if (thread_.joinable()) thread_.join();
}

// Each image is tracked and its feature frame queued with the image's arrival order and
// ingest time, so the estimator loop merges it where the image arrived.
void CameraThread::run(std::stop_token stop) {
  apply_thread_realtime_or_warn("camera-tracker", config_.realtime.camera);
  while (!stop.stop_requested()) {
    const std::uint32_t seen = queues_.camera_wake.ticket();
    Queued<CameraFrame> image;
    bool any = false;
    while (queues_.images.pop(image)) {
      any = true;
      if (!frame_usable(image.value)) {
        // dropped: counted by frame_usable
      } else if (image_faulty(image.value)) {
        // Not fused: a frozen driver's repeated buffer would pin the features in place.
      } else if (auto features = front_end_.track(image.value)) {
        queues_.features.push({std::move(*features), image.order, image.ingest_ns});
        queues_.wake();
      } else {
        frames_rejected_.store(front_end_.rejected(), std::memory_order_relaxed);
      }
      queues_.images_done.fetch_add(1, std::memory_order_release);
    }
    if (!any && !stop.stop_requested()) queues_.camera_wake.wait(seen);
  }
}

// Frames the tracker must not see: no pixels, another size than the calibration's (the
// tracker's geometry would be wrong), or not after the previous frame (a camera clock step).
bool CameraThread::frame_usable(const CameraFrame& frame) {
  const GrayImage& image = frame.image;
  const std::string which = "frame " + std::to_string(frame.sequence) + " at " +
                            std::to_string(static_cast<double>(frame.stamp.sensor_ns) * 1e-9) + " s";
  if (image.empty()) {
    damage_.count(FrameDamage::kZeroBytes, 1, which + ": no pixels");
    return false;
  }
  if (width_ > 0 && (image.width != width_ || image.height != height_)) {
    damage_.count(FrameDamage::kWrongSize, 1,
                  which + ": " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                      ", the calibration is " + std::to_string(width_) + "x" + std::to_string(height_));
    return false;
  }
  if (frame.stamp.sensor_ns <= last_stamp_ns_) {
    damage_.count(FrameDamage::kOutOfOrder, 1,
                  which + ": not after the previous frame (" +
                      std::to_string(static_cast<double>(last_stamp_ns_) * 1e-9) + " s)");
    return false;
  }
  last_stamp_ns_ = frame.stamp.sensor_ns;
  return true;
}

// Frozen (the same image again) or dark: counted, reported to the health monitor.
bool CameraThread::image_faulty(const CameraFrame& frame) {
  const GrayImage& img = frame.image;
  if (!img.pixels) return false;
  const ImageVerdict v = image_monitor_.observe(*img.pixels, img.width, img.height, static_cast<std::size_t>(img.stride));
  if (v == ImageVerdict::kOk) return false;
  (v == ImageVerdict::kFrozen ? frames_frozen_ : frames_dark_).fetch_add(1, std::memory_order_relaxed);
  queues_.camera_fault_host_ns.store(frame.stamp.host_ns, std::memory_order_relaxed);
  queues_.camera_fault.store(static_cast<std::uint8_t>(ImageMonitor::cause_of(v)), std::memory_order_release);
  return true;
}

void CameraThread::register_status(StatusBoard& board) {
  board.add_counter("camera", "frames_rejected_by_tracker", &frames_rejected_);
  board.add_counter("camera", "frames_frozen", &frames_frozen_);
  board.add_counter("camera", "frames_dark", &frames_dark_);
  damage_.register_status(board);
}

// --- replay -----------------------------------------------------------------------------------

namespace {

void shift(Stamp& s, std::int64_t offset_ns) {
  s.sensor_ns += offset_ns;
  s.arrival_ns += offset_ns;
  s.host_ns += offset_ns;
}

// A later --loop pass: the decoded stamps move with the arrival times (raw bytes are stamped
// by the decoders' translators from the shifted arrival times).
void shift_stamps(recording::Event& ev, std::int64_t offset_ns) {
  if (ev.kind == recording::Event::CameraImage) shift(ev.frame.stamp, offset_ns);
  if (ev.kind == recording::Event::ImuDecoded) shift(ev.imu.stamp, offset_ns);
  if (ev.kind == recording::Event::LidarSweepDecoded) shift(ev.sweep.stamp, offset_ns);
}

}  // namespace

ReplaySource::ReplaySource(const DaemonConfig& config, ReplayOptions options, SensorQueues& queues,
                           SensorHealth& health)
    : config_(config), options_(std::move(options)), queues_(queues), health_(health),
      imu_rate_(config.imu.rate_hz) {
  open_pass();
}

void ReplaySource::open_pass() {
  reader_ = recording::open_replay_source(options_.dir, options_.source);  // images checked against the camera's size
  camera_reported_ = {};
  pipeline::MeasurementSinks sinks;
  sinks.imu = [this](const ImuSample& s) {
    health_.imu.seen(monotonic_now_ns());
    observe_imu_rate(imu_rate_, s);
    wait_for_room(queues_.imu);
    wait_for_room(queues_.imu_poses);
    queues_.push_imu(queues_.tag(s));
  };
  if (config_.lidar.enabled) sinks.lidar = [this](LidarSweep& sweep) { push_waiting(queues_.lidar, std::move(sweep)); };
  if (config_.camera.enabled) sinks.camera = [this](const CameraFrame& frame) { on_image(frame); };
  sinks.lidar_time = &lidar_time_;
  decoder_ = std::make_unique<pipeline::RecordingDecoder>(reader_->contents(), std::move(sinks));
}

ReplaySource::~ReplaySource() { stop(); }

void ReplaySource::stop() {
  thread_.request_stop();
  if (thread_.joinable()) thread_.join();
}

std::vector<std::string> ReplaySource::damage() const { return recording::damage_summary(reader_->stats()); }

void ReplaySource::start() {
  thread_ = std::jthread([this](std::stop_token stop) { run(stop); });
}

// Each pass after the first is shifted by the recording's span plus 1 s: an IMU gap longer
// than the sensor timeout, so the estimator re-initializes at the start of every pass.
void ReplaySource::run(std::stop_token stop) {
  apply_thread_realtime_or_warn("replay", config_.realtime.imu);  // the IMU source here
  stop_ = stop;
  start_ns_ = monotonic_now_ns();
  std::int64_t offset_ns = 0, last_arrival_ns = INT64_MIN;
  for (int pass = 0; pass < options_.loops && !stop.stop_requested(); ++pass) {
    if (pass > 0) {
      open_pass();
      offset_ns = last_arrival_ns - first_arrival_ns_ + 1'000'000'000;
    }
    while (!stop.stop_requested()) {
      auto ev = reader_->next();
      if (!ev) break;
      ev->arrival_ns += offset_ns;
      shift_stamps(*ev, offset_ns);
      last_arrival_ns = std::max(last_arrival_ns, ev->arrival_ns);
      pace(stop, ev->arrival_ns);
      events_.fetch_add(1, std::memory_order_relaxed);
      const bool lidar_event = ev->kind == recording::Event::LidarUdp || ev->kind == recording::Event::LidarSweepDecoded;
      const bool advanced = decoder_->push(*ev);  // false: LiDAR time ran backwards (not liveness)
      if (ev->kind == recording::Event::CameraImage) report_camera_damage();
      if (lidar_event && config_.lidar.enabled && advanced) health_.lidar.seen(monotonic_now_ns());
    }
    if (!stop.stop_requested()) decoder_->finish();
    report_camera_damage();
  }
  finished_.store(true, std::memory_order_release);
  queues_.wake();
}

// The reader skips damaged images (counting them): the new counts go to the camera's status.
void ReplaySource::report_camera_damage() {
  if (camera_damage_ == nullptr) return;
  const camera::EurocReaderStats& now = reader_->stats().camera;
  camera::EurocReaderStats& was = camera_reported_;
  const std::string detail = now.last_damage.empty() ? options_.dir : now.last_damage;
  camera_damage_->count(FrameDamage::kZeroBytes, now.zero_byte_images - was.zero_byte_images, detail);
  camera_damage_->count(FrameDamage::kTruncated, now.truncated_images - was.truncated_images, detail);
  camera_damage_->count(FrameDamage::kCorrupt, now.corrupt_images - was.corrupt_images, detail);
  camera_damage_->count(FrameDamage::kWrongSize, now.wrong_size_images - was.wrong_size_images, detail);
  camera_damage_->count(FrameDamage::kMissing, now.missing_images - was.missing_images,
                        options_.dir + ": an image listed in data.csv is absent");
  camera_damage_->count(FrameDamage::kOutOfOrder, now.out_of_order - was.out_of_order,
                        options_.dir + ": data.csv rows out of time order (replayed sorted, duplicates dropped)");
  was = now;
}

// Sleeps until the event's arrival time on the replay's clock (recording time / speed).
void ReplaySource::pace(std::stop_token& stop, std::int64_t arrival_ns) {
  if (first_arrival_ns_ == INT64_MIN) first_arrival_ns_ = arrival_ns;
  if (options_.speed <= 0) return;
  const auto due = start_ns_ + static_cast<std::int64_t>(static_cast<double>(arrival_ns - first_arrival_ns_) / options_.speed);
  sleep_unless_stopped(stop, due - monotonic_now_ns());
}

// --fast: the next events wait until the camera thread has tracked this image, as lic-replay
// tracks it before reading on; paced replays do not wait (a live camera would not either).
void ReplaySource::on_image(const CameraFrame& frame) {
  health_.camera.seen(monotonic_now_ns());
  // Room for this image's feature frame too: the tracker's queue must not drop in a replay.
  const std::uint64_t room = queues_.features.config().capacity;
  while (queue_fill(queues_.features) + queue_fill(queues_.images) >= room && !stop_.stop_requested()) {
    queues_.wake();
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  push_waiting(queues_.images, frame);
  queues_.camera_wake.wake();
  if (options_.speed > 0) return;
  const std::uint64_t target = queues_.images.counters().pushed;
  while (queues_.images_done.load(std::memory_order_acquire) < target && !stop_.stop_requested()) {
    std::this_thread::sleep_for(std::chrono::microseconds(50));
  }
}

// A replay is not a live sensor: it waits for room (the estimator's pace) instead of dropping.
template <typename T>
void ReplaySource::wait_for_room(const SensorQueue<Queued<T>>& q) {
  while (queue_fill(q) >= q.config().capacity && !stop_.stop_requested()) {
    queues_.wake();
    queues_.camera_wake.wake();
    queues_.pose_wake.wake();
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

template <typename T>
void ReplaySource::push_waiting(SensorQueue<Queued<T>>& q, T item) {
  wait_for_room(q);
  q.push(queues_.tag(std::move(item)));
  queues_.wake();
}

void ReplaySource::register_status(StatusBoard& board) {
  board.add_counter("replay", "events", &events_);
  if (config_.lidar.enabled) register_lidar_time_status(board, lidar_time_);
  register_imu_rate_status(board, imu_rate_);
  board.add_text("replay", "finished", [this] { return std::string(finished() ? "yes" : "no"); });
}

}  // namespace licd::daemon
