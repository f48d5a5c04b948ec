#pragma once
// A ROS bag (ROS 1 .bag, MCAP, rosbag2 folder or .db3) as a replay source: one topic per
// sensor kind, its messages converted into recording events in the bag's order:
//   sensor_msgs/Imu              -> ImuDecoded
//   sensor_msgs/Image, CompressedImage -> CameraImage
//   velodyne_msgs/VelodyneScan   -> one LidarUdp event per 1206-byte packet (dst_port 2368,
//                                   arrival_ns = the packet's stamp), for the VLP-16 decoder
//   sensor_msgs/PointCloud2      -> LidarSweepDecoded
// Header stamps are the sensor times: a bag carries no host arrival times (its receive times
// are another node's clock and order), so every stamp of an event is its header stamp
// (sensor_ns = arrival_ns = host_ns; a VelodyneScan packet: its own stamp), and events come in
// stamp order: a reorder window (1 s of receive time) sorts what the bag stores in receive
// order. Undecodable messages are counted and described (file, topic, offset) and skipped.
#include <array>
#include <cstdint>
#include <queue>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "licd/drivers/bag/bag_reader.hpp"
#include "licd/drivers/bag/ros_messages.hpp"
#include "licd/drivers/recording/replay_source.hpp"

namespace licd::recording {

// --topics imu=/imu/data,camera=/cam0/image_raw,lidar=/velodyne_packets (any subset; a kind
// not named takes the bag's only topic of that kind, "none" takes no topic).
struct TopicChoice {
  std::string imu, camera, lidar;
};
// Throws std::invalid_argument naming the bad item.
TopicChoice parse_topic_choice(std::string_view spec);
// From ReplaySourceOptions::topics (kind -> topic); throws std::invalid_argument on an unknown kind.
TopicChoice topic_choice(const std::map<std::string, std::string>& topics);

struct BagSourceStats {
  std::uint64_t imu_samples = 0;
  std::uint64_t camera_frames = 0;
  std::uint64_t lidar_packets = 0;       // VelodyneScan packets
  std::uint64_t lidar_sweeps = 0;        // PointCloud2 sweeps
  std::uint64_t undecodable_messages = 0;
  std::uint64_t topic_errors = 0;        // named topic absent, of the wrong type or encoding,
                                         // or several candidates and none named
  std::uint64_t other_messages = 0;      // on topics not chosen
  std::uint64_t late_events = 0;         // stamp older than an event already delivered (beyond
                                         // the reorder window): delivered, out of order
  std::vector<std::string> errors;       // first 100 lines, the container's included
};

// One ReplaySource format (open_replay_source detects bags by content).
class BagSource final : public ReplaySource {
 public:
  // Throws std::runtime_error when the path is no bag at all; topic problems are counted and
  // leave that sensor kind without a topic.
  BagSource(const std::filesystem::path& path, const TopicChoice& choice);
  ~BagSource() override;

  std::optional<Event> next() override;
  // ReplaySource view: delivered counts, malformed = undecodable messages and damaged
  // records, out_of_order = late events, every error line.
  const ReaderStats& stats() const override;
  // format "rosbag1", "mcap" or "rosbag2"; the chosen topics as sensors (a camera stream
  // named by its topic); no calibration; has_arrival_times false.
  const SourceContents& contents() const override { return contents_; }

  // The topic chosen for a kind ("" if none) and its message type.
  const std::string& topic(bag::SensorKind kind) const;
  bag::MessageType type(bag::SensorKind kind) const;
  bool has(bag::SensorKind kind) const { return !topic(kind).empty(); }
  const std::vector<bag::BagTopic>& topics() const { return reader_->topics(); }
  const BagSourceStats& bag_stats() const;
  const bag::BagReadStats& container_stats() const { return reader_->stats(); }
  // How long (receive time) a message may arrive after one with a later stamp and still be
  // delivered in stamp order.
  static constexpr std::int64_t kReorderWindowNs = 1'000'000'000;

 private:
  struct Selected {
    std::string topic;
    bag::MessageType type = bag::MessageType::Unknown;
    std::size_t index = SIZE_MAX;
  };
  void select(bag::SensorKind kind, const std::string& named);
  void topic_error(std::string line);
  bool convert(const bag::BagMessage& message, const Selected& selected);

  struct Queued {
    std::int64_t stamp_ns;
    std::uint64_t order;  // ties: bag order
    Event event;
    bool operator<(const Queued& o) const { return stamp_ns != o.stamp_ns ? stamp_ns > o.stamp_ns : order > o.order; }
  };
  void queue(Event&& event);
  bool window_full() const;

  std::string path_;
  std::unique_ptr<bag::BagReader> reader_;
  std::array<Selected, 4> selected_;  // by SensorKind
  std::priority_queue<Queued> queued_;  // earliest stamp on top
  std::uint64_t queued_order_ = 0;
  std::int64_t newest_log_ns_ = INT64_MIN;
  std::int64_t last_delivered_ns_ = INT64_MIN;
  std::uint32_t camera_sequence_ = 0;
  mutable BagSourceStats stats_;
  mutable ReaderStats reader_stats_;
  SourceContents contents_;
  std::vector<std::string> own_errors_;
};

}  // namespace licd::recording
