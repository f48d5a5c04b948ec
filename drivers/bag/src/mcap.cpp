#include "licd/drivers/bag/mcap.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string_view>

#include "decompress.hpp"
#include "mapped_file.hpp"

namespace licd::bag {
namespace {

constexpr std::string_view kMagic("\x89MCAP0\r\n", 8);
enum Opcode : std::uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
  kDataEnd = 0x0F,
};
constexpr std::size_t kFooterRecordBytes = 1 + 8 + 20;

std::string at_offset(const std::string& name, std::uint64_t offset) {
  return name + " at offset " + std::to_string(offset) + ": ";
}

// Bounds-checked little-endian fields of one record body.
class Fields {
 public:
  explicit Fields(std::span<const std::uint8_t> body) : body_(body) {}
  bool ok() const { return ok_; }
  std::uint64_t uint(std::size_t n) {
    if (!ok_ || body_.size() - at_ < n) return fail();
    const std::uint64_t v = le(body_, at_, n);
    at_ += n;
    return v;
  }
  std::string string() {
    const std::uint64_t n = uint(4);
    if (!ok_ || body_.size() - at_ < n) return fail(), std::string();
    std::string s(reinterpret_cast<const char*>(body_.data() + at_), static_cast<std::size_t>(n));
    at_ += static_cast<std::size_t>(n);
    return s;
  }
  std::span<const std::uint8_t> bytes(std::size_t length_bytes) {  // length-prefixed
    const std::uint64_t n = uint(length_bytes);
    if (!ok_ || body_.size() - at_ < n) return fail(), std::span<const std::uint8_t>();
    const auto out = body_.subspan(at_, static_cast<std::size_t>(n));
    at_ += static_cast<std::size_t>(n);
    return out;
  }
  std::span<const std::uint8_t> rest() {
    const auto out = body_.subspan(at_);
    at_ = body_.size();
    return out;
  }

 private:
  std::uint64_t fail() {
    ok_ = false;
    return 0;
  }
  std::span<const std::uint8_t> body_;
  std::size_t at_ = 0;
  bool ok_ = true;
};

std::optional<Encoding> encoding_of(const std::string& message_encoding) {
  if (message_encoding == "cdr") return Encoding::Cdr;
  if (message_encoding == "ros1") return Encoding::Ros1;
  return std::nullopt;
}

}  // namespace

bool is_mcap(std::span<const std::uint8_t> head) {
  return head.size() >= kMagic.size() && std::memcmp(head.data(), kMagic.data(), kMagic.size()) == 0;
}

std::unique_ptr<McapReader> McapReader::open(const std::filesystem::path& path) {
  auto map = std::make_unique<MappedFile>(path);
  auto reader = std::make_unique<McapReader>(map->bytes(), path.string());
  reader->map_ = std::move(map);
  return reader;
}

McapReader::McapReader(std::span<const std::uint8_t> bytes, std::string name)
    : bytes_(bytes), name_(std::move(name)) {
  if (!is_mcap(bytes_)) throw std::runtime_error(name_ + ": not an MCAP file");
  pos_ = kMagic.size();
  read_summary();
  if (topics_.empty()) prescan();
}

McapReader::~McapReader() = default;

bool McapReader::parse_record(std::span<const std::uint8_t> buffer, std::size_t at, Record& record,
                              std::string& why) const {
  if (at > buffer.size() || buffer.size() - at < 9) {
    why = "ends inside a record header";
    return false;
  }
  const std::uint64_t length = le(buffer, at + 1, 8);
  if (length > buffer.size() - at - 9) {
    why = "record length " + std::to_string(length) + " beyond the end";
    return false;
  }
  record.opcode = buffer[at];
  record.body = buffer.subspan(at + 9, static_cast<std::size_t>(length));
  record.end = at + 9 + static_cast<std::size_t>(length);
  return true;
}

