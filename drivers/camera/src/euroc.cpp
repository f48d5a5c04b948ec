#include "licd/drivers/camera/euroc.hpp"

#include "licd/drivers/common/file_modes.hpp"

#include <algorithm>
#include <charconv>
#include <sstream>
#include <stdexcept>
#include <string_view>

namespace licd::camera {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::optional<std::int64_t> parse_stamp(std::string_view text) {
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || value < 0) return std::nullopt;
  return value;
}

// A file name that stays inside cam_dir/data: relative, no "..", not empty.
bool safe_filename(std::string_view name) {
  if (name.empty() || name.front() == '/' || name.find('\\') != std::string_view::npos) return false;
  const std::filesystem::path path{std::string(name)};
  return std::none_of(path.begin(), path.end(), [](const auto& part) { return part == ".."; });
}

std::optional<EurocEntry> parse_row(std::string_view line) {
  const std::size_t comma = line.find(',');
  if (comma == std::string_view::npos) return std::nullopt;
  const auto stamp = parse_stamp(trim(line.substr(0, comma)));
  std::string_view name = line.substr(comma + 1);
  name = trim(name.substr(0, name.find(',')));  // extra columns are ignored
  if (!stamp || !safe_filename(name)) return std::nullopt;
  return EurocEntry{*stamp, std::string(name)};
}

}  // namespace

std::vector<EurocEntry> parse_euroc_csv(const std::string& text, EurocReaderStats& stats) {
  std::vector<EurocEntry> entries;
  std::istringstream in(text);
  std::string raw;
  while (std::getline(in, raw)) {
    const std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#') continue;
    ++stats.rows;
    auto entry = parse_row(line);
    if (!entry) {
      ++stats.bad_rows;
      continue;
    }
    if (!entries.empty() && entry->stamp_ns <= entries.back().stamp_ns) ++stats.out_of_order;
    entries.push_back(std::move(*entry));
  }
  std::stable_sort(entries.begin(), entries.end(),
                   [](const EurocEntry& a, const EurocEntry& b) { return a.stamp_ns < b.stamp_ns; });
  entries.erase(std::unique(entries.begin(), entries.end(),
                            [](const EurocEntry& a, const EurocEntry& b) { return a.stamp_ns == b.stamp_ns; }),
                entries.end());
  return entries;
}

// ---- EurocWriter ----

EurocWriter::EurocWriter(const std::filesystem::path& cam_dir, ImageFormat format)
    : cam_dir_(cam_dir), extension_(format == ImageFormat::Pgm ? ".pgm" : ".png") {
  create_directories_with_mode(cam_dir_ / "data");
  create_file_with_mode(cam_dir_ / "data.csv");  // ofstream keeps the mode
  csv_.open(cam_dir_ / "data.csv", std::ios::binary | std::ios::trunc);
  if (!csv_) throw std::runtime_error("euroc: cannot create " + (cam_dir_ / "data.csv").string());
  csv_ << "#timestamp [ns],filename\n";
}

namespace {
// The image in a file of mode 0640 whatever the umask (the encoder keeps the mode of the file
// created first); nothing is left behind when the image is refused.
bool write_image_file(const std::filesystem::path& file, const GrayImage& image) {
  if (image.empty()) return false;
  try {
    create_file_with_mode(file);
  } catch (const std::exception&) {
    return false;
  }
  if (write_gray_image(file, image)) return true;
  std::error_code ec;
  std::filesystem::remove(file, ec);
  return false;
}
}  // namespace

bool EurocWriter::write(std::int64_t stamp_ns, const GrayImage& image) {
  if (!csv_.is_open() || stamp_ns < 0 || (last_stamp_ns_ && stamp_ns <= *last_stamp_ns_)) {
    ++stats_.rejected;
    return false;
  }
  const std::string name = std::to_string(stamp_ns) + extension_;
  if (!write_image_file(cam_dir_ / "data" / name, image)) {
    ++stats_.rejected;
    return false;
  }
  // The row follows the image, and is flushed, so that data.csv never names a missing file.
  csv_ << stamp_ns << ',' << name << '\n';
  csv_.flush();
  if (!csv_) {
    ++stats_.rejected;
    return false;
  }
  last_stamp_ns_ = stamp_ns;
  ++stats_.frames;
  return true;
}

void EurocWriter::close() {
  if (!csv_.is_open()) return;
  csv_.close();
  if (csv_.fail()) throw std::runtime_error("euroc: I/O error writing " + (cam_dir_ / "data.csv").string());
}

// ---- EurocReader ----

EurocReader::EurocReader(const std::filesystem::path& cam_dir, int camera_id)
    : cam_dir_(cam_dir), camera_id_(camera_id) {
  std::ifstream in(cam_dir_ / "data.csv", std::ios::binary);
  if (!in) throw std::runtime_error("euroc: cannot open " + (cam_dir_ / "data.csv").string());
  std::ostringstream text;
  text << in.rdbuf();
  entries_ = parse_euroc_csv(text.str(), stats_);
}

std::optional<std::int64_t> EurocReader::peek_stamp() const {
  if (next_index_ >= entries_.size()) return std::nullopt;
  return entries_[next_index_].stamp_ns;
}

void EurocReader::count_damage(const ImageCheck& check, const std::string& filename) {
  switch (check.damage) {
    case ImageDamage::kNone: return;
    case ImageDamage::kZeroBytes: ++stats_.zero_byte_images; break;
    case ImageDamage::kTruncated: ++stats_.truncated_images; break;
    case ImageDamage::kCorrupt: ++stats_.corrupt_images; break;
    case ImageDamage::kWrongSize: ++stats_.wrong_size_images; break;
  }
  stats_.last_damage = filename + ": " + to_string(check.damage) + ": " + check.detail;
}

std::optional<CameraFrame> EurocReader::next() {
  while (next_index_ < entries_.size()) {
    const EurocEntry& entry = entries_[next_index_++];
    const std::filesystem::path file = cam_dir_ / "data" / entry.filename;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec)) {
      ++stats_.missing_images;
      continue;
    }
    DecodedImage decoded = read_gray_image_checked(file, expected_);
    if (!decoded.check.ok()) {
      count_damage(decoded.check, entry.filename);
      continue;
    }
    GrayImage image = std::move(decoded.image);
    CameraFrame frame;
    frame.stamp = Stamp{entry.stamp_ns, entry.stamp_ns, entry.stamp_ns};
    frame.camera_id = camera_id_;
    frame.sequence = sequence_++;
    frame.image = std::move(image);
    ++stats_.frames;
    return frame;
  }
  return std::nullopt;
}

}  // namespace licd::camera
