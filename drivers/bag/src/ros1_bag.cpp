#include "licd/drivers/bag/ros1_bag.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string_view>

#include "decompress.hpp"
#include "mapped_file.hpp"

namespace licd::bag {
namespace {

constexpr std::string_view kMagic = "#ROSBAG V2.0\n";
constexpr std::uint8_t kOpMessageData = 0x02;
constexpr std::uint8_t kOpBagHeader = 0x03;
constexpr std::uint8_t kOpIndexData = 0x04;
constexpr std::uint8_t kOpChunk = 0x05;
constexpr std::uint8_t kOpChunkInfo = 0x06;
constexpr std::uint8_t kOpConnection = 0x07;

std::string at_offset(const std::string& name, std::uint64_t offset) {
  return name + " at offset " + std::to_string(offset) + ": ";
}

using Fields = std::map<std::string, std::span<const std::uint8_t>, std::less<>>;

// A header block: a sequence of (uint32 length, "name=value"). False if malformed.
bool parse_fields(std::span<const std::uint8_t> header, Fields& fields) {
  std::size_t at = 0;
  while (at < header.size()) {
    if (header.size() - at < 4) return false;
    const std::size_t length = le(header, at, 4);
    at += 4;
    if (length > header.size() - at) return false;
    const auto field = header.subspan(at, length);
    const auto eq = std::find(field.begin(), field.end(), std::uint8_t{'='});
    if (eq == field.end()) return false;
    const std::size_t name_length = static_cast<std::size_t>(eq - field.begin());
    fields.emplace(std::string(reinterpret_cast<const char*>(field.data()), name_length), field.subspan(name_length + 1));
    at += length;
  }
  return true;
}

bool field_int(const Fields& fields, std::string_view name, std::size_t size, std::uint64_t& out) {
  const auto it = fields.find(name);
  if (it == fields.end() || it->second.size() != size) return false;
  out = le(it->second, 0, size);
  return true;
}

std::string field_string(const Fields& fields, std::string_view name) {
  const auto it = fields.find(name);
  if (it == fields.end()) return {};
  return std::string(reinterpret_cast<const char*>(it->second.data()), it->second.size());
}

}  // namespace

struct Ros1BagReader::Record {
  std::uint8_t op = 0;
  Fields fields;
  std::span<const std::uint8_t> data;
  std::size_t end = 0;  // offset just past the record in its buffer
};

bool is_ros1_bag(std::span<const std::uint8_t> head) {
  return head.size() >= kMagic.size() && std::memcmp(head.data(), kMagic.data(), kMagic.size()) == 0;
}

std::unique_ptr<Ros1BagReader> Ros1BagReader::open(const std::filesystem::path& path) {
  auto map = std::make_unique<MappedFile>(path);
  auto reader = std::make_unique<Ros1BagReader>(map->bytes(), path.string());
  reader->map_ = std::move(map);
  return reader;
}

Ros1BagReader::Ros1BagReader(std::span<const std::uint8_t> bytes, std::string name)
    : bytes_(bytes), name_(std::move(name)) {
  if (!is_ros1_bag(bytes_)) throw std::runtime_error(name_ + ": not a ROS bag of format 2.0");
  pos_ = kMagic.size();
  Record header;
  std::string why;
  std::uint64_t index_pos = 0;
  if (parse_record(bytes_, pos_, header, why) && header.op == kOpBagHeader) {
    field_int(header.fields, "index_pos", 8, index_pos);
    pos_ = header.end;
  } else {
    stats_.error(at_offset(name_, pos_) + "no bag header record" + (why.empty() ? "" : " (" + why + ")"));
    ++stats_.damaged_records;
  }
  if (index_pos > kMagic.size() && index_pos < bytes_.size()) read_index(index_pos);
  if (topics_.empty()) prescan_connections();  // unindexed (recorder killed) or damaged index
}

Ros1BagReader::~Ros1BagReader() = default;

bool Ros1BagReader::parse_record(std::span<const std::uint8_t> buffer, std::size_t at, Record& record,
                                 std::string& why) const {
  record = Record{};
  if (at > buffer.size() || buffer.size() - at < 4) {
    why = "ends inside a record header length";
    return false;
  }
  const std::size_t header_length = le(buffer, at, 4);
  if (header_length > buffer.size() - at - 4) {
    why = "header length " + std::to_string(header_length) + " beyond the end";
    return false;
  }
  if (!parse_fields(buffer.subspan(at + 4, header_length), record.fields)) {
    why = "malformed header fields";
    return false;
  }
  const std::size_t data_at = at + 4 + header_length;
  if (buffer.size() - data_at < 4) {
    why = "ends inside a data length";
    return false;
  }
  const std::size_t data_length = le(buffer, data_at, 4);
  if (data_length > buffer.size() - data_at - 4) {
    why = "data length " + std::to_string(data_length) + " beyond the end";
    return false;
  }
  std::uint64_t op = 0;
  if (!field_int(record.fields, "op", 1, op)) {
    why = "record without an op field";
    return false;
  }
  record.op = static_cast<std::uint8_t>(op);
  record.data = buffer.subspan(data_at + 4, data_length);
  record.end = data_at + 4 + data_length;
  return true;
}

// Searches forward from `from` for a parsable record (its "op=" field, then candidate starts
// before it). Sets pos_ and returns true if one is found.
bool Ros1BagReader::resync(std::size_t from) {
  ++stats_.resyncs;
  constexpr std::string_view kOp = "op=";
  for (std::size_t at = from; at + kOp.size() < bytes_.size(); ++at) {
    const auto* hit = static_cast<const std::uint8_t*>(
        std::memchr(bytes_.data() + at, 'o', bytes_.size() - at - kOp.size()));
    if (hit == nullptr) break;
    at = static_cast<std::size_t>(hit - bytes_.data());
    if (std::memcmp(hit, kOp.data(), kOp.size()) != 0) continue;
    // The op field starts 4 bytes before "op="; the record 4 bytes before its first field.
    const std::size_t latest = at >= 8 ? at - 8 : 0;
    const std::size_t earliest = std::max(from, latest >= 512 ? latest - 512 : std::size_t{0});
    for (std::size_t start = earliest; start <= latest && start >= from; ++start) {
      Record record;
      std::string why;
      if (parse_record(bytes_, start, record, why) && record.op >= kOpMessageData && record.op <= kOpConnection &&
          record.end > at) {
        pos_ = start;
        return true;
      }
    }
  }
  pos_ = bytes_.size();
  return false;
}

void Ros1BagReader::read_index(std::uint64_t index_pos) {
  std::size_t at = static_cast<std::size_t>(index_pos);
  Record record;
  std::string why;
  while (at < bytes_.size() && parse_record(bytes_, at, record, why)) {
    if (record.op == kOpConnection) add_connection(record, at);
    at = record.end;
  }
}

void Ros1BagReader::prescan_connections() {
  std::size_t at = pos_;
  Record record;
  std::string why;
  std::vector<std::uint8_t> chunk;
  while (at < bytes_.size() && parse_record(bytes_, at, record, why)) {
    if (record.op == kOpConnection) add_connection(record, at);
    std::uint64_t size = 0;
    if (record.op == kOpChunk && field_int(record.fields, "size", 4, size)) {
      std::string error;
      if (decompress(field_string(record.fields, "compression"), record.data, size, chunk, error)) {
        std::size_t inner = 0;
        Record r;
        while (inner < chunk.size() && parse_record(chunk, inner, r, why)) {
          if (r.op == kOpConnection) add_connection(r, at);
          inner = r.end;
        }
      }
    }
    at = record.end;
  }
}

void Ros1BagReader::add_connection(const Record& record, std::uint64_t offset) {
  std::uint64_t conn = 0;
  if (!field_int(record.fields, "conn", 4, conn)) {
    ++stats_.damaged_records;
    stats_.error(at_offset(name_, offset) + "connection record without a conn field");
    return;
  }
  if (conn_topic_.count(static_cast<std::uint32_t>(conn)) != 0) return;
  Fields details;
  if (!parse_fields(record.data, details)) {
    ++stats_.damaged_records;
    stats_.error(at_offset(name_, offset) + "connection " + std::to_string(conn) + " with malformed details");
    return;
  }
  BagTopic topic;
  topic.name = field_string(record.fields, "topic");
  topic.type = field_string(details, "type");
  topic.encoding_name = "ros1";
  topic.encoding = Encoding::Ros1;
  // Several connections (publishers) may share a topic: one BagTopic per name.
  std::size_t index = topics_.size();
  for (std::size_t i = 0; i < topics_.size(); ++i) {
    if (topics_[i].name == topic.name) index = i;
  }
  if (index == topics_.size()) topics_.push_back(std::move(topic));
  conn_topic_[static_cast<std::uint32_t>(conn)] = index;
}

void Ros1BagReader::take_message(const Record& record, std::uint64_t offset, std::vector<Pending>& out) {
  std::uint64_t conn = 0, time = 0;
  if (!field_int(record.fields, "conn", 4, conn) || !field_int(record.fields, "time", 8, time)) {
    ++stats_.damaged_records;
    stats_.error(at_offset(name_, offset) + "message record without conn or time");
    return;
  }
  const auto sec = static_cast<std::int64_t>(time & 0xFFFFFFFFu);
  const auto nsec = static_cast<std::int64_t>(time >> 32);
  out.push_back({static_cast<std::uint32_t>(conn), sec * 1'000'000'000 + nsec, record.data, offset});
}

void Ros1BagReader::load_chunk(const Record& record, std::size_t offset) {
  std::uint64_t size = 0;
  std::string error;
  if (!field_int(record.fields, "size", 4, size)) error = "chunk without a size field";
  else decompress(field_string(record.fields, "compression"), record.data, size, chunk_, error);
  if (!error.empty()) {
    ++stats_.damaged_records;
    stats_.error(at_offset(name_, offset) + "chunk skipped: " + error);
    return;
  }
  ++stats_.chunks;
  std::size_t at = 0;
  Record inner;
  std::string why;
  while (at < chunk_.size()) {
    if (!parse_record(chunk_, at, inner, why)) {
      ++stats_.damaged_records;
      stats_.error(at_offset(name_, offset) + "rest of the chunk skipped at its byte " + std::to_string(at) + ": " + why);
      break;
    }
    if (inner.op == kOpConnection) add_connection(inner, offset);
    if (inner.op == kOpMessageData) take_message(inner, offset, pending_);
    at = inner.end;
  }
  std::stable_sort(pending_.begin(), pending_.end(),
                   [](const Pending& a, const Pending& b) { return a.time_ns < b.time_ns; });
}

// Reads top-level records until one yields messages; false at the end of the file.
bool Ros1BagReader::load_next_top_level() {
  pending_.clear();
  pending_at_ = 0;
  while (pending_.empty() && pos_ < bytes_.size()) {
    Record record;
    std::string why;
    const std::size_t at = pos_;
    if (!parse_record(bytes_, at, record, why)) {
      const bool at_tail = bytes_.size() - at < 8 || why.find("beyond the end") != std::string::npos;
      if (!at_tail) ++stats_.damaged_records;
      else if (stats_.truncated_files == 0) ++stats_.truncated_files;  // once per file
      stats_.error(at_offset(name_, at) + "bad record (" + why + "); searching for the next one");
      if (!resync(at + 1)) return false;
      continue;
    }
    pos_ = record.end;
    switch (record.op) {
      case kOpChunk: load_chunk(record, at); break;
      case kOpMessageData: take_message(record, at, pending_); break;
      case kOpConnection: add_connection(record, at); break;
      case kOpIndexData: case kOpChunkInfo: case kOpBagHeader: break;
      default:
        ++stats_.damaged_records;
        stats_.error(at_offset(name_, at) + "unknown record op " + std::to_string(record.op));
    }
  }
  return !pending_.empty();
}

bool Ros1BagReader::next(BagMessage& message) {
  while (true) {
    while (pending_at_ < pending_.size()) {
      const Pending& p = pending_[pending_at_++];
      const auto topic = conn_topic_.find(p.conn);
      if (topic == conn_topic_.end()) {
        ++stats_.damaged_records;
        stats_.error(at_offset(name_, p.offset) + "message on unknown connection " + std::to_string(p.conn));
        continue;
      }
      if (p.time_ns < last_time_ns_) ++stats_.out_of_order;
      last_time_ns_ = p.time_ns;
      message.topic = topic->second;
      message.log_time_ns = p.time_ns;
      message.data = p.data;
      message.offset = p.offset;
      message.file = name_;
      ++stats_.messages;
      return true;
    }
    if (!load_next_top_level()) return false;
  }
}

}  // namespace licd::bag
