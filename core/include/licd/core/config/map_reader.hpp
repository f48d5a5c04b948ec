#pragma once
// A small schema helper over yaml-cpp: typed, range-checked reads that name the full key path
// in every error (`outputs.udp[1].port: expected integer in 1..65535, got "abc"`), and unknown
// keys reported as errors. All problems of a file are collected and reported together.
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace licd::config {

struct Issue {
  std::string path;
  std::string message;
  std::string text() const { return (path.empty() ? std::string("(top level)") : path) + ": " + message; }
};

class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(std::vector<Issue> issues);
  const std::vector<Issue>& issues() const { return issues_; }

 private:
  std::vector<Issue> issues_;
};

using Issues = std::vector<Issue>;

// Checked before a YAML text is parsed: yaml-cpp holds a document at about 350 times its size
// (1 MiB: 355 MB RSS, 2.5 s; 33 MB: over 7 GB) and recurses per nesting level, so a text that is
// too large or nested too deeply is refused unparsed. Configurations are a few KB
// (config/licd.yaml: 4.6 KB); a quarter MiB parses in about 0.5 s.
inline constexpr std::size_t kMaxConfigBytes = 256U << 10U;
inline constexpr std::size_t kMaxWorldBytes = 16U << 20U;
// What is wrong with the text before parsing ("larger than 256 KiB", "nested too deeply"), or
// nullopt when it may be parsed.
std::optional<std::string> yaml_text_problem(std::string_view text, std::size_t max_bytes);
// yaml_text_problem, then YAML::Load; any problem as ConfigError {where, message}.
YAML::Node load_yaml_text(std::string_view text, const std::string& where, std::size_t max_bytes = kMaxConfigBytes);

// "a" + "b" -> "a.b"; "" + "b" -> "b"; index: "a" -> "a[3]".
std::string join_path(const std::string& parent, const std::string& key);

// Reads a YAML mapping. Every key read is marked as known; the keys never read are reported as
// unknown when the reader is destroyed (or finish() is called), so that a schema is just the
// sequence of reads. A missing key takes the default; a missing required key is an error.
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string path, Issues& issues);
  ~MapReader();
  MapReader(const MapReader&) = delete;
  MapReader& operator=(const MapReader&) = delete;
  MapReader(MapReader&& other) noexcept;

  bool has(const std::string& key) const;
  const std::string& path() const { return path_; }

  bool boolean(const std::string& key, std::optional<bool> fallback);
  std::int64_t integer(const std::string& key, std::int64_t lo, std::int64_t hi,
                       std::optional<std::int64_t> fallback);
  double number(const std::string& key, double lo, double hi, std::optional<double> fallback);
  std::string string(const std::string& key, std::optional<std::string> fallback);
  std::string choice(const std::string& key, std::initializer_list<const char*> allowed,
                     std::optional<std::string> fallback);
  // A list of exactly N finite numbers, each in [lo, hi].
  template <std::size_t N>
  std::array<double, N> numbers(const std::string& key, double lo, double hi,
                                std::optional<std::array<double, N>> fallback);
  // A list of at most `max_items` lists of N numbers, each in [lo, hi].
  template <std::size_t N>
  std::vector<std::array<double, N>> number_lists(const std::string& key, double lo, double hi,
                                                  std::size_t max_items);
  // A list of integers, each in [lo, hi] (any length).
  std::vector<std::int64_t> integers(const std::string& key, std::int64_t lo, std::int64_t hi);

  // A nested mapping (empty, all defaults, when absent).
  MapReader child(const std::string& key);
  // Calls f for each mapping of a sequence, with paths key[0], key[1], ...
  void for_each(const std::string& key, const std::function<void(MapReader&)>& f);
  // Calls f for each mapping of a sequence of at most `max_items` (longer: an error, no calls).
  void for_each(const std::string& key, std::size_t max_items, const std::function<void(MapReader&)>& f);
  // A sub-tree handed unchecked to another validator (e.g. the estimator's own).
  YAML::Node opaque(const std::string& key);

  void error(const std::string& key, const std::string& message);
  void finish();  // reports unknown keys now (idempotent)

 private:
  std::optional<YAML::Node> lookup(const std::string& key, bool required);
  // `node` as N numbers in [lo, hi] into `out`; false (with an error at `key`) when it is not.
  template <std::size_t N>
  bool read_numbers(const YAML::Node& node, const std::string& key, double lo, double hi, std::array<double, N>& out);

  YAML::Node node_;
  std::string path_;
  Issues* issues_;
  std::set<std::string> known_;
  bool finished_ = false;
};

// A number as error messages show it: "0.5", "65535", "1e-09".
std::string format_number(double v);

// How a YAML value looks in an error message: "abc" quoted, or "a mapping" / "a sequence".
std::string describe(const YAML::Node& node);

template <std::size_t N>
bool MapReader::read_numbers(const YAML::Node& node, const std::string& key, double lo, double hi,
                             std::array<double, N>& out) {
  if (!node.IsSequence() || node.size() != N) {
    error(key, "expected a list of " + std::to_string(N) + " numbers, got " + describe(node));
    return false;
  }
  bool ok = true;
  for (std::size_t i = 0; i < N; ++i) {
    double v = 0;
    const YAML::Node item = node[i];
    if (!item.IsScalar() || !YAML::convert<double>::decode(item, v) || !std::isfinite(v) || v < lo || v > hi) {
      error(key + "[" + std::to_string(i) + "]",
            "expected number in [" + format_number(lo) + ", " + format_number(hi) + "], got " + describe(item));
      ok = false;
      continue;
    }
    out[i] = v;
  }
  return ok;
}

template <std::size_t N>
std::array<double, N> MapReader::numbers(const std::string& key, double lo, double hi,
                                         std::optional<std::array<double, N>> fallback) {
  std::array<double, N> out = fallback.value_or(std::array<double, N>{});
  const auto node = lookup(key, !fallback);
  if (node) read_numbers(*node, key, lo, hi, out);
  return out;
}

template <std::size_t N>
std::vector<std::array<double, N>> MapReader::number_lists(const std::string& key, double lo, double hi,
                                                           std::size_t max_items) {
  std::vector<std::array<double, N>> out;
  const auto node = lookup(key, true);
  if (!node) return out;
  if (!node->IsSequence() || node->size() > max_items) {
    error(key, "expected a list of at most " + std::to_string(max_items) + " items, got " + describe(*node));
    return out;
  }
  for (std::size_t i = 0; i < node->size(); ++i) {
    std::array<double, N> item{};
    if (read_numbers((*node)[i], key + "[" + std::to_string(i) + "]", lo, hi, item)) out.push_back(item);
  }
  return out;
}

}  // namespace licd::config
