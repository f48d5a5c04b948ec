#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <poll.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <thread>
#include <vector>

#include "fake_mti.hpp"
#include "licd/drivers/recording/pcap_writers.hpp"
#include "licd/drivers/xsens/file_source.hpp"
#include "licd/drivers/xsens/serial_source.hpp"
#include "licd/drivers/xsens/stream_decoder.hpp"

extern char** environ;

namespace {
using namespace licd::xsens;
using namespace std::chrono_literals;
namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;
using licd::ImuSample;

Bytes imu_frame(std::uint16_t counter) {
  MtData2Packet p;
  p.packet_counter = counter;
  p.sample_time_fine = 10000u + 25u * counter;  // 400 Hz
  p.acceleration = {0.0, 0.0, 9.81};
  p.rate_of_turn = {0.001 * counter, 0.0, 0.0};
  return encode_mtdata2_frame(p);
}

TEST(StreamDecoder, DeliversPacketsSamplesAndOtherFrames) {
  XsensStreamDecoder decoder;
  std::vector<std::uint8_t> other_ids;
  decoder.set_frame_handler([&](const XbusFrame& f) { other_ids.push_back(f.message_id); });
  Bytes stream = imu_frame(0);
  const Bytes error = build_error(0x04);
  stream.insert(stream.end(), error.begin(), error.end());
  const Bytes second = imu_frame(2);
  stream.insert(stream.end(), second.begin(), second.end());
  stream.insert(stream.end(), {0xFA, 0xFF, 0x36, 0x05, 0x10});  // truncated at the end

  std::vector<ImuSample> samples;
  auto on_data = [&](const MtData2Packet&, const std::optional<ImuSample>& s) {
    if (s) samples.push_back(*s);
  };
  decoder.push(stream, 1234, on_data);
  decoder.finish(1234, on_data);
  ASSERT_EQ(samples.size(), 2u);
  EXPECT_EQ(samples[1].lost_before, 1u);
  EXPECT_EQ(samples[1].stamp.arrival_ns, 1234);
  EXPECT_EQ(other_ids, (std::vector<std::uint8_t>{mid::kError}));
  const XsensStreamStats st = decoder.stats();
  EXPECT_EQ(st.device_errors, 1u);
  EXPECT_EQ(st.last_error_code, 0x04);
  EXPECT_EQ(st.framer.frames, 3u);
  EXPECT_EQ(st.framer.bytes_skipped, 5u);
  EXPECT_EQ(st.imu.lost_samples, 1u);
}

TEST(FileSource, RawCaptureFile) {
  const fs::path path = fs::path(LICD_SHARED_DATA_DIR) / "xsens" / "set1" / "output.bin";
  if (!fs::exists(path)) GTEST_SKIP() << "shared Xsens capture not found: " << path;
  XsensFileSource source(path);
  std::size_t packets = 0, samples = 0;
  ASSERT_TRUE(source.run([&](const MtData2Packet&, const std::optional<ImuSample>& s) {
    ++packets;
    if (s) {
      ++samples;
      EXPECT_EQ(s->stamp.arrival_ns, s->stamp.sensor_ns);  // raw files carry no arrival time
    }
  }));
  EXPECT_EQ(packets, 100u);
  EXPECT_EQ(samples, source.stats().imu.samples);
  EXPECT_GT(samples, 0u);
  EXPECT_EQ(source.stats().framer.bad_checksums, 0u);

  XsensFileSource missing("/nonexistent/output.bin");
  EXPECT_FALSE(missing.run({}));
  EXPECT_NE(missing.error().find("cannot open"), std::string::npos);
}

// The project's timed capture (imu.pcap): the same stream, chunked as serial reads were,
// each chunk stamped with its arrival time.
TEST(FileSource, TimedCaptureReplaysWithArrivalTimes) {
  const fs::path raw = fs::path(LICD_SHARED_DATA_DIR) / "xsens" / "set1" / "output.bin";
  if (!fs::exists(raw)) GTEST_SKIP() << "shared Xsens capture not found: " << raw;
  std::ifstream in(raw, std::ios::binary);
  const Bytes bytes(std::istreambuf_iterator<char>(in), {});

  const fs::path pcap = fs::temp_directory_path() / ("licd_xsens_imu_" + std::to_string(getpid()) + ".pcap");
  const std::int64_t offset = 1'600'000'000'000'000'000;  // monotonic -> realtime
  const std::int64_t t0 = 5'000'000'000;
  std::vector<std::pair<std::size_t, std::int64_t>> chunk_ends;  // (end offset, arrival)
  {
    licd::recording::SerialCaptureWriter writer(pcap, offset);
    std::size_t at = 0;
    for (std::size_t i = 0; at < bytes.size(); ++i) {
      const std::size_t n = std::min<std::size_t>(17 + (i * 37) % 200, bytes.size() - at);
      const std::int64_t arrival = t0 + static_cast<std::int64_t>(i) * 1'000'000;
      writer.write(arrival, std::span(bytes).subspan(at, n));
      at += n;
      chunk_ends.emplace_back(at, arrival);
    }
  }
  XsensFileSource timed(pcap, {}, offset);
  XsensFileSource plain(raw);
  std::vector<MtData2Packet> timed_packets, plain_packets;
  std::vector<std::int64_t> arrivals;
  ASSERT_TRUE(timed.run([&](const MtData2Packet& p, const std::optional<ImuSample>& s) {
    timed_packets.push_back(p);
    if (s) arrivals.push_back(s->stamp.arrival_ns);
  })) << timed.error();
  ASSERT_TRUE(plain.run([&](const MtData2Packet& p, const std::optional<ImuSample>&) {
    plain_packets.push_back(p);
  }));
  fs::remove(pcap);
  EXPECT_EQ(timed.format(), CaptureFormat::SerialPcap);
  EXPECT_EQ(plain.format(), CaptureFormat::RawXbus);
  EXPECT_EQ(timed.records(), chunk_ends.size());
  EXPECT_EQ(timed_packets, plain_packets);
  ASSERT_FALSE(arrivals.empty());
  // Each sample carries the arrival time of the read that completed its frame.
  for (std::int64_t a : arrivals) {
    EXPECT_GE(a, t0);
    EXPECT_LE(a, chunk_ends.back().second);
    EXPECT_EQ((a - t0) % 1'000'000, 0);
  }
  EXPECT_LT(arrivals.front(), arrivals.back());
}

TEST(FileSource, PcapOfAnotherLinkTypeIsRefused) {
  const fs::path pcap = fs::temp_directory_path() / ("licd_xsens_eth_" + std::to_string(getpid()) + ".pcap");
  {
    licd::recording::UdpPcapWriter writer(pcap);
    const Bytes payload{1, 2, 3};
    writer.write(1'000'000'000, {}, {}, payload);
  }
  XsensFileSource source(pcap);
  EXPECT_FALSE(source.run({}));
  EXPECT_NE(source.error().find("link type"), std::string::npos) << source.error();
  fs::remove(pcap);
}

// --- live serial source over a socat pty pair -------------------------------------------

class SocatPair {
 public:
  explicit SocatPair(fs::path dir) : dir_(std::move(dir)) {}
  ~SocatPair() { stop(); }

  bool start() {
    const std::string a = "pty,raw,echo=0,link=" + device().string();
    const std::string b = "pty,raw,echo=0,link=" + peer().string();
    std::vector<std::string> args{"socat", a, b};
    std::vector<char*> argv;
    for (auto& s : args) argv.push_back(s.data());
    argv.push_back(nullptr);
    if (posix_spawnp(&pid_, "socat", nullptr, nullptr, argv.data(), environ) != 0) return false;
    for (int i = 0; i < 200; ++i) {
      if (fs::exists(device()) && fs::exists(peer())) return true;
      std::this_thread::sleep_for(10ms);
    }
    return false;
  }
  void stop() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  fs::path device() const { return dir_ / "mti"; }  // what the source opens
  fs::path peer() const { return dir_ / "peer"; }   // the test plays the MTi here

 private:
  fs::path dir_;
  pid_t pid_ = -1;
};

template <typename Pred>
bool wait_for(Pred pred, std::chrono::milliseconds timeout = 5000ms) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (pred()) return true;
    std::this_thread::sleep_for(5ms);
  }
  return pred();
}

