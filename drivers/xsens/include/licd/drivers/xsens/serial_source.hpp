#pragma once
// Live MTi over a serial port (Boost.Asio serial_port, raw 8N1, no flow control by default;
// SerialPort is also the MAVLink companion link's transport, with RTS/CTS where wired). Low latency
// (ASYNC_LOW_LATENCY through TIOCSSERIAL) where the UART driver supports it. The source
// reconnects when the device disappears (USB unplug, pty closed) and returns.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <stop_token>
#include <string>

#include "licd/drivers/xsens/byte_transport.hpp"
#include "licd/drivers/xsens/device_control.hpp"
#include "licd/drivers/xsens/stream_decoder.hpp"

namespace licd::xsens {

struct SerialPortOptions {
  std::string device;          // e.g. /dev/ttyUSB0
  std::uint32_t baud = 115200;  // MTi factory default
  bool low_latency = true;
  bool rtscts = false;  // hardware flow control
};

class SerialPort : public ByteTransport {
 public:
  explicit SerialPort(SerialPortOptions options);
  ~SerialPort() override;
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  // Opens the port for this process alone (flock + TIOCEXCL) and configures it. False with a
  // reason in error() on failure, e.g. when another process holds the device.
  bool open();
  void close();
  bool is_open() const;
  bool low_latency_active() const { return low_latency_active_; }
  const std::string& error() const { return error_; }

  bool write_all(std::span<const std::uint8_t> bytes) override;
  // Never blocks: what the driver's buffer takes now (possibly less than asked; 0 when full),
  // nullopt on an error. Callable from another thread than read_some (not during open/close).
  std::optional<std::size_t> try_write(std::span<const std::uint8_t> bytes);
  std::optional<std::size_t> read_some(std::span<std::uint8_t> buffer,
                                       std::chrono::milliseconds timeout) override;

 private:
  bool claim_exclusive();
  bool configure();
  void try_low_latency();

  struct Impl;
  std::unique_ptr<Impl> impl_;
  SerialPortOptions options_;
  bool low_latency_active_ = false;
  std::string error_;
};

struct XsensSerialSourceOptions {
  SerialPortOptions port;
  std::optional<MeasurementConfig> configure;  // run the configuration sequence on connect
  std::chrono::milliseconds reconnect_interval{500};
  std::chrono::milliseconds read_timeout{100};  // how often the stop token is checked
};

struct XsensSerialStats {
  std::uint64_t connects = 0;
  std::uint64_t disconnects = 0;
  std::uint64_t open_failures = 0;
  std::uint64_t configure_failures = 0;
  std::uint64_t bytes = 0;
  bool low_latency = false;
  XsensStreamStats stream;
};

class XsensSerialSource {
 public:
  using BytesHandler = std::function<void(std::span<const std::uint8_t>, std::int64_t arrival_ns)>;

  explicit XsensSerialSource(XsensSerialSourceOptions options, HostTimeTranslator translator = {});

  // Raw-bytes tap (e.g. the recorder), called on the reading thread before decoding.
  void set_bytes_handler(BytesHandler handler) { on_bytes_ = std::move(handler); }

  // Blocks until stop is requested: open (retrying), configure if asked, read, decode,
  // deliver; reconnect whenever the port fails.
  void run(std::stop_token stop, const XsensStreamDecoder::DataHandler& on_data);

  XsensSerialStats stats() const;  // thread-safe snapshot

 private:
  bool connect(SerialPort& port, std::stop_token stop);
  void read_until_failure(SerialPort& port, std::stop_token stop,
                          const XsensStreamDecoder::DataHandler& on_data);
  void publish_stats();

  XsensSerialSourceOptions options_;
  XsensStreamDecoder decoder_;
  BytesHandler on_bytes_;
  XsensSerialStats working_;   // owned by the reading thread
  mutable std::mutex stats_mutex_;
  XsensSerialStats published_;
};

// CLOCK_MONOTONIC in nanoseconds (arrival stamps).
std::int64_t monotonic_now_ns();

}  // namespace licd::xsens
