#pragma once
// EuRoC / ASL camera directories:  <cam_dir>/data.csv  ("#timestamp [ns],filename")
// and <cam_dir>/data/<timestamp>.png (or .pgm). No OpenCV in this header.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "licd/core/measurements.hpp"
#include "licd/drivers/camera/image_check.hpp"

namespace licd::camera {

struct EurocWriterStats {
  std::uint64_t frames = 0;
  std::uint64_t rejected = 0;  // empty image, stamp not increasing, or encoder/disk failure
};

// Png: EuRoC's own format. Pgm: the same pixels uncompressed (binary P5), for simulated
// recordings replayed many times: decoding a noisy PNG costs far more than reading 360 KB.
enum class ImageFormat { Png, Pgm };

// Writes 8-bit grayscale images and data.csv. Stamps must increase (they name the files).
class EurocWriter {
 public:
  explicit EurocWriter(const std::filesystem::path& cam_dir,
                       ImageFormat format = ImageFormat::Png);  // creates cam_dir/data
  bool write(std::int64_t stamp_ns, const GrayImage& image);  // false (counted) if refused
  void close();
  const EurocWriterStats& stats() const { return stats_; }
  const std::filesystem::path& directory() const { return cam_dir_; }

 private:
  std::filesystem::path cam_dir_;
  const char* extension_;
  std::ofstream csv_;
  std::optional<std::int64_t> last_stamp_ns_;
  EurocWriterStats stats_;
};

struct EurocReaderStats {
  std::uint64_t rows = 0;             // data rows in data.csv (comments and blanks excluded)
  std::uint64_t frames = 0;           // frames delivered
  std::uint64_t bad_rows = 0;         // unparsable timestamp, missing or unsafe file name
  std::uint64_t out_of_order = 0;     // rows whose stamp did not increase (sorted, duplicates dropped)
  std::uint64_t missing_images = 0;   // listed but absent
  std::uint64_t corrupt_images = 0;   // present but not decodable (not the format, bad CRC, ...)
  std::uint64_t zero_byte_images = 0;   // empty files
  std::uint64_t truncated_images = 0;   // cut short (PNG without IEND, PGM short of pixels)
  std::uint64_t wrong_size_images = 0;  // header's size is not the expected one: not decoded
  std::string last_damage;              // the latest damaged image: file and what is wrong
};

struct EurocEntry {
  std::int64_t stamp_ns = 0;
  std::string filename;
};

// Parses data.csv text. Rows are returned sorted by stamp, duplicates removed; every row it
// cannot use is counted in `stats`. A leading "#" line is the header; extra columns are ignored.
std::vector<EurocEntry> parse_euroc_csv(const std::string& text, EurocReaderStats& stats);

// Reads a camera directory in stamp order. Images are decoded lazily by next(); a missing
// or corrupt image is counted and skipped. Throws std::runtime_error if data.csv is absent.
class EurocReader {
 public:
  explicit EurocReader(const std::filesystem::path& cam_dir, int camera_id = 0);

  // The next decodable frame. stamp.sensor_ns = host_ns = arrival_ns = the csv stamp.
  std::optional<CameraFrame> next();
  // Images whose header declares another size are refused before decoding (wrong_size_images).
  void set_expected_size(ExpectedImageSize size) { expected_ = size; }
  // Stamp of the entry next() will try next (it may still turn out missing or corrupt).
  std::optional<std::int64_t> peek_stamp() const;
  const EurocReaderStats& stats() const { return stats_; }
  std::size_t size() const { return entries_.size(); }

 private:
  void count_damage(const ImageCheck& check, const std::string& filename);

  std::filesystem::path cam_dir_;
  int camera_id_;
  std::vector<EurocEntry> entries_;
  std::size_t next_index_ = 0;
  std::uint32_t sequence_ = 0;
  ExpectedImageSize expected_;
  EurocReaderStats stats_;
};

// Image file helpers (OpenCV inside): 8-bit grayscale in and out, the format from the file's
// extension (.png, .pgm).
bool write_gray_image(const std::filesystem::path& file, const GrayImage& image);
// Empty image if absent or undecodable; colour images are converted to gray.
GrayImage read_gray_image(const std::filesystem::path& file);

// The same with the reason: the file's bytes are checked (check_image_bytes) before decoding.
struct DecodedImage {
  GrayImage image;  // empty unless check.ok()
  ImageCheck check;
};
DecodedImage read_gray_image_checked(const std::filesystem::path& file, ExpectedImageSize expected = {});
DecodedImage decode_gray_image(std::span<const std::uint8_t> bytes, std::string_view filename,
                               ExpectedImageSize expected = {});

}  // namespace licd::camera
