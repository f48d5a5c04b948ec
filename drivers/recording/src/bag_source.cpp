#include "licd/drivers/recording/bag_source.hpp"

#include <algorithm>
#include <stdexcept>

namespace licd::recording {
namespace {

constexpr std::size_t kMaxErrorLines = 100;
constexpr std::uint16_t kVelodyneDataPort = 2368;

using bag::MessageType;
using bag::SensorKind;

const char* expected_types(SensorKind kind) {
  switch (kind) {
    case SensorKind::Imu: return "sensor_msgs/Imu";
    case SensorKind::Camera: return "sensor_msgs/Image or sensor_msgs/CompressedImage";
    default: return "velodyne_msgs/VelodyneScan or sensor_msgs/PointCloud2";
  }
}

}  // namespace

TopicChoice parse_topic_choice(std::string_view spec) {
  TopicChoice choice;
  while (!spec.empty()) {
    const auto comma = spec.find(',');
    const std::string_view item = spec.substr(0, comma);
    spec = comma == std::string_view::npos ? std::string_view() : spec.substr(comma + 1);
    if (item.empty()) continue;
    const auto eq = item.find('=');
    const std::string_view kind = item.substr(0, eq);
    const std::string topic(eq == std::string_view::npos ? std::string_view() : item.substr(eq + 1));
    if (topic.empty()) throw std::invalid_argument("--topics: '" + std::string(item) + "' is not KIND=TOPIC");
    if (kind == "imu") choice.imu = topic;
    else if (kind == "camera") choice.camera = topic;
    else if (kind == "lidar") choice.lidar = topic;
    else throw std::invalid_argument("--topics: unknown kind '" + std::string(kind) + "' (imu, camera, lidar)");
  }
  return choice;
}

TopicChoice topic_choice(const std::map<std::string, std::string>& topics) {
  std::string spec;
  for (const auto& [kind, topic] : topics) spec += kind + "=" + topic + ",";
  return parse_topic_choice(spec);
}

BagSource::BagSource(const std::filesystem::path& path, const TopicChoice& choice)
    : path_(path.string()), reader_(bag::open_bag(path)) {
  select(SensorKind::Imu, choice.imu);
  select(SensorKind::Camera, choice.camera);
  select(SensorKind::Lidar, choice.lidar);
  contents_.format = bag::bag_format(path);
  contents_.path = path;
  contents_.imu = has(SensorKind::Imu);
  contents_.lidar = has(SensorKind::Lidar);
  contents_.lidar_data_port = kVelodyneDataPort;
  if (has(SensorKind::Camera)) {
    CameraStream stream;
    stream.name = topic(SensorKind::Camera);
    contents_.cameras.push_back(stream);
  }
  contents_.has_arrival_times = false;
}

BagSource::~BagSource() = default;

void BagSource::topic_error(std::string line) {
  ++stats_.topic_errors;
  if (own_errors_.size() < kMaxErrorLines) own_errors_.push_back(std::move(line));
}

// A named topic must exist with a type of the kind and a decodable encoding; unnamed, the
// only topic of the kind is taken.
void BagSource::select(SensorKind kind, const std::string& named) {
  if (named == "none") return;
  const auto& topics = reader_->topics();
  const std::string kind_name = bag::sensor_kind_name(kind);
  std::vector<std::size_t> candidates;
  for (std::size_t i = 0; i < topics.size(); ++i) {
    if (named.empty() ? bag::sensor_kind(bag::message_type(topics[i].type)) == kind : topics[i].name == named) {
      candidates.push_back(i);
    }
  }
  if (candidates.empty()) {
    if (!named.empty()) topic_error(path_ + ": no topic " + named + " (named for " + kind_name + ")");
    return;
  }
  if (candidates.size() > 1) {
    std::string names;
    for (const auto i : candidates) names += (names.empty() ? "" : ", ") + topics[i].name;
    topic_error(path_ + ": several " + kind_name + " topics (" + names + "); choose one with --topics " + kind_name +
                "=TOPIC");
    return;
  }
  const auto& topic = topics[candidates.front()];
  const MessageType type = bag::message_type(topic.type);
  if (bag::sensor_kind(type) != kind) {
    topic_error(path_ + ": topic " + topic.name + " is " + (topic.type.empty() ? "of no type" : topic.type) +
                ", not " + expected_types(kind) + " (named for " + kind_name + ")");
    return;
  }
  if (!topic.encoding) {
    topic_error(path_ + ": topic " + topic.name + " has the unknown message encoding '" + topic.encoding_name + "'");
    return;
  }
  auto& selected = selected_[static_cast<std::size_t>(kind)];
  selected.topic = topic.name;
  selected.type = type;
  selected.index = candidates.front();
}

const std::string& BagSource::topic(SensorKind kind) const { return selected_[static_cast<std::size_t>(kind)].topic; }
MessageType BagSource::type(SensorKind kind) const { return selected_[static_cast<std::size_t>(kind)].type; }

void BagSource::queue(Event&& event) {
  const std::int64_t stamp = event.arrival_ns;
  queued_.push(Queued{stamp, queued_order_++, std::move(event)});
}

bool BagSource::window_full() const {
  return !queued_.empty() && newest_log_ns_ - queued_.top().stamp_ns > kReorderWindowNs;
}

// Decodes one message into its events (stamps: the header stamp, see the header).
bool BagSource::convert(const bag::BagMessage& message, const Selected& selected) {
  const auto& topic = reader_->topics()[message.topic];
  bag::RosCursor in(*topic.encoding, message.data);
  Event event;
  switch (selected.type) {
    case MessageType::Imu:
      event.kind = Event::ImuDecoded;
      event.imu = bag::decode_imu(in);
      event.arrival_ns = event.imu.stamp.arrival_ns;
      ++stats_.imu_samples;
      break;
    case MessageType::Image:
    case MessageType::CompressedImage:
      event.kind = Event::CameraImage;
      event.frame = selected.type == MessageType::Image ? bag::decode_image(in) : bag::decode_compressed_image(in);
      event.frame.sequence = camera_sequence_++;
      event.arrival_ns = event.frame.stamp.arrival_ns;
      ++stats_.camera_frames;
      break;
    case MessageType::PointCloud2:
      event.kind = Event::LidarSweepDecoded;
      event.sweep = bag::decode_point_cloud2(in);
      event.arrival_ns = event.sweep.stamp.arrival_ns;
      ++stats_.lidar_sweeps;
      break;
    case MessageType::VelodyneScan:
      for (const auto& packet : bag::decode_velodyne_scan(in)) {
        Event udp;
        udp.kind = Event::LidarUdp;
        udp.arrival_ns = packet.stamp_ns;
        udp.dst_port = kVelodyneDataPort;
        udp.dst.port = kVelodyneDataPort;
        udp.bytes.assign(packet.data.begin(), packet.data.end());
        queue(std::move(udp));
        ++stats_.lidar_packets;
      }
      return true;
    default:
      return false;
  }
  queue(std::move(event));
  return true;
}

std::optional<Event> BagSource::next() {
  bag::BagMessage message;
  while (!window_full() && reader_->next(message)) {
    newest_log_ns_ = std::max(newest_log_ns_, message.log_time_ns);
    const Selected* selected = nullptr;
    for (const auto& s : selected_) {
      if (s.index == message.topic) selected = &s;
    }
    if (selected == nullptr) {
      ++stats_.other_messages;
      continue;
    }
    try {
      convert(message, *selected);
    } catch (const bag::DecodeError& e) {
      ++stats_.undecodable_messages;
      if (own_errors_.size() < kMaxErrorLines) {
        own_errors_.push_back(std::string(message.file) + " at offset " + std::to_string(message.offset) + ", topic " +
                              selected->topic + ": " + e.what());
      }
    }
  }
  if (queued_.empty()) return std::nullopt;
  // priority_queue::top() is const: the event is moved out just before the pop discards it.
  Event event = std::move(const_cast<Queued&>(queued_.top()).event);
  queued_.pop();
  if (event.arrival_ns < last_delivered_ns_) ++stats_.late_events;
  last_delivered_ns_ = std::max(last_delivered_ns_, event.arrival_ns);
  return event;
}

const ReaderStats& BagSource::stats() const {
  const auto& own = bag_stats();
  const auto& container = reader_->stats();
  reader_stats_.imu_records = own.imu_samples;
  reader_stats_.lidar_records = own.lidar_packets + own.lidar_sweeps;
  reader_stats_.camera_frames = own.camera_frames;
  reader_stats_.malformed_records = own.undecodable_messages + container.damaged_records;
  reader_stats_.truncated_files = container.truncated_files;
  reader_stats_.unreadable_files = own.topic_errors;
  reader_stats_.out_of_order = own.late_events;
  reader_stats_.errors = own.errors;
  return reader_stats_;
}

const BagSourceStats& BagSource::bag_stats() const {
  stats_.errors = reader_->stats().errors;
  for (const auto& line : own_errors_) {
    if (stats_.errors.size() < kMaxErrorLines) stats_.errors.push_back(line);
  }
  return stats_;
}

}  // namespace licd::recording