// Searches forward for a chunk record whose fields are consistent with its length.
bool McapReader::resync(std::size_t from) {
  ++stats_.resyncs;
  for (std::size_t at = from; at + 9 < bytes_.size(); ++at) {
    const auto* hit = static_cast<const std::uint8_t*>(std::memchr(bytes_.data() + at, kChunk, bytes_.size() - at - 9));
    if (hit == nullptr) break;
    at = static_cast<std::size_t>(hit - bytes_.data());
    Record record;
    std::string why;
    if (!parse_record(bytes_, at, record, why)) continue;
    Fields f(record.body);
    f.uint(8), f.uint(8), f.uint(8), f.uint(4);
    const std::string compression = f.string();
    const auto records = f.bytes(8);
    const bool plausible = f.ok() && compression.size() <= 8 && f.rest().empty() && !records.empty();
    if (plausible) {
      pos_ = at;
      return true;
    }
  }
  pos_ = bytes_.size();
  return false;
}

void McapReader::read_summary() {
  if (bytes_.size() < kMagic.size() * 2 + kFooterRecordBytes) return;
  const std::size_t footer_at = bytes_.size() - kMagic.size() - kFooterRecordBytes;
  if (bytes_[footer_at] != kFooter || le(bytes_, footer_at + 1, 8) != 20) return;
  const std::uint64_t summary_start = le(bytes_, footer_at + 9, 8);
  if (summary_start < kMagic.size() || summary_start >= footer_at) return;
  Record record;
  std::string why;
  for (std::size_t at = static_cast<std::size_t>(summary_start); at < footer_at && parse_record(bytes_, at, record, why);
       at = record.end) {
    on_schema_or_channel(record, at);
  }
}

void McapReader::prescan() {
  Record record;
  std::string why;
  std::vector<std::uint8_t> chunk;
  for (std::size_t at = pos_; at < bytes_.size() && parse_record(bytes_, at, record, why); at = record.end) {
    if (record.opcode == kDataEnd || record.opcode == kFooter) break;
    on_schema_or_channel(record, at);
    if (record.opcode != kChunk) continue;
    Fields f(record.body);
    f.uint(8), f.uint(8);
    const std::uint64_t size = f.uint(8);
    f.uint(4);
    const std::string compression = f.string();
    const auto records = f.bytes(8);
    std::string error;
    if (!f.ok() || !decompress(compression, records, size, chunk, error)) continue;
    Record inner;
    for (std::size_t i = 0; i < chunk.size() && parse_record(chunk, i, inner, why); i = inner.end) {
      on_schema_or_channel(inner, at);
    }
  }
}

void McapReader::on_schema_or_channel(const Record& record, std::uint64_t offset) {
  Fields f(record.body);
  if (record.opcode == kSchema) {
    const auto id = static_cast<std::uint16_t>(f.uint(2));
    std::string schema_name = f.string();
    if (!f.ok()) {
      ++stats_.damaged_records;
      stats_.error(at_offset(name_, offset) + "malformed schema record");
      return;
    }
    schema_names_.emplace(id, std::move(schema_name));
    return;
  }
  if (record.opcode != kChannel) return;
  const auto id = static_cast<std::uint16_t>(f.uint(2));
  const auto schema_id = static_cast<std::uint16_t>(f.uint(2));
  std::string topic_name = f.string();
  std::string message_encoding = f.string();
  if (!f.ok()) {
    ++stats_.damaged_records;
    stats_.error(at_offset(name_, offset) + "malformed channel record");
    return;
  }
  if (channel_topic_.count(id) != 0) return;
  std::size_t index = topics_.size();
  for (std::size_t i = 0; i < topics_.size(); ++i) {
    if (topics_[i].name == topic_name) index = i;
  }
  if (index == topics_.size()) {
    BagTopic topic;
    topic.name = std::move(topic_name);
    const auto schema = schema_names_.find(schema_id);
    if (schema != schema_names_.end()) topic.type = schema->second;
    topic.encoding_name = message_encoding;
    topic.encoding = encoding_of(message_encoding);
    topics_.push_back(std::move(topic));
  }
  channel_topic_[id] = index;
}

