// Sources: pcap (real and synthetic, with foreign traffic), raw payload files, live UDP on
// loopback; all through the same driver, every rejection counted.
#include <gtest/gtest.h>
#include <pcap/pcap.h>
#include <time.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>
#include <vector>
#include <unistd.h>
#include <thread>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"  // Asio scheduler false positive at -O3
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#pragma GCC diagnostic pop

#include "licd/drivers/vlp16/driver.hpp"
#include "licd/drivers/vlp16/source.hpp"
#include "vlp16_test_util.hpp"

namespace licd::vlp16 {
namespace {

constexpr std::int64_t kS = 1'000'000'000LL;

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("licd_vlp16_" + std::to_string(::getpid()) + "_" + name);
}

// Ethernet [+ 802.1Q] + IPv4 + UDP around a payload.
std::vector<std::uint8_t> udp_frame(std::span<const std::uint8_t> payload, std::uint16_t port,
                                    bool vlan = false, std::uint16_t ethertype = 0x0800) {
  std::vector<std::uint8_t> f(12, 0xFF);
  auto be16 = [&](std::uint16_t v) {
    f.push_back(static_cast<std::uint8_t>(v >> 8));
    f.push_back(static_cast<std::uint8_t>(v & 0xFF));
  };
  if (vlan) {
    be16(0x8100);
    be16(7);
  }
  be16(ethertype);
  const auto udp_len = static_cast<std::uint16_t>(8 + payload.size());
  f.insert(f.end(), {0x45, 0x00});
  be16(static_cast<std::uint16_t>(20 + udp_len));
  f.insert(f.end(), {0, 0, 0x40, 0x00, 64, 17, 0, 0, 192, 168, 1, 201, 255, 255, 255, 255});
  be16(port);
  be16(port);
  be16(udp_len);
  be16(0);
  f.insert(f.end(), payload.begin(), payload.end());
  return f;
}

class PcapWriter {
 public:
  explicit PcapWriter(const std::filesystem::path& path)
      : pcap_(pcap_open_dead_with_tstamp_precision(DLT_EN10MB, 65535, PCAP_TSTAMP_PRECISION_NANO)),
        dumper_(pcap_dump_open(pcap_, path.c_str())) {}
  ~PcapWriter() {
    pcap_dump_close(dumper_);
    pcap_close(pcap_);
  }
  void write(const std::vector<std::uint8_t>& frame, std::int64_t t_ns, std::size_t caplen = 0) {
    pcap_pkthdr h{};
    h.ts.tv_sec = static_cast<time_t>(t_ns / kS);
    h.ts.tv_usec = static_cast<suseconds_t>(t_ns % kS);  // nanoseconds in a nano pcap
    h.len = static_cast<bpf_u_int32>(frame.size());
    h.caplen = static_cast<bpf_u_int32>(caplen ? caplen : frame.size());
    pcap_dump(reinterpret_cast<u_char*>(dumper_), &h, frame.data());
  }

