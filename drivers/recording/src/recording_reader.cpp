#include "licd/drivers/recording/recording_reader.hpp"

#include <array>
#include <cstdio>
#include <limits>

#include <pcap/pcap.h>

#include "licd/drivers/camera/kalibr.hpp"
#include "licd/drivers/recording/pcap_writers.hpp"

namespace licd::recording {
namespace {

constexpr int kLinkTypeLinuxSll = 113;
constexpr int kLinkTypeRaw = 101;
constexpr int kLinkTypeIpv4 = 228;

std::uint16_t be16(std::span<const std::uint8_t> b, std::size_t at) {
  return static_cast<std::uint16_t>(b[at] << 8 | b[at + 1]);
}

// Offset of the IPv4 header in a frame of this link type; nullopt if the frame carries
// something else (set `malformed` when it is too short to tell).
std::optional<std::size_t> ipv4_offset(int link_type, std::span<const std::uint8_t> frame, bool& malformed) {
  malformed = false;
  std::size_t type_at = 0;
  if (link_type == kLinkTypeEthernet) {
    type_at = 12;
    if (frame.size() >= 14 && be16(frame, 12) == 0x8100) type_at = 16;  // 802.1Q tag
  } else if (link_type == kLinkTypeLinuxSll) {
    type_at = 14;
  } else if (link_type == kLinkTypeRaw || link_type == kLinkTypeIpv4) {
    if (frame.empty()) malformed = true;
    if (malformed || (frame[0] >> 4) != 4) return std::nullopt;
    return 0;
  } else {
    malformed = true;
    return std::nullopt;
  }
  if (frame.size() < type_at + 2) {
    malformed = true;
    return std::nullopt;
  }
  if (be16(frame, type_at) != 0x0800) return std::nullopt;
  return type_at + 2;
}

}  // namespace

FrameVerdict parse_udp_frame(int link_type, std::span<const std::uint8_t> frame, UdpDatagram& out) {
  bool malformed = false;
  const auto ip_at = ipv4_offset(link_type, frame, malformed);
  if (!ip_at) return malformed ? FrameVerdict::Malformed : FrameVerdict::OtherProtocol;
  const auto ip = frame.subspan(*ip_at);
  if (ip.size() < 20 || (ip[0] >> 4) != 4) return FrameVerdict::Malformed;
  const std::size_t header = static_cast<std::size_t>(ip[0] & 0x0F) * 4;
  std::size_t total = be16(ip, 2);
  // Ethernet pads short frames, so the frame may be longer than the IP datagram. A shorter
  // frame is tolerated when the UDP datagram still fits (checked below).
  if (header < 20 || total < header || header > ip.size()) return FrameVerdict::Malformed;
  out.ip_length_mismatch = total > ip.size();
  total = std::min(total, ip.size());
  if (internet_checksum(ip.first(header)) != 0) return FrameVerdict::Malformed;
  if ((be16(ip, 6) & 0x3FFF) != 0) return FrameVerdict::Malformed;  // fragment: not reassembled
  if (ip[9] != 17) return FrameVerdict::OtherProtocol;
  const auto udp = ip.subspan(header, total - header);
  if (udp.size() < 8) return FrameVerdict::Malformed;
  const std::size_t udp_length = be16(udp, 4);
  if (udp_length < 8 || udp_length > udp.size()) return FrameVerdict::Malformed;
  std::copy(ip.begin() + 12, ip.begin() + 16, out.src.ip.begin());
  std::copy(ip.begin() + 16, ip.begin() + 20, out.dst.ip.begin());
  out.src.port = be16(udp, 0);
  out.dst.port = be16(udp, 2);
  out.payload = udp.subspan(8, udp_length - 8);
  return FrameVerdict::Udp;
}

// ---- PcapStream: libpcap savefile reader with nanosecond times ----

class PcapStream {
 public:
  enum class Status { Record, End, Truncated };

  static std::unique_ptr<PcapStream> open(const std::filesystem::path& path, std::string& error) {
    std::array<char, PCAP_ERRBUF_SIZE> buffer{};
    pcap_t* handle = pcap_open_offline_with_tstamp_precision(path.c_str(), PCAP_TSTAMP_PRECISION_NANO, buffer.data());
    if (handle == nullptr) {
      error = path.string() + ": " + buffer.data();
      return nullptr;
    }
    std::error_code ec;
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    return std::unique_ptr<PcapStream>(new PcapStream(handle, ec ? 0 : size));
  }
  ~PcapStream() { pcap_close(handle_); }
  PcapStream(const PcapStream&) = delete;
  PcapStream& operator=(const PcapStream&) = delete;

  int link_type() const { return pcap_datalink(handle_); }

