#pragma once
// ROS 2 bags: a rosbag2 folder (metadata.yaml naming its storage, sqlite3 or mcap, and its
// files in order) or a lone .db3 / .mcap file. The sqlite3 storage is read with libsqlite3
// (tables topics and messages, in timestamp order); mcap files with McapReader.
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "licd/drivers/bag/bag_reader.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace licd::bag {

bool is_sqlite3(std::span<const std::uint8_t> head);  // "SQLite format 3\0"

class Db3Reader final : public BagReader {
 public:
  // Throws std::runtime_error if the file is not a readable rosbag2 sqlite3 database.
  explicit Db3Reader(const std::filesystem::path& path);
  ~Db3Reader() override;
  Db3Reader(const Db3Reader&) = delete;
  Db3Reader& operator=(const Db3Reader&) = delete;

  const std::vector<BagTopic>& topics() const override { return topics_; }
  bool next(BagMessage& message) override;
  const BagReadStats& stats() const override { return stats_; }

 private:
  std::string name_;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* messages_ = nullptr;
  std::map<std::int64_t, std::size_t> topic_index_;  // topics.id -> index
  std::vector<BagTopic> topics_;
  std::int64_t last_time_ns_ = INT64_MIN;
  bool done_ = false;
  BagReadStats stats_;
};

// A sequence of bag files (a split rosbag2) read one after the other, their topics merged
// by name.
class Rosbag2Reader final : public BagReader {
 public:
  // Throws std::runtime_error when metadata.yaml is unusable or no file can be opened;
  // a single unreadable file among several is counted and skipped.
  explicit Rosbag2Reader(const std::filesystem::path& folder);
  ~Rosbag2Reader() override;

  const std::vector<BagTopic>& topics() const override { return topics_; }
  bool next(BagMessage& message) override;
  const BagReadStats& stats() const override;

 private:
  void map_new_topics(std::size_t file);

  std::vector<std::unique_ptr<BagReader>> files_;
  std::vector<std::vector<std::size_t>> topic_maps_;  // per file: its topic -> ours
  std::vector<BagTopic> topics_;
  std::size_t current_ = 0;
  BagReadStats own_;
  mutable BagReadStats stats_;
};

}  // namespace licd::bag
