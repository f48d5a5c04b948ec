#pragma once
// Live recording: capture threads hand bytes over without blocking, one writer thread owns
// the files. Each stream has its own lock-free single-producer/single-consumer ring
// (boost::lockfree::spsc_queue): a full ring drops the item and counts it, it never blocks
// the capture thread. recording.yaml holds the counters: rewritten every manifest_interval_ns
// while recording (closed: false) and at close (closed: true). The first failed write stops
// the recording cleanly (failed(), error()). docs/recording-format.md, "Live recording".
//
// Threading: push_lidar, push_imu and push_camera may each be called from one thread (its
// capture thread), concurrently with the others. start/close/stats from the owning thread.
// Stop the capture threads before close(): pushes after it are refused and counted.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <thread>

#include "licd/core/measurements.hpp"
#include "licd/drivers/recording/endpoint.hpp"
#include "licd/drivers/recording/manifest.hpp"

namespace licd::recording {

inline constexpr std::size_t kRecorderMaxDatagram = 2048;  // larger datagrams are dropped
inline constexpr std::size_t kRecorderSerialSlot = 1024;   // longer serial reads use more slots

struct RecorderOptions {
  std::size_t lidar_queue = 4096;   // datagrams (VLP-16: 754/s, so 5 s of disk stall)
  std::size_t imu_queue = 4096;     // serial chunks
  std::size_t camera_queue = 32;    // frames (pixels are shared, not copied)
  bool start_writer = true;         // false: start() later (tests, staged start-up)
  // Data reaches the disk at least this often: a SIGKILL loses at most this much of each stream
  // (less at high rates: stdio writes every 4 KiB) plus the last record, cut short.
  std::int64_t flush_interval_ns = 200'000'000;
  // recording.yaml is rewritten (atomically) this often with the counters, closed: false.
  std::int64_t manifest_interval_ns = 2'000'000'000;
  // Space kept aside (recording.yaml.reserve) and released when a manifest cannot be written:
  // a full disk still gets its final, truthful manifest.
  std::size_t manifest_reserve_bytes = 64U << 10U;
};

struct RecorderStats {
  std::uint64_t lidar_written = 0;
  std::uint64_t imu_written = 0;       // chunks
  std::uint64_t camera_written = 0;
  std::uint64_t lidar_dropped = 0;     // ring full
  std::uint64_t imu_dropped = 0;       // ring full (slots)
  std::uint64_t camera_dropped = 0;    // ring full or no camera in the manifest
  std::uint64_t oversize_dropped = 0;  // datagrams larger than kRecorderMaxDatagram
  std::uint64_t write_rejected = 0;    // refused by a file writer (time, size, encoder)
  std::uint64_t write_errors = 0;      // I/O errors while flushing
  std::uint64_t after_error_dropped = 0;  // items not written because recording had stopped on an error
};

class Recorder {
 public:
  // Creates `dir` and the files of the streams the manifest lists (the first camera only),
  // stamps the manifest with the start time and the monotonic->realtime offset, and writes it.
  Recorder(const std::filesystem::path& dir, Manifest manifest, RecorderOptions options = {});
  ~Recorder();  // close()
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Capture-thread side: never block, never allocate; false (and counted) if dropped.
  bool push_lidar(std::int64_t arrival_ns, const Endpoint& src, const Endpoint& dst,
                  std::span<const std::uint8_t> payload);
  bool push_imu(std::int64_t arrival_ns, std::span<const std::uint8_t> bytes);
  bool push_camera(std::int64_t stamp_ns, const GrayImage& image);

  void start();  // starts the writer thread (done by the constructor unless start_writer=false)
  // Drains the rings, closes the files and rewrites recording.yaml with the drop counters.
  void close();
  RecorderStats stats() const;
  const Manifest& manifest() const;  // owner thread, after close()
  // A write failed (full disk, I/O error): recording stopped at once, the files were closed and
  // recording.yaml rewritten with the counters and `error`; later pushes are refused (counted).
  // Poses and everything else go on. Safe from any thread.
  bool failed() const;
  // Asks the writer thread to flush the files and rewrite recording.yaml now (SIGHUP). Any thread.
  void request_checkpoint();
  std::uint64_t checkpoints() const;  // manifest rewrites done, periodic or requested
  std::string error() const;  // the first failure ("imu.pcap: No space left on device"); "" if none

 private:
  struct Impl;
  void writer_loop();

  std::unique_ptr<Impl> impl_;
  std::thread writer_;
  std::atomic<bool> stop_{false};
  bool closed_ = false;
};

}  // namespace licd::recording