 private:
  pcap_t* pcap_;
  pcap_dumper_t* dumper_;
};

TEST(Vlp16Sources, RealSinglePcapBecomesASweepWithAbsoluteTime) {
  const auto path = test::shared_vlp16_dir() / "single.pcap";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data absent: " << path;
  std::vector<LidarSweep> sweeps;
  Vlp16Driver driver({}, [&](LidarSweep&& s) { sweeps.push_back(std::move(s)); });
  FileReadStats file;
  ASSERT_TRUE(read_pcap(path.string(), [&](const Datagram& d) { driver.on_datagram(d); }, file));
  EXPECT_EQ(file.delivered, 1U);
  EXPECT_TRUE(sweeps.empty());  // one packet is not a full turn
  driver.finish();
  ASSERT_EQ(sweeps.size(), 1U);
  const LidarSweep& s = sweeps[0];
  EXPECT_EQ(s.packets, 1U);
  EXPECT_EQ(s.points.size(), 260U);
  // 2015-07-23 21:00:00 UTC + 2467.108343 s, resolved against the capture time 21:41:05.703.
  EXPECT_EQ(s.stamp.sensor_ns, 1437685200LL * kS + 2467108343LL * 1000);
  EXPECT_EQ(s.stamp.arrival_ns, 1437687665LL * kS + 703255000LL);
  EXPECT_NEAR(s.points.front().range_m, 6.524f, 1e-6f);
  EXPECT_EQ(s.points.front().intensity, 4);
  EXPECT_EQ(s.points.front().ring, 0);
  EXPECT_EQ(driver.stats().data_packets, 1U);
}

TEST(Vlp16Sources, SyntheticPcapFiltersAndCountsEverything) {
  const auto path = temp_path("synthetic.pcap");
  const auto packets = test::spin(3, 10.0);
  RawPositionPacket position;
  position.timestamp_us = 5000;
  position.pps = PpsStatus::Synchronizing;
  std::array<std::uint8_t, kPositionPacketSize> position_bytes{};
  encode_position_packet(position, position_bytes);
  const std::vector<std::uint8_t> odd_size(1000, 0);
  {
    PcapWriter w(path);
    std::int64_t t = 1'700'000'000LL * kS;
    w.write(udp_frame(test::encode(packets[0]), kDataPort), t += 1000);
    w.write(udp_frame(test::encode(packets[1]), kDataPort, /*vlan=*/true), t += 1000);
    w.write(udp_frame(position_bytes, kPositionPort), t += 1000);
    w.write(udp_frame(test::encode(packets[2]), 9999), t += 1000);                 // other port
    w.write(udp_frame(test::encode(packets[2]), kDataPort, false, 0x0806), t += 1000);  // not IP
    w.write(udp_frame(test::encode(packets[2]), kDataPort), t += 1000, 600);      // truncated
    w.write(udp_frame(odd_size, kDataPort), t += 1000);                            // wrong size
    w.write(udp_frame(test::encode(packets[2]), kDataPort), t += 1000);
  }
  std::vector<PositionMeasurement> positions;
  int translations = 0;
  Vlp16Driver driver({}, {}, [&](const PositionMeasurement& m) { positions.push_back(m); },
                     [&](std::int64_t sensor_ns, std::int64_t) {
                       ++translations;
                       return sensor_ns + 5 * kS;
                     });
  FileReadStats file;
  ASSERT_TRUE(read_pcap(path.string(), [&](const Datagram& d) { driver.on_datagram(d); }, file));
  std::filesystem::remove(path);
  EXPECT_EQ(file.records, 8U);
  EXPECT_EQ(file.delivered, 5U);
  EXPECT_EQ(file.other_port, 1U);
  EXPECT_EQ(file.not_udp, 1U);
  EXPECT_EQ(file.truncated, 1U);
  const DriverStats st = driver.stats();
  EXPECT_EQ(st.data_packets, 3U);
  EXPECT_EQ(st.position_packets, 1U);
  EXPECT_EQ(st.data_rejected[static_cast<std::size_t>(ParseStatus::WrongSize)], 1U);
  ASSERT_EQ(positions.size(), 1U);
  EXPECT_EQ(positions[0].raw.pps, PpsStatus::Synchronizing);
  EXPECT_EQ(positions[0].nmea_status, NmeaStatus::Empty);
  // Data packets feed the translator; the position packet reuses their offset.
  EXPECT_EQ(translations, 3);
  EXPECT_EQ(positions[0].stamp.host_ns - positions[0].stamp.sensor_ns, 5 * kS);
  EXPECT_EQ(st.sweep.packets_lost, 0U);
}

TEST(Vlp16Sources, RawPayloadFile) {
  const auto path = temp_path("raw.bin");
  const auto packets = test::spin(5, 10.0);
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    for (const auto& p : packets) {
      const auto bytes = test::encode(p);
      std::fwrite(bytes.data(), 1, bytes.size(), f);
    }
    std::fwrite(packets.data(), 1, 100, f);  // a torn last write
    std::fclose(f);
  }
  Vlp16Driver driver({}, {});
  FileReadStats file;
  ASSERT_TRUE(read_raw_payloads(path.string(), [&](const Datagram& d) { driver.on_datagram(d); }, file));
  std::filesystem::remove(path);
  EXPECT_EQ(file.delivered, 5U);
  EXPECT_EQ(file.truncated, 1U);
  EXPECT_EQ(driver.stats().data_packets, 5U);
  EXPECT_EQ(driver.stats().sweep.packets_lost, 0U);

