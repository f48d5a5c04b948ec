#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "licd/drivers/recording/recording.hpp"
#include "licd/drivers/recording/recording_reader.hpp"
#include "temp_dir.hpp"

namespace licd::recording {
namespace {

constexpr std::int64_t kOffset = 1'765'000'000'000'000'000;  // monotonic -> realtime
const Endpoint kLidar{{192, 168, 1, 201}, 2368};
const Endpoint kHost{{192, 168, 1, 77}, 2368};

std::vector<std::uint8_t> pattern(std::size_t n, std::uint8_t seed) {
  std::vector<std::uint8_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<std::uint8_t>(seed * 31 + i);
  return v;
}

GrayImage image(std::uint8_t value) {
  auto pixels = std::make_shared<std::vector<std::uint8_t>>(16 * 12, value);
  return GrayImage{16, 12, 16, pixels};
}

Manifest full_manifest() {
  Manifest m;
  m.source = "test";
  m.monotonic_to_realtime_ns = kOffset;
  m.lidar = LidarStream{};
  m.imu = ImuStream{};
  m.cameras.push_back(CameraStream{"cam0", 16, 12, 20.0, ""});
  return m;
}

// A recording written with the plain writers, as the simulator does.
void write_recording(const std::filesystem::path& dir, int lidar_packets) {
  write_manifest(dir, full_manifest());
  UdpPcapWriter lidar(dir / "lidar.pcap", kOffset);
  SerialCaptureWriter imu(dir / "imu.pcap", kOffset);
  EurocImageWriter cam(dir / "cam0");
  for (int i = 0; i < lidar_packets; ++i) {
    lidar.write(1'000'000'000 + i * 1'327'000, kLidar, kHost, pattern(1206, static_cast<std::uint8_t>(i)));
  }
  for (int i = 0; i < 10; ++i) imu.write(1'000'000'500 + i * 2'500'000, pattern(17, static_cast<std::uint8_t>(i)));
  cam.write(1'010'000'000, image(10));
  cam.write(1'060'000'000, image(60));
}

TEST(RecordingReader, MergesAllStreamsInArrivalOrderWithMonotonicTimes) {
  TempDir dir;
  write_recording(dir.path(), 40);
  RecordingReader reader(dir.path());
  EXPECT_EQ(reader.manifest().source, "test");
  std::vector<Event> events;
  while (auto e = reader.next()) events.push_back(std::move(*e));
  ASSERT_EQ(events.size(), 40u + 10u + 2u);
  for (std::size_t i = 1; i < events.size(); ++i) EXPECT_LE(events[i - 1].arrival_ns, events[i].arrival_ns);
  int lidar = 0, imu = 0, cam = 0;
  for (const Event& e : events) {
    if (e.kind == Event::LidarUdp) {
      EXPECT_EQ(e.arrival_ns, 1'000'000'000 + lidar * 1'327'000);
      EXPECT_EQ(e.src, kLidar);
      EXPECT_EQ(e.dst, kHost);
      EXPECT_EQ(e.dst_port, 2368);
      EXPECT_EQ(e.bytes, pattern(1206, static_cast<std::uint8_t>(lidar)));
      ++lidar;
    } else if (e.kind == Event::ImuSerial) {
      EXPECT_EQ(e.arrival_ns, 1'000'000'500 + imu * 2'500'000);
      EXPECT_EQ(e.bytes, pattern(17, static_cast<std::uint8_t>(imu)));
      ++imu;
    } else {
      EXPECT_EQ(e.arrival_ns, cam == 0 ? 1'010'000'000 : 1'060'000'000);
      EXPECT_EQ(e.frame.stamp.host_ns, e.arrival_ns);
      EXPECT_EQ(e.frame.image.at(3, 4), cam == 0 ? 10 : 60);
      ++cam;
    }
  }
  EXPECT_EQ(reader.stats().lidar_records, 40u);
  EXPECT_EQ(reader.stats().imu_records, 10u);
  EXPECT_EQ(reader.stats().camera_frames, 2u);
  EXPECT_EQ(reader.stats().truncated_files + reader.stats().malformed_records + reader.stats().unreadable_files, 0u);
}

TEST(RecordingReader, TruncatedPcapGivesWhatIsReadableAndCountsIt) {
  TempDir dir;
  write_recording(dir.path(), 10);
  const auto pcap = dir.path() / "lidar.pcap";
  std::filesystem::resize_file(pcap, std::filesystem::file_size(pcap) - 100);  // cut the last record
  RecordingReader reader(dir.path());
  int lidar = 0;
  while (auto e = reader.next()) lidar += e->kind == Event::LidarUdp ? 1 : 0;
  EXPECT_EQ(lidar, 9);
  EXPECT_EQ(reader.stats().truncated_files, 1u);
  ASSERT_EQ(reader.stats().errors.size(), 1u);
  EXPECT_NE(reader.stats().errors[0].find("lidar.pcap"), std::string::npos);
  EXPECT_EQ(reader.stats().imu_records, 10u);  // other streams unaffected
}

TEST(RecordingReader, CorruptRecordsAreCountedAndSkipped) {
  TempDir dir;
  write_recording(dir.path(), 3);
  const auto pcap = dir.path() / "lidar.pcap";
  std::fstream f(pcap, std::ios::in | std::ios::out | std::ios::binary);
  // Second record: 24-byte file header + first record (16 + 1248) + its 16-byte header, then
  // the IPv4 TTL byte (frame offset 22): the header checksum no longer verifies.
  const std::streamoff second_frame = 24 + 16 + 1248 + 16;
  f.seekp(second_frame + 22);
  f.put(static_cast<char>(1));
  f.close();
  RecordingReader reader(dir.path());
  std::vector<std::uint8_t> firsts;
  while (auto e = reader.next()) {
    if (e->kind == Event::LidarUdp) firsts.push_back(e->bytes[0]);
  }
  EXPECT_EQ(firsts, (std::vector<std::uint8_t>{pattern(1, 0)[0], pattern(1, 2)[0]}));
  EXPECT_EQ(reader.stats().malformed_records, 1u);
}

TEST(RecordingReader, MissingAndGarbageStreamFilesAreCounted) {
  TempDir dir;
  write_recording(dir.path(), 3);
  std::filesystem::remove(dir.path() / "imu.pcap");
  std::ofstream(dir.path() / "lidar.pcap", std::ios::binary | std::ios::trunc) << "not a pcap at all, sorry";
  RecordingReader reader(dir.path());
  int events = 0;
  while (reader.next()) ++events;
  EXPECT_EQ(events, 2);  // the camera frames still replay
  EXPECT_EQ(reader.stats().unreadable_files, 2u);
  EXPECT_EQ(reader.stats().errors.size(), 2u);
}

TEST(RecordingReader, WrongLinkTypeIsRefused) {
  TempDir dir;
  Manifest m = full_manifest();
  m.cameras.clear();
  write_manifest(dir.path(), m);
  UdpPcapWriter(dir.path() / "imu.pcap").write(5, kLidar, kHost, pattern(4, 0));  // Ethernet, not USER0
  SerialCaptureWriter(dir.path() / "lidar.pcap").write(5, pattern(4, 0));
  RecordingReader reader(dir.path());
  EXPECT_FALSE(reader.next());
  EXPECT_EQ(reader.stats().unreadable_files, 2u);
}

TEST(RecordingReader, NoManifestIsAClearError) {
  TempDir dir;
  EXPECT_THROW(RecordingReader reader(dir.path()), ManifestError);
}

std::vector<std::uint8_t> frame_for(std::span<const std::uint8_t> payload) {
  std::vector<std::uint8_t> frame(kUdpFrameOverhead + payload.size());
  build_udp_frame(kLidar, kHost, 1, payload, frame);
  return frame;
}

TEST(ParseUdpFrame, AcceptsValidFramesAndTagsAndRejectsBrokenOnes) {
  const auto payload = pattern(100, 1);
  auto frame = frame_for(payload);
  UdpDatagram d;
  ASSERT_EQ(parse_udp_frame(kLinkTypeEthernet, frame, d), FrameVerdict::Udp);
  EXPECT_EQ(d.src, kLidar);
  EXPECT_EQ(std::vector<std::uint8_t>(d.payload.begin(), d.payload.end()), payload);
  // Ethernet padding after the datagram is tolerated.
  auto padded = frame;
  padded.resize(frame.size() + 6, 0);
  EXPECT_EQ(parse_udp_frame(kLinkTypeEthernet, padded, d), FrameVerdict::Udp);
  EXPECT_EQ(d.payload.size(), 100u);
  // 802.1Q tagged.
  auto tagged = frame;
  tagged.insert(tagged.begin() + 12, {0x81, 0x00, 0x00, 0x05});
  EXPECT_EQ(parse_udp_frame(kLinkTypeEthernet, tagged, d), FrameVerdict::Udp);
  // Raw IPv4 link type.
  EXPECT_EQ(parse_udp_frame(101, std::span<const std::uint8_t>(frame).subspan(14), d), FrameVerdict::Udp);
  // ARP is another protocol, not an error.
  auto arp = frame;
  arp[12] = 0x08;
  arp[13] = 0x06;
  EXPECT_EQ(parse_udp_frame(kLinkTypeEthernet, arp, d), FrameVerdict::OtherProtocol);
  // Every shortened frame is malformed, never read out of bounds.
  for (std::size_t n = 0; n < frame.size(); ++n) {
    EXPECT_EQ(parse_udp_frame(kLinkTypeEthernet, std::span<const std::uint8_t>(frame.data(), n), d),
              FrameVerdict::Malformed) << n;
  }
  // A UDP length beyond the IP datagram.
  auto long_udp = frame;
  long_udp[38] = 0x7F;
  EXPECT_EQ(parse_udp_frame(kLinkTypeEthernet, long_udp, d), FrameVerdict::Malformed);
  // A fragment (MF set; checksum recomputed so that only the flag differs).
  auto fragment = frame;
  fragment[20] |= 0x20;
  fragment[24] = fragment[25] = 0;
  const auto sum = internet_checksum(std::span<const std::uint8_t>(fragment).subspan(14, 20));
  fragment[24] = static_cast<std::uint8_t>(sum >> 8);
  fragment[25] = static_cast<std::uint8_t>(sum & 0xFF);
  EXPECT_EQ(parse_udp_frame(kLinkTypeEthernet, fragment, d), FrameVerdict::Malformed);
}

// The shared real captures, replayed through a manifest that links to them.
TEST(RecordingReader, ReplaysRealVlp16Captures) {
  const std::filesystem::path data = std::filesystem::path(LICD_SHARED_DATA_DIR) / "vlp16";
  if (!std::filesystem::exists(data / "single.pcap") || !std::filesystem::exists(data / "position.pcap")) {
    GTEST_SKIP() << "shared captures not found in " << data;
  }
  for (const char* name : {"single.pcap", "position.pcap"}) {
    TempDir dir;
    Manifest m;
    m.lidar = LidarStream{};
    // Names must stay inside the recording (an absolute one is refused): a link to the capture.
    std::filesystem::create_symlink(data / name, dir.path() / name);
    m.lidar->file = name;
    write_manifest(dir.path(), m);
    RecordingReader reader(dir.path());
    auto e = reader.next();
    ASSERT_TRUE(e) << name;
    EXPECT_FALSE(reader.next());
    EXPECT_EQ(e->kind, Event::LidarUdp);
    EXPECT_EQ(e->src, (Endpoint{{192, 168, 1, 200}, e->dst_port}));
    EXPECT_EQ(e->dst.ip, (std::array<std::uint8_t, 4>{255, 255, 255, 255}));
    // 21:41:05.70 UTC, in microsecond pcap: replayed to the nanosecond of a microsecond.
    EXPECT_EQ(e->arrival_ns % 1000, 0);
    EXPECT_EQ((e->arrival_ns / 1'000'000'000) % 86400, 21 * 3600 + 41 * 60 + 5);
    if (std::string(name) == "single.pcap") {
      EXPECT_EQ(e->dst_port, 2368);
      ASSERT_EQ(e->bytes.size(), 1206u);
      EXPECT_EQ(e->bytes[0], 0xFF);
      EXPECT_EQ(e->bytes[1], 0xEE);
      EXPECT_EQ(reader.stats().ip_length_mismatch, 0u);
    } else {
      // This firmware's position packet claims the data packets' IPv4 total length.
      EXPECT_EQ(e->dst_port, 8308);
      EXPECT_EQ(e->bytes.size(), 512u);
      EXPECT_EQ(reader.stats().ip_length_mismatch, 1u);
    }
    EXPECT_EQ(reader.stats().malformed_records + reader.stats().truncated_files, 0u);
  }
}

}  // namespace
}  // namespace licd::recording
