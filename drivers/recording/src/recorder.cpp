#include "licd/drivers/recording/recorder.hpp"

#include <array>
#include <chrono>
#include <stdexcept>

#include <boost/lockfree/spsc_queue.hpp>

#include "licd/drivers/common/file_modes.hpp"
#include "licd/drivers/common/host_clock.hpp"
#include "licd/drivers/recording/euroc_image_writer.hpp"
#include "licd/drivers/recording/pcap_writers.hpp"

namespace licd::recording {
namespace {

struct LidarSlot {
  std::int64_t arrival_ns = 0;
  Endpoint src;
  Endpoint dst;
  std::uint16_t size = 0;
  std::array<std::uint8_t, kRecorderMaxDatagram> bytes;
};

struct SerialSlot {
  std::int64_t arrival_ns = 0;
  std::uint16_t size = 0;
  std::array<std::uint8_t, kRecorderSerialSlot> bytes;
};

struct CameraSlot {
  std::int64_t stamp_ns = 0;
  GrayImage image;  // shared pixels: the ring holds a reference, not a copy
};

using Counter = std::atomic<std::uint64_t>;

void bump(Counter& counter) { counter.fetch_add(1, std::memory_order_relaxed); }
std::uint64_t read(const Counter& counter) { return counter.load(std::memory_order_relaxed); }

}  // namespace

struct Recorder::Impl {
  Impl(const std::filesystem::path& directory, Manifest m, const RecorderOptions& o)
      : dir(directory), manifest(std::move(m)), options(o),
        lidar_ring(std::max<std::size_t>(o.lidar_queue, 1)),
        imu_ring(std::max<std::size_t>(o.imu_queue, 1)),
        camera_ring(std::max<std::size_t>(o.camera_queue, 1)) {}

  std::filesystem::path dir;
  Manifest manifest;
  RecorderOptions options;
  std::unique_ptr<UdpPcapWriter> lidar;
  std::unique_ptr<SerialCaptureWriter> imu;
  std::unique_ptr<EurocImageWriter> camera;
  boost::lockfree::spsc_queue<LidarSlot> lidar_ring;
  boost::lockfree::spsc_queue<SerialSlot> imu_ring;
  boost::lockfree::spsc_queue<CameraSlot> camera_ring;
  std::atomic<bool> accepting{true};
  // Producer side
  Counter lidar_dropped{0}, imu_dropped{0}, camera_dropped{0}, oversize_dropped{0};
  // Writer side
  Counter lidar_written{0}, imu_written{0}, camera_written{0}, write_rejected{0}, write_errors{0};