  FileReadStats missing;
  EXPECT_FALSE(read_raw_payloads("/nonexistent/licd.bin", [](const Datagram&) {}, missing));
  EXPECT_FALSE(missing.error.empty());
  EXPECT_FALSE(read_pcap("/nonexistent/licd.pcap", [](const Datagram&) {}, missing));
}

std::int64_t clock_ns(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kS + ts.tv_nsec;
}

TEST(Vlp16Sources, LiveUdpOnLoopback) {
  UdpSourceConfig config;
  config.bind_address = "127.0.0.1";
  config.data_port = 0;  // ephemeral ports: tests must not collide with a real sensor
  config.position_port = 0;
  config.source_address = "127.0.0.1";
  std::vector<Datagram> got;
  std::vector<std::vector<std::uint8_t>> payloads;
  std::mutex mutex;
  Vlp16Driver driver({}, {});
  UdpSource source(config, [&](const Datagram& d) {
    std::lock_guard lock(mutex);
    got.push_back(d);
    payloads.emplace_back(d.payload.begin(), d.payload.end());
    driver.on_datagram(Datagram{payloads.back(), d.arrival_ns, d.utc_ns,
                                d.dst_port == source.data_port() ? kDataPort : kPositionPort});
  });
  EXPECT_GT(source.receive_buffer_bytes(), 0);
  ASSERT_NE(source.data_port(), 0);
  ASSERT_NE(source.position_port(), 0);
  std::thread runner([&] { source.run(); });

  namespace asio = boost::asio;
  asio::io_context io;
  asio::ip::udp::socket sender(io, asio::ip::udp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
  asio::ip::udp::socket stranger(io, asio::ip::udp::endpoint(asio::ip::make_address("127.0.0.2"), 0));
  const asio::ip::udp::endpoint data_to(asio::ip::make_address("127.0.0.1"), source.data_port());
  const asio::ip::udp::endpoint position_to(asio::ip::make_address("127.0.0.1"), source.position_port());
  const auto packets = test::spin(4, 10.0);
  const std::int64_t mono_before = clock_ns(CLOCK_MONOTONIC);
  const std::int64_t real_before = clock_ns(CLOCK_REALTIME);
  for (const auto& p : packets) sender.send_to(asio::buffer(test::encode(p)), data_to);
  std::array<std::uint8_t, kPositionPacketSize> position{};
  encode_position_packet(RawPositionPacket{}, position);
  sender.send_to(asio::buffer(position), position_to);
  stranger.send_to(asio::buffer(test::encode(packets[0])), data_to);  // filtered out

  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (std::chrono::steady_clock::now() < deadline && source.stats().received < 6) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  source.stop();
  runner.join();
  const std::int64_t mono_after = clock_ns(CLOCK_MONOTONIC);

  const UdpSourceStats st = source.stats();
  EXPECT_EQ(st.received, 6U);
  EXPECT_EQ(st.filtered, 1U);
  ASSERT_EQ(got.size(), 5U);
  for (const Datagram& d : got) {
    EXPECT_GE(d.arrival_ns, mono_before - 1'000'000);  // kernel stamp, on the monotonic base
    EXPECT_LE(d.arrival_ns, mono_after);
    EXPECT_GE(d.utc_ns, real_before - 1'000'000);
  }
  EXPECT_EQ(driver.stats().data_packets, 4U);
  EXPECT_EQ(driver.stats().position_packets, 1U);
  EXPECT_EQ(payloads[0].size(), kDataPacketSize);
  const auto first = test::encode(packets[0]);
  EXPECT_TRUE(std::equal(first.begin(), first.end(), payloads[0].begin()));

  // stop() before run() makes run() return at once.
  source.stop();
  source.run();
}

// Without source_address the source locks onto the first sender: a second VLP-16 (or anyone)
// on the same port is counted and logged once, never merged into the sweeps. After the locked
// sender has been silent for relock_after_ns the next sender takes over.
TEST(Vlp16Sources, LocksOntoTheFirstSenderAndCountsTheOthers) {
  UdpSourceConfig config;
  config.bind_address = "127.0.0.1";
  config.data_port = 0;
  config.position_port = 0;
  config.relock_after_ns = 1'500'000'000;  // far above any scheduling stall between sends
  std::vector<std::string> events;
  std::mutex mutex;
  config.on_source_event = [&](bool, const std::string& e) {
    std::lock_guard lock(mutex);
    events.push_back(e);
  };
  std::atomic<int> delivered{0};
  UdpSource source(config, [&](const Datagram&) { ++delivered; });
  EXPECT_EQ(source.source(), "");
  std::thread runner([&] { source.run(); });

  namespace asio = boost::asio;
  asio::io_context io;
  asio::ip::udp::socket first(io, asio::ip::udp::endpoint(asio::ip::make_address("127.0.0.2"), 0));
  asio::ip::udp::socket second(io, asio::ip::udp::endpoint(asio::ip::make_address("127.0.0.3"), 0));
  const asio::ip::udp::endpoint data_to(asio::ip::make_address("127.0.0.1"), source.data_port());
  const auto packets = test::spin(6, 10.0);
  auto wait_received = [&](std::uint64_t n) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (std::chrono::steady_clock::now() < deadline && source.stats().received < n) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  };
  first.send_to(asio::buffer(test::encode(packets[0])), data_to);
  wait_received(1);
  second.send_to(asio::buffer(test::encode(packets[1])), data_to);
  second.send_to(asio::buffer(test::encode(packets[2])), data_to);
  first.send_to(asio::buffer(test::encode(packets[3])), data_to);
  wait_received(4);
  EXPECT_EQ(source.source(), "127.0.0.2");
  EXPECT_EQ(source.stats().filtered, 2U);
  EXPECT_EQ(delivered.load(), 2);
  {
    std::lock_guard lock(mutex);
    ASSERT_EQ(events.size(), 2U);  // locked, then the foreign sender once
    EXPECT_NE(events[0].find("accepting packets from 127.0.0.2"), std::string::npos) << events[0];
    EXPECT_NE(events[1].find("ignoring packets from 127.0.0.3"), std::string::npos) << events[1];
  }
  // The locked sender falls silent (a re-addressed sensor): at least relock_after_ns later, the
  // next sender is accepted, and that is logged.
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  second.send_to(asio::buffer(test::encode(packets[4])), data_to);
  wait_received(5);
  source.stop();
  runner.join();
  EXPECT_EQ(source.source(), "127.0.0.3");
  EXPECT_EQ(source.stats().relocks, 1U);
  EXPECT_EQ(delivered.load(), 3);
  std::lock_guard lock(mutex);
  ASSERT_EQ(events.size(), 3U);
  EXPECT_NE(events[2].find("now accepting 127.0.0.3"), std::string::npos) << events[2];
}

TEST(Vlp16Sources, BindFailureThrows) {
  UdpSourceConfig config;
  config.bind_address = "not-an-address";
  EXPECT_THROW(UdpSource(config, [](const Datagram&) {}), std::runtime_error);
}

}  // namespace
}  // namespace licd::vlp16
