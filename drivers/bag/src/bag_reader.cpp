#include "licd/drivers/bag/bag_reader.hpp"

#include <array>
#include <fstream>
#include <stdexcept>

#include "licd/drivers/bag/mcap.hpp"
#include "licd/drivers/bag/ros1_bag.hpp"
#include "licd/drivers/bag/rosbag2.hpp"

namespace licd::bag {
namespace {

constexpr std::size_t kMaxErrorLines = 100;

std::vector<std::uint8_t> file_head(const std::filesystem::path& path) {
  std::vector<std::uint8_t> head(16);
  std::ifstream in(path, std::ios::binary);
  in.read(reinterpret_cast<char*>(head.data()), static_cast<std::streamsize>(head.size()));
  head.resize(in ? head.size() : static_cast<std::size_t>(std::max<std::streamsize>(in.gcount(), 0)));
  return head;
}

}  // namespace

void BagReadStats::error(std::string line) {
  ++errors_total;
  if (errors.size() < kMaxErrorLines) errors.push_back(std::move(line));
}

std::string bag_format(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return std::filesystem::exists(path / "metadata.yaml", ec) ? "rosbag2" : "";
  if (!std::filesystem::is_regular_file(path, ec)) return "";
  const auto head = file_head(path);
  if (is_ros1_bag(head)) return "rosbag1";
  if (is_mcap(head)) return "mcap";
  if (is_sqlite3(head)) return "rosbag2";
  return "";
}

bool looks_like_bag(const std::filesystem::path& path) { return !bag_format(path).empty(); }

std::unique_ptr<BagReader> open_bag(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return std::make_unique<Rosbag2Reader>(path);
  const auto head = file_head(path);
  if (is_ros1_bag(head)) return Ros1BagReader::open(path);
  if (is_mcap(head)) return McapReader::open(path);
  if (is_sqlite3(head)) return std::make_unique<Db3Reader>(path);
  throw std::runtime_error(path.string() + ": neither a ROS 1 bag, an MCAP file, a rosbag2 .db3 nor a rosbag2 folder");
}

}  // namespace licd::bag