  Status next(std::int64_t& realtime_ns, std::span<const std::uint8_t>& bytes, std::string& error) {
    pcap_pkthdr* header = nullptr;
    const u_char* data = nullptr;
    const int result = pcap_next_ex(handle_, &header, &data);
    if (result == PCAP_ERROR_BREAK) return Status::End;
    if (result != 1) {
      error = std::string(pcap_geterr(handle_)) + where_damaged();
      return Status::Truncated;
    }
    ++records_;
    good_end_ = std::ftell(pcap_file(handle_));
    realtime_ns = static_cast<std::int64_t>(header->ts.tv_sec) * 1'000'000'000 + header->ts.tv_usec;
    bytes = std::span<const std::uint8_t>(data, header->caplen);
    return Status::Record;
  }

 private:
  PcapStream(pcap_t* handle, std::uintmax_t file_size)
      : handle_(handle), file_size_(file_size), good_end_(std::ftell(pcap_file(handle))) {}

  // "after record 812 (byte 1012344 of 1015000): 2656 bytes skipped"
  std::string where_damaged() const {
    std::string text = " after record " + std::to_string(records_) + " (byte " + std::to_string(good_end_);
    if (good_end_ >= 0 && file_size_ >= static_cast<std::uintmax_t>(good_end_)) {
      text += " of " + std::to_string(file_size_) + "): the remaining " +
              std::to_string(file_size_ - static_cast<std::uintmax_t>(good_end_)) + " bytes skipped";
    } else {
      text += ")";
    }
    return text;
  }