void McapReader::take_message(const Record& record, std::uint64_t offset) {
  Fields f(record.body);
  const auto channel = static_cast<std::uint16_t>(f.uint(2));
  f.uint(4);  // sequence
  const std::uint64_t log_time = f.uint(8);
  f.uint(8);  // publish time
  if (!f.ok()) {
    ++stats_.damaged_records;
    stats_.error(at_offset(name_, offset) + "message record too short");
    return;
  }
  pending_.push_back({channel, static_cast<std::int64_t>(log_time), f.rest(), offset});
}

void McapReader::load_chunk(const Record& record, std::uint64_t offset) {
  Fields f(record.body);
  f.uint(8), f.uint(8);
  const std::uint64_t size = f.uint(8);
  f.uint(4);  // crc of the uncompressed records (0: not computed); decompression checks them
  const std::string compression = f.string();
  const auto records = f.bytes(8);
  std::string error;
  if (!f.ok()) error = "malformed chunk header";
  else decompress(compression, records, size, chunk_, error);
  if (!error.empty()) {
    ++stats_.damaged_records;
    stats_.error(at_offset(name_, offset) + "chunk skipped: " + error);
    return;
  }
  ++stats_.chunks;
  Record inner;
  std::string why;
  for (std::size_t at = 0; at < chunk_.size(); at = inner.end) {
    if (!parse_record(chunk_, at, inner, why)) {
      ++stats_.damaged_records;
      stats_.error(at_offset(name_, offset) + "rest of the chunk skipped at its byte " + std::to_string(at) + ": " + why);
      break;
    }
    if (inner.opcode == kMessage) take_message(inner, offset);
    else on_schema_or_channel(inner, offset);
  }
  std::stable_sort(pending_.begin(), pending_.end(),
                   [](const Pending& a, const Pending& b) { return a.log_time_ns < b.log_time_ns; });
}

bool McapReader::load_next() {
  pending_.clear();
  pending_at_ = 0;
  while (pending_.empty() && !data_ended_ && pos_ < bytes_.size()) {
    Record record;
    std::string why;
    const std::size_t at = pos_;
    if (!parse_record(bytes_, at, record, why)) {
      const bool ends_at_magic = bytes_.size() - at == kMagic.size() &&
                                 std::memcmp(bytes_.data() + at, kMagic.data(), kMagic.size()) == 0;
      if (ends_at_magic) return false;
      ++stats_.truncated_files;
      stats_.error(at_offset(name_, at) + "bad record (" + why + "); searching for the next chunk");
      if (!resync(at + 1)) return false;
      continue;
    }
    pos_ = record.end;
    switch (record.opcode) {
      case kChunk: load_chunk(record, at); break;
      case kMessage: take_message(record, at); break;
      case kDataEnd: case kFooter: data_ended_ = true; break;
      default: on_schema_or_channel(record, at);  // others (indexes, attachments, ...) skipped
    }
  }
  return !pending_.empty();
}

bool McapReader::next(BagMessage& message) {
  while (true) {
    while (pending_at_ < pending_.size()) {
      const Pending& p = pending_[pending_at_++];
      const auto topic = channel_topic_.find(p.channel);
      if (topic == channel_topic_.end()) {
        ++stats_.damaged_records;
        stats_.error(at_offset(name_, p.offset) + "message on unknown channel " + std::to_string(p.channel));
        continue;
      }
      if (p.log_time_ns < last_time_ns_) ++stats_.out_of_order;
      last_time_ns_ = p.log_time_ns;
      message.topic = topic->second;
      message.log_time_ns = p.log_time_ns;
      message.data = p.data;
      message.offset = p.offset;
      message.file = name_;
      ++stats_.messages;
      return true;
    }
    if (!load_next()) return false;
  }
}

}  // namespace licd::bag
