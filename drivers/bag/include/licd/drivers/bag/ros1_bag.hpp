#pragma once
// ROS 1 bag, format 2.0 (wiki.ros.org/Bags/Format/2.0): bag header, connection records,
// chunks (none / bz2 / lz4 frame) of connection and message-data records, index data and
// chunk info records. Read front to back (the index only lists the topics upfront, so a bag
// cut short by a killed recorder, which has no index, still replays): messages come in chunk
// order, each chunk's in time order. A damaged record is skipped and counted; a record
// whose length is impossible makes the reader search for the next record header.
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "licd/drivers/bag/bag_reader.hpp"

namespace licd::bag {

class MappedFile;

bool is_ros1_bag(std::span<const std::uint8_t> head);  // "#ROSBAG V2.0\n"

class Ros1BagReader final : public BagReader {
 public:
  // Throws std::runtime_error if the file cannot be read or is not a ROS 1 bag 2.0.
  static std::unique_ptr<Ros1BagReader> open(const std::filesystem::path& path);
  // Reads bytes that outlive the reader (tests, fuzzing). name appears in error messages.
  Ros1BagReader(std::span<const std::uint8_t> bytes, std::string name);
  ~Ros1BagReader() override;

  const std::vector<BagTopic>& topics() const override { return topics_; }
  bool next(BagMessage& message) override;
  const BagReadStats& stats() const override { return stats_; }

 private:
  struct Record;
  struct Pending {
    std::uint32_t conn;
    std::int64_t time_ns;
    std::span<const std::uint8_t> data;
    std::uint64_t offset;
  };

  bool parse_record(std::span<const std::uint8_t> buffer, std::size_t at, Record& record, std::string& why) const;
  bool resync(std::size_t from);
  void read_index(std::uint64_t index_pos);
  void prescan_connections();
  void add_connection(const Record& record, std::uint64_t offset);
  bool load_next_top_level();
  void load_chunk(const Record& record, std::size_t offset);
  void take_message(const Record& record, std::uint64_t offset, std::vector<Pending>& out);

  std::unique_ptr<MappedFile> map_;
  std::span<const std::uint8_t> bytes_;
  std::string name_;
  std::vector<BagTopic> topics_;
  std::map<std::uint32_t, std::size_t> conn_topic_;  // connection id -> topic index
  std::size_t pos_ = 0;                 // next top-level record
  std::vector<std::uint8_t> chunk_;     // the current decompressed chunk
  std::vector<Pending> pending_;        // its messages, in time order
  std::size_t pending_at_ = 0;
  std::int64_t last_time_ns_ = INT64_MIN;
  BagReadStats stats_;
};

}  // namespace licd::bag
