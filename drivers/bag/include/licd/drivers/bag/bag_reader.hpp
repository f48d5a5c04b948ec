#pragma once
// What every bag container reader (ROS 1 bag, MCAP, rosbag2 sqlite3) hands on: its topics and
// their messages as serialized bytes, in the order the bag stores them (receive time).
// Damage is counted and described (file and byte offset), and reading goes on past it.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "licd/drivers/bag/ros_cursor.hpp"

namespace licd::bag {

struct BagTopic {
  std::string name;
  std::string type;                 // as the bag names it: "sensor_msgs/Imu", "sensor_msgs/msg/Imu"
  std::string encoding_name;        // "ros1", "cdr", or what the bag says
  std::optional<Encoding> encoding; // empty: an encoding licd cannot decode
};

struct BagMessage {
  std::size_t topic = 0;               // index into topics()
  std::int64_t log_time_ns = 0;        // when the recorder received it
  std::span<const std::uint8_t> data;  // serialized message; valid until the next next()
  std::uint64_t offset = 0;            // where it is stored: file byte offset (db3: row id)
  std::string_view file;               // the file it came from
};

struct BagReadStats {
  std::uint64_t messages = 0;         // delivered
  std::uint64_t chunks = 0;           // chunks decompressed
  std::uint64_t damaged_records = 0;  // records, chunks or rows skipped as malformed
  std::uint64_t truncated_files = 0;  // files ending inside a record
  std::uint64_t resyncs = 0;          // times the reader searched forward for the next record
  std::uint64_t out_of_order = 0;     // messages whose log time went back (delivered as stored)
  std::vector<std::string> errors;    // one line per problem (first 100; the rest only counted)
  std::uint64_t errors_total = 0;
  void error(std::string line);
};

class BagReader {
 public:
  virtual ~BagReader() = default;
  virtual const std::vector<BagTopic>& topics() const = 0;
  // The next message, or false at the end of the bag.
  virtual bool next(BagMessage& message) = 0;
  virtual const BagReadStats& stats() const = 0;
};

// True if the path is a ROS 1 bag, an MCAP file or a rosbag2 folder (by content, not name).
bool looks_like_bag(const std::filesystem::path& path);
// "rosbag1", "mcap", "rosbag2" (a folder or a .db3), or "" for none of them.
std::string bag_format(const std::filesystem::path& path);
// Opens any of them; throws std::runtime_error naming the path when it is none of them or
// cannot be opened at all.
std::unique_ptr<BagReader> open_bag(const std::filesystem::path& path);

}  // namespace licd::bag
