#include "licd/drivers/bag/rosbag2.hpp"

#include <cstring>
#include <stdexcept>

#include <sqlite3.h>
#include <yaml-cpp/yaml.h>

#include "licd/drivers/bag/mcap.hpp"

namespace licd::bag {
namespace {

std::string column_text(sqlite3_stmt* statement, int column) {
  const auto* text = sqlite3_column_text(statement, column);
  return text == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(text));
}

std::unique_ptr<BagReader> open_storage_file(const std::filesystem::path& file) {
  if (file.extension() == ".mcap") return McapReader::open(file);
  return std::make_unique<Db3Reader>(file);
}

}  // namespace

bool is_sqlite3(std::span<const std::uint8_t> head) {
  static constexpr char kMagic[] = "SQLite format 3";  // 16 bytes with its NUL
  return head.size() >= sizeof kMagic && std::memcmp(head.data(), kMagic, sizeof kMagic) == 0;
}

Db3Reader::Db3Reader(const std::filesystem::path& path) : name_(path.string()) {
  if (sqlite3_open_v2(name_.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    const std::string why = db_ != nullptr ? sqlite3_errmsg(db_) : "cannot open";
    sqlite3_close(db_);
    throw std::runtime_error(name_ + ": " + why);
  }
  sqlite3_stmt* topics = nullptr;
  if (sqlite3_prepare_v2(db_, "SELECT id, name, type, serialization_format FROM topics", -1, &topics, nullptr) !=
          SQLITE_OK ||
      sqlite3_prepare_v2(db_, "SELECT topic_id, timestamp, data, id FROM messages ORDER BY timestamp, id", -1,
                         &messages_, nullptr) != SQLITE_OK) {
    const std::string why = sqlite3_errmsg(db_);
    sqlite3_finalize(topics);
    sqlite3_close(db_);
    throw std::runtime_error(name_ + ": not a rosbag2 sqlite3 database (" + why + ")");
  }
  while (sqlite3_step(topics) == SQLITE_ROW) {
    BagTopic topic;
    topic.name = column_text(topics, 1);
    topic.type = column_text(topics, 2);
    topic.encoding_name = column_text(topics, 3);
    if (topic.encoding_name == "cdr") topic.encoding = Encoding::Cdr;
    topic_index_[sqlite3_column_int64(topics, 0)] = topics_.size();
    topics_.push_back(std::move(topic));
  }
  sqlite3_finalize(topics);
}

Db3Reader::~Db3Reader() {
  sqlite3_finalize(messages_);
  sqlite3_close(db_);
}

bool Db3Reader::next(BagMessage& message) {
  while (!done_) {
    const int rc = sqlite3_step(messages_);
    if (rc == SQLITE_DONE) break;  // stepping again would restart the query from the top
    if (rc != SQLITE_ROW) {
      done_ = true;
      ++stats_.damaged_records;
      stats_.error(name_ + ": sqlite3 stopped reading messages: " + sqlite3_errmsg(db_));
      return false;
    }
    const std::int64_t row = sqlite3_column_int64(messages_, 3);
    const auto topic = topic_index_.find(sqlite3_column_int64(messages_, 0));
    if (topic == topic_index_.end()) {
      ++stats_.damaged_records;
      stats_.error(name_ + " at row " + std::to_string(row) + ": message on unknown topic id");
      continue;
    }
    const auto* blob = static_cast<const std::uint8_t*>(sqlite3_column_blob(messages_, 2));
    const int size = sqlite3_column_bytes(messages_, 2);
    message.topic = topic->second;
    message.log_time_ns = sqlite3_column_int64(messages_, 1);
    message.data = std::span<const std::uint8_t>(blob, blob == nullptr ? 0 : static_cast<std::size_t>(size));
    message.offset = static_cast<std::uint64_t>(row);
    message.file = name_;
    if (message.log_time_ns < last_time_ns_) ++stats_.out_of_order;
    last_time_ns_ = message.log_time_ns;
    ++stats_.messages;
    return true;
  }
  done_ = true;
  return false;
}

Rosbag2Reader::Rosbag2Reader(const std::filesystem::path& folder) {
  const auto metadata_path = folder / "metadata.yaml";
  std::vector<std::filesystem::path> files;
  try {
    const YAML::Node info = YAML::LoadFile(metadata_path.string())["rosbag2_bagfile_information"];
    if (!info) throw std::runtime_error("no rosbag2_bagfile_information");
    for (const auto& file : info["relative_file_paths"]) files.push_back(folder / file.as<std::string>());
  } catch (const std::exception& e) {
    throw std::runtime_error(metadata_path.string() + ": " + e.what());
  }
  if (files.empty()) throw std::runtime_error(metadata_path.string() + ": no relative_file_paths");
  for (const auto& file : files) {
    try {
      files_.push_back(open_storage_file(file));
    } catch (const std::exception& e) {
      ++own_.damaged_records;
      own_.error(e.what());
      continue;
    }
    topic_maps_.emplace_back();
    map_new_topics(files_.size() - 1);
  }
  if (files_.empty()) throw std::runtime_error(folder.string() + ": none of the bag files can be opened");
}

Rosbag2Reader::~Rosbag2Reader() = default;

// Merges the file's topics not yet mapped (a file can discover topics while being read).
void Rosbag2Reader::map_new_topics(std::size_t file) {
  auto& map = topic_maps_[file];
  const auto& file_topics = files_[file]->topics();
  while (map.size() < file_topics.size()) {
    const auto& topic = file_topics[map.size()];
    std::size_t index = topics_.size();
    for (std::size_t i = 0; i < topics_.size(); ++i) {
      if (topics_[i].name == topic.name) index = i;
    }
    if (index == topics_.size()) topics_.push_back(topic);
    map.push_back(index);
  }
}

bool Rosbag2Reader::next(BagMessage& message) {
  while (current_ < files_.size()) {
    if (!files_[current_]->next(message)) {
      ++current_;
      continue;
    }
    map_new_topics(current_);
    message.topic = topic_maps_[current_][message.topic];
    return true;
  }
  return false;
}

const BagReadStats& Rosbag2Reader::stats() const {
  stats_ = own_;
  for (const auto& file : files_) {
    const auto& s = file->stats();
    stats_.messages += s.messages;
    stats_.chunks += s.chunks;
    stats_.damaged_records += s.damaged_records;
    stats_.truncated_files += s.truncated_files;
    stats_.resyncs += s.resyncs;
    stats_.out_of_order += s.out_of_order;
    stats_.errors_total += s.errors_total;
    for (const auto& e : s.errors) {
      if (stats_.errors.size() < 100) stats_.errors.push_back(e);
    }
  }
  return stats_;
}

}  // namespace licd::bag
