#include "licd/drivers/recording/recorder.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <stdexcept>
#include <string>
#include <vector>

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
  Counter after_error_dropped{0};
  // Written and flushed without error: certainly in the files (the manifest's `recorded`).
  std::uint64_t lidar_on_disk = 0, imu_on_disk = 0, camera_on_disk = 0;
  void note_on_disk() {
    lidar_on_disk = read(lidar_written);
    imu_on_disk = read(imu_written);
    camera_on_disk = read(camera_written);
  }
  std::string first_error;         // set once, before `failed` is released
  std::atomic<bool> failed{false};
  std::atomic<bool> checkpoint_requested{false};
  Counter checkpoints{0};

  std::filesystem::path reserve_path() const { return dir / (std::string(kManifestFile) + ".reserve"); }
  void make_reserve() const;
  std::size_t drain();
  std::size_t discard();
  void flush();
  void close_files();
  std::string io_error() const;
  void fail(const std::string& error);
  void update_manifest(bool closed);
  void write_manifest_or_use_reserve();
};

// Keeps manifest_reserve_bytes allocated in the recording's file system; released (deleted)
// only to write a manifest that did not fit.
void Recorder::Impl::make_reserve() const {
  if (options.manifest_reserve_bytes == 0) return;
  const int fd = ::open(reserve_path().c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) return;
  const auto size = static_cast<off_t>(options.manifest_reserve_bytes);
  if (::posix_fallocate(fd, 0, size) != 0) {  // file systems without fallocate: real blocks
    const std::vector<char> zeros(options.manifest_reserve_bytes, 0);
    if (::write(fd, zeros.data(), zeros.size()) != static_cast<ssize_t>(zeros.size())) {
      ::close(fd);
      ::unlink(reserve_path().c_str());
      return;
    }
  }
  ::close(fd);
}

void Recorder::Impl::write_manifest_or_use_reserve() {
  try {
    write_manifest(dir, manifest);
  } catch (const ManifestError&) {
    std::error_code ec;
    if (!std::filesystem::remove(reserve_path(), ec)) throw;
    write_manifest(dir, manifest);
  }
}

// The manifest with the counters of what the files hold now (call after flush()).
void Recorder::Impl::update_manifest(bool closed) {
  Manifest& m = manifest;
  m.recorded["lidar_datagrams"] = lidar_on_disk;
  m.recorded["imu_chunks"] = imu_on_disk;
  m.recorded["camera_frames"] = camera_on_disk;
  m.dropped["lidar_queue_full"] = read(lidar_dropped);
  m.dropped["imu_queue_full"] = read(imu_dropped);
  m.dropped["camera_queue_full"] = read(camera_dropped);
  m.dropped["lidar_oversize"] = read(oversize_dropped);
  m.dropped["write_rejected"] = read(write_rejected);
  m.dropped["write_errors"] = read(write_errors);
  if (!first_error.empty()) m.dropped["after_write_error"] = read(after_error_dropped);
  m.closed = closed;
  m.error = first_error;
  write_manifest_or_use_reserve();
}

std::string Recorder::Impl::io_error() const {
  if (lidar && !lidar->io_error().empty()) return lidar->io_error();
  if (imu && !imu->io_error().empty()) return imu->io_error();
  return {};
}

// The first failed write: stop taking data, close the files, leave a truthful manifest.
void Recorder::Impl::fail(const std::string& error) {
  if (failed.load(std::memory_order_relaxed)) return;
  accepting.store(false, std::memory_order_release);
  bump(write_errors);
  first_error = error;
  failed.store(true, std::memory_order_release);
  close_files();
  discard();
  try {
    update_manifest(/*closed=*/true);
  } catch (const std::exception&) {
    // The manifest written before stays: valid, with older counters.
  }
}

// Items still in the rings after a failure: counted, not written.
std::size_t Recorder::Impl::discard() {
  std::size_t n = 0;
  n += lidar_ring.consume_all([](const LidarSlot&) {});
  n += imu_ring.consume_all([](const SerialSlot&) {});
  n += camera_ring.consume_all([](const CameraSlot&) {});
  after_error_dropped.fetch_add(n, std::memory_order_relaxed);
  return n;
}

std::size_t Recorder::Impl::drain() {
  if (failed.load(std::memory_order_acquire)) return discard();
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
    if (io_error().empty()) note_on_disk();
  } catch (const std::exception& e) {
    const std::string error = io_error();
    fail(error.empty() ? e.what() : error);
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
  impl_->make_reserve();
  impl_->update_manifest(/*closed=*/false);  // a crash still leaves a readable recording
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
  if (impl_->failed.load(std::memory_order_relaxed)) {
    bump(impl_->after_error_dropped);
    return false;
  }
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
  if (impl_->failed.load(std::memory_order_relaxed)) {
    bump(impl_->after_error_dropped);
    return false;
  }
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
  if (impl_->failed.load(std::memory_order_relaxed)) {
    bump(impl_->after_error_dropped);
    return false;
  }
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
  std::int64_t last_flush_ns = host_monotonic_ns(), last_manifest_ns = last_flush_ns;
  while (true) {
    const bool stopping = stop_.load(std::memory_order_acquire);  // read before the last drain
    const std::size_t written = impl_->drain();
    if (const std::string error = impl_->io_error(); !error.empty()) impl_->fail(error);
    const std::int64_t now_ns = host_monotonic_ns();
    if (now_ns - last_flush_ns >= impl_->options.flush_interval_ns && !failed()) {
      impl_->flush();
      last_flush_ns = now_ns;
    }
    const bool requested = impl_->checkpoint_requested.exchange(false, std::memory_order_acq_rel);
    if ((requested || now_ns - last_manifest_ns >= impl_->options.manifest_interval_ns) && !failed()) {
      impl_->flush();
      try {
        if (!failed()) {
          impl_->update_manifest(/*closed=*/false);
          bump(impl_->checkpoints);
        }
      } catch (const std::exception& e) {
        impl_->fail(e.what());  // the disk is full: stop while the old manifest still stands
      }
      last_manifest_ns = now_ns;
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
  if (!failed()) {
    impl_->close_files();
    if (const std::string error = impl_->io_error(); !error.empty()) {
      impl_->fail(error);  // the last flush failed: the manifest says so
    } else {
      impl_->note_on_disk();
    }
  }
  std::error_code ec;
  if (failed()) {
    // fail() left a truthful manifest; this only adds what was refused since, if it fits.
    try {
      impl_->update_manifest(/*closed=*/true);
    } catch (const std::exception&) {
    }
    std::filesystem::remove(impl_->reserve_path(), ec);
    return;
  }
  impl_->update_manifest(/*closed=*/true);
  std::filesystem::remove(impl_->reserve_path(), ec);
}

void Recorder::request_checkpoint() { impl_->checkpoint_requested.store(true, std::memory_order_release); }

std::uint64_t Recorder::checkpoints() const { return read(impl_->checkpoints); }

bool Recorder::failed() const { return impl_->failed.load(std::memory_order_acquire); }

std::string Recorder::error() const { return failed() ? impl_->first_error : std::string(); }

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
  s.after_error_dropped = read(impl_->after_error_dropped);
  return s;
}

const Manifest& Recorder::manifest() const { return impl_->manifest; }

}  // namespace licd::recording