bool write_frames(const fs::path& peer, std::uint16_t first, std::uint16_t count) {
  const int fd = ::open(peer.c_str(), O_RDWR | O_NOCTTY);
  if (fd < 0) return false;
  bool ok = true;
  for (std::uint16_t i = first; i < first + count; ++i) {
    const Bytes f = imu_frame(i);
    ok = ok && ::write(fd, f.data(), f.size()) == static_cast<ssize_t>(f.size());
  }
  ::close(fd);
  return ok;
}

TEST(SerialSource, ReadsAPtyAndReconnectsWhenTheDeviceReturns) {
  if (std::system("command -v socat > /dev/null 2>&1") != 0) GTEST_SKIP() << "socat not installed";
  const fs::path dir = fs::temp_directory_path() / ("licd_xsens_pty_" + std::to_string(getpid()));
  fs::create_directories(dir);
  SocatPair pty(dir);
  ASSERT_TRUE(pty.start());

  XsensSerialSourceOptions options;
  options.port.device = pty.device().string();
  options.port.baud = 921600;
  options.reconnect_interval = 20ms;
  options.read_timeout = 10ms;
  XsensSerialSource source(options);
  std::mutex mutex;
  std::vector<ImuSample> samples;
  const std::int64_t t0 = monotonic_now_ns();
  std::jthread reader([&](std::stop_token stop) {
    source.run(stop, [&](const MtData2Packet&, const std::optional<ImuSample>& s) {
      if (!s) return;
      std::lock_guard lock(mutex);
      samples.push_back(*s);
    });
  });
  auto sample_count = [&] {
    std::lock_guard lock(mutex);
    return samples.size();
  };

  ASSERT_TRUE(wait_for([&] { return source.stats().connects == 1; }));
  ASSERT_TRUE(write_frames(pty.peer(), 0, 10));
  ASSERT_TRUE(wait_for([&] { return sample_count() == 10; })) << sample_count();

  pty.stop();  // the device disappears ...
  ASSERT_TRUE(wait_for([&] { return source.stats().disconnects == 1; }));
  ASSERT_TRUE(pty.start());  // ... and returns
  ASSERT_TRUE(wait_for([&] { return source.stats().connects == 2; }));
  ASSERT_TRUE(write_frames(pty.peer(), 10, 10));
  ASSERT_TRUE(wait_for([&] { return sample_count() == 20; })) << sample_count();

  reader.request_stop();
  reader.join();
  const std::int64_t t1 = monotonic_now_ns();
  const XsensSerialStats st = source.stats();
  EXPECT_EQ(st.stream.framer.frames, 20u);
  EXPECT_EQ(st.stream.framer.bad_checksums, 0u);
  EXPECT_EQ(st.bytes, 20 * imu_frame(0).size());
  std::lock_guard lock(mutex);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_GE(samples[i].stamp.arrival_ns, t0);
    EXPECT_LE(samples[i].stamp.arrival_ns, t1);
    // in order, none lost or duplicated (float32 on the wire)
    EXPECT_EQ(samples[i].w_m.x(), static_cast<double>(static_cast<float>(0.001 * static_cast<double>(i))));
  }
  EXPECT_EQ(samples[10].lost_before, 0u);  // the time series restarted with the connection
  fs::remove_all(dir);
}

