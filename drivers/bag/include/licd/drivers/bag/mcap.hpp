#pragma once
// MCAP (mcap.dev/spec): magic, records (opcode, uint64 length), chunks compressed with zstd,
// lz4 (frame) or not at all, schemas, channels, messages; the summary section lists the
// topics upfront when present, otherwise the data section is pre-scanned. Message indexes
// are not needed: the data section is read front to back, each chunk's messages in log-time
// order. A damaged record is skipped and counted; an impossible record length makes the
// reader search forward for the next chunk.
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

bool is_mcap(std::span<const std::uint8_t> head);  // "\x89MCAP0\r\n"

class McapReader final : public BagReader {
 public:
  // Throws std::runtime_error if the file cannot be read or does not start with the magic.
  static std::unique_ptr<McapReader> open(const std::filesystem::path& path);
  McapReader(std::span<const std::uint8_t> bytes, std::string name);
  ~McapReader() override;

  const std::vector<BagTopic>& topics() const override { return topics_; }
  bool next(BagMessage& message) override;
  const BagReadStats& stats() const override { return stats_; }

 private:
  struct Record {
    std::uint8_t opcode = 0;
    std::span<const std::uint8_t> body;
    std::size_t end = 0;
  };
  struct Pending {
    std::uint16_t channel;
    std::int64_t log_time_ns;
    std::span<const std::uint8_t> data;
    std::uint64_t offset;
  };

  bool parse_record(std::span<const std::uint8_t> buffer, std::size_t at, Record& record, std::string& why) const;
  bool resync(std::size_t from);
  void read_summary();
  void prescan();
  void on_schema_or_channel(const Record& record, std::uint64_t offset);
  void load_chunk(const Record& record, std::uint64_t offset);
  void take_message(const Record& record, std::uint64_t offset);
  bool load_next();

  std::unique_ptr<MappedFile> map_;
  std::span<const std::uint8_t> bytes_;
  std::string name_;
  std::map<std::uint16_t, std::string> schema_names_;
  std::map<std::uint16_t, std::size_t> channel_topic_;
  std::vector<BagTopic> topics_;
  std::size_t pos_ = 0;
  bool data_ended_ = false;
  std::vector<std::uint8_t> chunk_;
  std::vector<Pending> pending_;
  std::size_t pending_at_ = 0;
  std::int64_t last_time_ns_ = INT64_MIN;
  BagReadStats stats_;
};

}  // namespace licd::bag