  pcap_t* handle_;
  std::uintmax_t file_size_ = 0;
  std::uint64_t records_ = 0;
  long good_end_ = 0;  // file offset after the last good record
};

// ---- RecordingReader ----

struct RecordingReader::Source {
  Event::Kind kind;
  std::string name;                      // file or directory, for error messages
  std::unique_ptr<PcapStream> pcap;      // LidarUdp / ImuSerial
  std::unique_ptr<camera::EurocReader> camera;  // CameraImage
  std::optional<Event> head;             // the next event of this stream
  std::int64_t last_arrival_ns = std::numeric_limits<std::int64_t>::min();
};

RecordingReader::RecordingReader(const std::filesystem::path& dir)
    : dir_(dir), manifest_(read_manifest(dir)) {
  if (manifest_.closed == false) {
    stats_.errors.push_back(std::string(kManifestFile) + ": the recording was not closed (recorder killed, or still "
                            "recording): its counters are those of the last rewrite; a file's last record may be cut");
  }
  if (!manifest_.error.empty()) stats_.errors.push_back("recording stopped early: " + manifest_.error);
  if (manifest_.lidar) open_pcap(manifest_.lidar->file, Event::LidarUdp);
  if (manifest_.imu) open_pcap(manifest_.imu->file, Event::ImuSerial);
  for (std::size_t i = 0; i < manifest_.cameras.size(); ++i) {
    auto source = std::make_unique<Source>();
    source->kind = Event::CameraImage;
    source->name = manifest_.cameras[i].name;
    try {
      source->camera = std::make_unique<camera::EurocReader>(dir_ / source->name, static_cast<int>(i));
      source->camera->set_expected_size({manifest_.cameras[i].width, manifest_.cameras[i].height});
    } catch (const std::exception& e) {
      ++stats_.unreadable_files;
      stats_.errors.push_back(e.what());
      continue;
    }
    sources_.push_back(std::move(source));
  }
  for (auto& source : sources_) refill(*source);
  describe_contents();
}

void RecordingReader::describe_contents() {
  contents_.format = "licd-recording";
  contents_.path = dir_;
  contents_.imu = manifest_.imu.has_value();
  if (manifest_.imu) contents_.imu_rate_hz = manifest_.imu->rate_hz;
  contents_.lidar = manifest_.lidar.has_value();
  if (manifest_.lidar) {
    contents_.lidar_data_port = manifest_.lidar->data_port;
    contents_.lidar_position_port = manifest_.lidar->position_port;
  }
  contents_.cameras = manifest_.cameras;
  contents_.has_arrival_times = true;
  contents_.manifest = manifest_;
  // Only the intrinsics: a recording's estimator settings (extrinsics, noise) are the
  // configuration's, as they were before the camchain was read here.
  auto& calibration = contents_.calibration;
  if (manifest_.cameras.empty()) {
    calibration.camera_error = "the recording has no camera";
    return;
  }
  const CameraStream& cam = manifest_.cameras.front();
  if (cam.calibration.empty()) {
    calibration.camera_error = "camera " + cam.name + " has no calibration file";
    return;
  }
  try {
    for (const auto& c : camera::load_kalibr_camchain(dir_ / cam.calibration)) {
      if (c.name == cam.name) calibration.camera = c.intrinsics;
    }
    if (!calibration.camera) calibration.camera_error = (dir_ / cam.calibration).string() + ": no camera '" + cam.name + "'";
  } catch (const std::exception& e) {
    calibration.camera_error = e.what();
  }
}

RecordingReader::~RecordingReader() = default;

void RecordingReader::open_pcap(const std::string& file, Event::Kind kind) {
  std::string error;
  auto pcap = PcapStream::open(dir_ / file, error);
  const int link = pcap ? pcap->link_type() : -1;
  const bool link_ok = kind == Event::ImuSerial ? link == kLinkTypeUser0
                                                : (link == kLinkTypeEthernet || link == kLinkTypeLinuxSll ||
                                                   link == kLinkTypeRaw || link == kLinkTypeIpv4);
  if (pcap && !link_ok) error = file + ": unexpected pcap link type " + std::to_string(link);
  if (!pcap || !link_ok) {
    ++stats_.unreadable_files;
    stats_.errors.push_back(error);
    return;
  }
  auto source = std::make_unique<Source>();
  source->kind = kind;
  source->name = file;
  source->pcap = std::move(pcap);
  sources_.push_back(std::move(source));
}

// Loads the source's next event into head; false at its end.
bool RecordingReader::refill(Source& source) {
  source.head.reset();
  if (source.camera) {
    auto frame = source.camera->next();
    if (!frame) return false;
    Event event;
    event.kind = Event::CameraImage;
    event.arrival_ns = frame->stamp.arrival_ns;
    event.frame = std::move(*frame);
    source.head = std::move(event);
  }
  while (source.pcap && !source.head) {
    std::int64_t realtime_ns = 0;
    std::span<const std::uint8_t> bytes;
    std::string error;
    const auto status = source.pcap->next(realtime_ns, bytes, error);
    if (status != PcapStream::Status::Record) {
      if (status == PcapStream::Status::Truncated) {
        ++stats_.truncated_files;
        stats_.errors.push_back(source.name + ": " + error);
      }
      source.pcap.reset();
      return false;
    }
    Event event;
    event.kind = source.kind;
    if (__builtin_sub_overflow(realtime_ns, manifest_.monotonic_to_realtime_ns, &event.arrival_ns)) {
      ++stats_.malformed_records;  // the manifest's offset cannot apply to this record
      continue;
    }
    if (source.kind == Event::ImuSerial) {
      event.bytes.assign(bytes.begin(), bytes.end());
    } else {
      UdpDatagram datagram;
      const FrameVerdict verdict = parse_udp_frame(source.pcap->link_type(), bytes, datagram);
      if (verdict != FrameVerdict::Udp) {
        ++(verdict == FrameVerdict::Malformed ? stats_.malformed_records : stats_.skipped_records);
        continue;
      }
      if (datagram.ip_length_mismatch) ++stats_.ip_length_mismatch;
      event.src = datagram.src;
      event.dst = datagram.dst;
      event.dst_port = datagram.dst.port;
      event.bytes.assign(datagram.payload.begin(), datagram.payload.end());
    }
    source.head = std::move(event);
  }
  if (source.head) {
    if (source.head->arrival_ns < source.last_arrival_ns) ++stats_.out_of_order;
    source.last_arrival_ns = source.head->arrival_ns;
  }
  return source.head.has_value();
}

std::optional<Event> RecordingReader::next() {
  Source* earliest = nullptr;
  for (auto& source : sources_) {
    if (source->head && (earliest == nullptr || source->head->arrival_ns < earliest->head->arrival_ns)) {
      earliest = source.get();
    }
  }
  if (earliest == nullptr) return std::nullopt;
  Event event = std::move(*earliest->head);
  switch (event.kind) {
    case Event::LidarUdp: ++stats_.lidar_records; break;
    case Event::ImuSerial: ++stats_.imu_records; break;
    case Event::CameraImage: ++stats_.camera_frames; break;
    case Event::ImuDecoded: ++stats_.imu_records; break;
    case Event::LidarSweepDecoded: ++stats_.lidar_records; break;
  }
  refill(*earliest);
  return event;
}

std::vector<std::string> damage_summary(const ReaderStats& s) {
  std::vector<std::string> lines = s.errors;
  auto count = [&lines](std::uint64_t n, const std::string& what) {
    if (n > 0) lines.push_back(std::to_string(n) + " " + what);
  };
  count(s.malformed_records, "malformed records skipped (bad lengths, IPv4 checksum, fragments, time)");
  count(s.skipped_records, "records of other protocols skipped");
  count(s.out_of_order, "records out of time order");
  count(s.camera.bad_rows, "camera index rows skipped (unparsable)");
  count(s.camera.missing_images, "camera images missing");
  count(s.camera.corrupt_images, "camera images corrupt (not decodable)");
  return lines;
}

const ReaderStats& RecordingReader::stats() const {
  stats_.camera = {};
  for (const auto& source : sources_) {
    if (!source->camera) continue;
    const auto& c = source->camera->stats();
    stats_.camera.rows += c.rows;
    stats_.camera.frames += c.frames;
    stats_.camera.bad_rows += c.bad_rows;
    stats_.camera.out_of_order += c.out_of_order;
    stats_.camera.missing_images += c.missing_images;
    stats_.camera.corrupt_images += c.corrupt_images;
    stats_.camera.zero_byte_images += c.zero_byte_images;
    stats_.camera.truncated_images += c.truncated_images;
    stats_.camera.wrong_size_images += c.wrong_size_images;
    if (!c.last_damage.empty()) stats_.camera.last_damage = source->name + "/" + c.last_damage;
  }
  return stats_;
}

}  // namespace licd::recording