// The live path end to end: the source opens the port, runs the configuration sequence
// against a (fake) MTi on the other end of the pty, then decodes its stream.
TEST(SerialSource, ConfiguresTheDeviceOnConnect) {
  if (std::system("command -v socat > /dev/null 2>&1") != 0) GTEST_SKIP() << "socat not installed";
  const fs::path dir = fs::temp_directory_path() / ("licd_xsens_cfg_" + std::to_string(getpid()));
  fs::create_directories(dir);
  SocatPair pty(dir);
  ASSERT_TRUE(pty.start());

  licd::xsens::testing::FakeMti device;  // starts streaming, like a powered MTi
  std::jthread mti([&](std::stop_token stop) {
    const int fd = ::open(pty.peer().c_str(), O_RDWR | O_NOCTTY);
    if (fd < 0) return;
    std::array<std::uint8_t, 1024> buffer{};
    while (!stop.stop_requested()) {
      pollfd pfd{fd, POLLIN, 0};
      if (::poll(&pfd, 1, 1) > 0 && (pfd.revents & POLLIN) != 0) {
        const ssize_t n = ::read(fd, buffer.data(), buffer.size());
        if (n > 0) device.write_all(std::span<const std::uint8_t>(buffer.data(), static_cast<std::size_t>(n)));
      }
      const auto out = device.read_some(buffer, 0ms);
      if (out && *out > 0 && ::write(fd, buffer.data(), *out) < 0) break;
    }
    ::close(fd);
  });

  XsensSerialSourceOptions options;
  options.port.device = pty.device().string();
  options.reconnect_interval = 20ms;
  options.read_timeout = 10ms;
  MeasurementConfig config;
  config.imu_rate_hz = 200;
  config.ack_timeout = 1000ms;
  options.configure = config;
  XsensSerialSource source(options);
  std::atomic<std::size_t> samples{0};
  std::jthread reader([&](std::stop_token stop) {
    source.run(stop, [&](const MtData2Packet&, const std::optional<ImuSample>& s) {
      if (s) ++samples;
    });
  });
  ASSERT_TRUE(wait_for([&] { return samples.load() >= 20; })) << samples.load();
  reader.request_stop();
  reader.join();
  mti.request_stop();
  mti.join();
  EXPECT_EQ(device.configuration, output_configuration(config));
  EXPECT_TRUE(device.measuring);
  const XsensSerialStats st = source.stats();
  EXPECT_EQ(st.connects, 1u);
  EXPECT_EQ(st.configure_failures, 0u);
  EXPECT_EQ(st.stream.imu.inertial_steps_back, 0u);
  fs::remove_all(dir);
}

// Exclusive serial access (issue 15): a device another process has locked is refused, naming
// it, and the port is free again once its holder closes it.
TEST(SerialPortTest, RefusesADeviceAnotherProcessHoldsAndOpensItOnceReleased) {
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(::grantpt(master), 0);
  ASSERT_EQ(::unlockpt(master), 0);
  const std::string device = ::ptsname(master);
  SerialPortOptions options;
  options.device = device;
  options.low_latency = false;

  SerialPort first(options);
  ASSERT_TRUE(first.open()) << first.error();
  SerialPort second(options);
  EXPECT_FALSE(second.open());
  EXPECT_NE(second.error().find(device + ": in use by another process"), std::string::npos) << second.error();
  first.close();
  EXPECT_TRUE(second.open()) << second.error();
  ::close(master);
}

}  // namespace