  std::size_t drain();
  void flush();
  void close_files();
};

std::size_t Recorder::Impl::drain() {
  std::size_t n = 0;
  n += lidar_ring.consume_all([this](const LidarSlot& s) {
    const auto before = lidar->stats().rejected;
    lidar->write(s.arrival_ns, s.src, s.dst, std::span<const std::uint8_t>(s.bytes.data(), s.size));
    bump(lidar->stats().rejected == before ? lidar_written : write_rejected);
  });
  n += imu_ring.consume_all([this](const SerialSlot& s) {
    const auto before = imu->stats().rejected;
    imu->write(s.arrival_ns, std::span<const std::uint8_t>(s.bytes.data(), s.size));
    bump(imu->stats().rejected == before ? imu_written : write_rejected);
  });
  n += camera_ring.consume_all([this](const CameraSlot& s) {
    bump(camera->write(s.stamp_ns, s.image) ? camera_written : write_rejected);
  });
  return n;
}

void Recorder::Impl::flush() {
  try {
    if (lidar) lidar->flush();
    if (imu) imu->flush();
  } catch (const std::exception&) {
    bump(write_errors);
  }
}

void Recorder::Impl::close_files() {
  try {
    if (lidar) lidar->close();
  } catch (const std::exception&) {
    bump(write_errors);
  }
  try {
    if (imu) imu->close();
  } catch (const std::exception&) {
    bump(write_errors);
  }
  try {
    if (camera) camera->close();
  } catch (const std::exception&) {
    bump(write_errors);
  }
}

Recorder::Recorder(const std::filesystem::path& dir, Manifest manifest, RecorderOptions options) {
  if (manifest.cameras.size() > 1) throw std::invalid_argument("Recorder: records one camera, manifest lists more");
  create_directories_with_mode(dir);
  if (std::filesystem::exists(dir / kManifestFile)) {
    throw std::runtime_error("Recorder: " + dir.string() + " already holds a recording");
  }
  manifest.start_monotonic_ns = host_monotonic_ns();
  manifest.monotonic_to_realtime_ns = realtime_minus_monotonic_ns();
  impl_ = std::make_unique<Impl>(dir, std::move(manifest), options);
  Manifest& m = impl_->manifest;
  if (m.lidar) impl_->lidar = std::make_unique<UdpPcapWriter>(dir / m.lidar->file, m.monotonic_to_realtime_ns);
  if (m.imu) impl_->imu = std::make_unique<SerialCaptureWriter>(dir / m.imu->file, m.monotonic_to_realtime_ns);
  if (!m.cameras.empty()) impl_->camera = std::make_unique<EurocImageWriter>(dir / m.cameras[0].name);
  write_manifest(dir, m);  // a crash still leaves a readable recording
  if (options.start_writer) start();
}

Recorder::~Recorder() {
  try {
    close();
  } catch (...) {
    // Destructors must not throw; call close() to see manifest errors.
  }
}

bool Recorder::push_lidar(std::int64_t arrival_ns, const Endpoint& src, const Endpoint& dst,
                          std::span<const std::uint8_t> payload) {
  if (!impl_->lidar || !impl_->accepting.load(std::memory_order_acquire)) {
    bump(impl_->lidar_dropped);
    return false;
  }
  if (payload.size() > kRecorderMaxDatagram) {
    bump(impl_->oversize_dropped);
    return false;
  }
  LidarSlot slot;
  slot.arrival_ns = arrival_ns;
  slot.src = src;
  slot.dst = dst;
  slot.size = static_cast<std::uint16_t>(payload.size());
  std::copy(payload.begin(), payload.end(), slot.bytes.begin());
  if (!impl_->lidar_ring.push(slot)) {
    bump(impl_->lidar_dropped);
    return false;
  }
  return true;
}

bool Recorder::push_imu(std::int64_t arrival_ns, std::span<const std::uint8_t> bytes) {
  if (!impl_->imu || !impl_->accepting.load(std::memory_order_acquire)) {
    bump(impl_->imu_dropped);
    return false;
  }
  bool all = true;
  for (std::size_t at = 0; at < bytes.size(); at += kRecorderSerialSlot) {
    const auto piece = bytes.subspan(at, std::min(kRecorderSerialSlot, bytes.size() - at));
    SerialSlot slot;
    slot.arrival_ns = arrival_ns;
    slot.size = static_cast<std::uint16_t>(piece.size());
    std::copy(piece.begin(), piece.end(), slot.bytes.begin());
    if (!impl_->imu_ring.push(slot)) {
      bump(impl_->imu_dropped);
      all = false;
    }
  }
  return all;
}

bool Recorder::push_camera(std::int64_t stamp_ns, const GrayImage& image) {
  if (!impl_->camera || !impl_->accepting.load(std::memory_order_acquire) ||
      !impl_->camera_ring.push(CameraSlot{stamp_ns, image})) {
    bump(impl_->camera_dropped);
    return false;
  }
  return true;
}

void Recorder::start() {
  if (writer_.joinable() || closed_) return;
  writer_ = std::thread([this] { writer_loop(); });
}

void Recorder::writer_loop() {
  using namespace std::chrono_literals;
  std::int64_t last_flush_ns = host_monotonic_ns();
  while (true) {
    const bool stopping = stop_.load(std::memory_order_acquire);  // read before the last drain
    const std::size_t written = impl_->drain();
    const std::int64_t now_ns = host_monotonic_ns();
    if (now_ns - last_flush_ns >= impl_->options.flush_interval_ns) {
      impl_->flush();
      last_flush_ns = now_ns;
    }
    if (written == 0) {
      if (stopping) break;
      std::this_thread::sleep_for(1ms);  // the rings absorb seconds of data; no need to wake per item
    }
  }
}

void Recorder::close() {
  if (closed_) return;
  impl_->accepting.store(false, std::memory_order_release);
  start();  // a never-started recorder still drains what it holds
  stop_.store(true, std::memory_order_release);
  writer_.join();
  impl_->drain();  // pushes that raced the stop; the writer is gone, so this thread consumes
  closed_ = true;
  impl_->close_files();
  const RecorderStats s = stats();
  Manifest& m = impl_->manifest;
  m.dropped["lidar_queue_full"] = s.lidar_dropped;
  m.dropped["imu_queue_full"] = s.imu_dropped;
  m.dropped["camera_queue_full"] = s.camera_dropped;
  m.dropped["lidar_oversize"] = s.oversize_dropped;
  m.dropped["write_rejected"] = s.write_rejected;
  m.dropped["write_errors"] = s.write_errors;
  write_manifest(impl_->dir, m);
}

RecorderStats Recorder::stats() const {
  RecorderStats s;
  s.lidar_written = read(impl_->lidar_written);
  s.imu_written = read(impl_->imu_written);
  s.camera_written = read(impl_->camera_written);
  s.lidar_dropped = read(impl_->lidar_dropped);
  s.imu_dropped = read(impl_->imu_dropped);
  s.camera_dropped = read(impl_->camera_dropped);
  s.oversize_dropped = read(impl_->oversize_dropped);
  s.write_rejected = read(impl_->write_rejected);
  s.write_errors = read(impl_->write_errors);
  return s;
}

const Manifest& Recorder::manifest() const { return impl_->manifest; }

}  // namespace licd::recording
