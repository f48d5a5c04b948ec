#include "licd/core/config/map_reader.hpp"

#include <cmath>
#include <limits>
#include <map>
#include <sstream>

namespace licd::config {
namespace {

std::string join_issues(const std::vector<Issue>& issues) {
  std::string out = "invalid configuration:";
  for (const Issue& i : issues) out += "\n  " + i.text();
  return out;
}

std::string size_text(std::size_t bytes) {
  if (bytes >= (1U << 20U) && bytes % (1U << 20U) == 0) return std::to_string(bytes >> 20U) + " MiB";
  if (bytes >= (1U << 10U) && bytes % (1U << 10U) == 0) return std::to_string(bytes >> 10U) + " KiB";
  return std::to_string(bytes) + " bytes";
}

// Every key of a mapping given more than once, with the lines of its first and repeated entry.
void report_duplicate_keys(const YAML::Node& map, const std::string& path, Issues& issues) {
  std::map<std::string, int> first_line;
  for (const auto& entry : map) {
    if (!entry.first.IsScalar()) continue;
    const int line = entry.first.Mark().is_null() ? -1 : entry.first.Mark().line + 1;
    const auto [first, inserted] = first_line.emplace(entry.first.Scalar(), line);
    if (inserted) continue;
    std::string where;
    if (first->second > 0 && line > 0) where = " (lines " + std::to_string(first->second) + " and " + std::to_string(line) + ")";
    issues.push_back({join_path(path, entry.first.Scalar()), "duplicate key" + where});
  }
}

}  // namespace

// The nesting limits of the former world-file check (tools/sim): flow brackets and block
// indentation both make yaml-cpp recurse.
std::optional<std::string> yaml_text_problem(std::string_view text, std::size_t max_bytes) {
  constexpr int kMaxDepth = 64;
  constexpr std::size_t kMaxIndent = 256;
  if (text.size() > max_bytes) return "larger than " + size_text(max_bytes) + " (" + std::to_string(text.size()) + " bytes)";
  int depth = 0;
  std::size_t indent = 0;
  bool line_start = true;
  for (const char c : text) {
    if (c == '[' || c == '{') ++depth;
    if ((c == ']' || c == '}') && depth > 0) --depth;
    if (depth > kMaxDepth) return std::string("nested too deeply");
    if (c == '\n') {
      line_start = true;
      indent = 0;
    } else if (line_start && (c == ' ' || c == '-')) {
      if (++indent > kMaxIndent) return std::string("indented too deeply");
    } else {
      line_start = false;
    }
  }
  return std::nullopt;
}

YAML::Node load_yaml_text(std::string_view text, const std::string& where, std::size_t max_bytes) {
  if (const auto problem = yaml_text_problem(text, max_bytes)) throw ConfigError({{where, *problem}});
  try {
    return YAML::Load(std::string(text));
  } catch (const YAML::ParserException& e) {
    throw ConfigError({{where, "YAML syntax error: " + e.msg + " at line " + std::to_string(e.mark.line + 1)}});
  } catch (const YAML::Exception& e) {
    throw ConfigError({{where, std::string("YAML error: ") + e.what()}});
  }
}

ConfigError::ConfigError(std::vector<Issue> issues)
    : std::runtime_error(join_issues(issues)), issues_(std::move(issues)) {}

std::string join_path(const std::string& parent, const std::string& key) {
  if (parent.empty()) return key;
  if (!key.empty() && key.front() == '[') return parent + key;
  return parent + "." + key;
}

std::string format_number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "null";
  if (node.IsMap()) return "a mapping";
  if (node.IsSequence()) return "a sequence";
  return "\"" + node.Scalar() + "\"";
}

MapReader::MapReader(const YAML::Node& node, std::string path, Issues& issues)
    : node_(node), path_(std::move(path)), issues_(&issues) {
  if (node_.IsDefined() && !node_.IsNull() && !node_.IsMap()) {
    issues_->push_back({path_, "expected a mapping, got " + describe(node_)});
    node_ = YAML::Node(YAML::NodeType::Map);
  }
  if (node_.IsMap()) report_duplicate_keys(node_, path_, issues);
}

MapReader::MapReader(MapReader&& other) noexcept
    : node_(other.node_), path_(std::move(other.path_)), issues_(other.issues_),
      known_(std::move(other.known_)), finished_(other.finished_) {
  other.finished_ = true;
}

MapReader::~MapReader() { finish(); }

void MapReader::finish() {
  if (finished_) return;
  finished_ = true;
  if (!node_.IsMap()) return;
  for (const auto& entry : node_) {
    const std::string key = entry.first.Scalar();
    if (!known_.count(key)) issues_->push_back({join_path(path_, key), "unknown key"});
  }
}

void MapReader::error(const std::string& key, const std::string& message) {
  issues_->push_back({join_path(path_, key), message});
}

bool MapReader::has(const std::string& key) const {
  return node_.IsMap() && node_[key].IsDefined();
}

std::optional<YAML::Node> MapReader::lookup(const std::string& key, bool required) {
  known_.insert(key);
  if (!has(key)) {
    if (required) error(key, "required key missing");
    return std::nullopt;
  }
  return node_[key];
}

bool MapReader::boolean(const std::string& key, std::optional<bool> fallback) {
  const auto node = lookup(key, !fallback);
  bool v = fallback.value_or(false);
  if (node && (!node->IsScalar() || !YAML::convert<bool>::decode(*node, v))) {
    error(key, "expected true or false, got " + describe(*node));
  }
  return v;
}

std::int64_t MapReader::integer(const std::string& key, std::int64_t lo, std::int64_t hi,
                                std::optional<std::int64_t> fallback) {
  const auto node = lookup(key, !fallback);
  std::int64_t v = fallback.value_or(lo);
  if (!node) return v;
  long long parsed = 0;
  if (!node->IsScalar() || !YAML::convert<long long>::decode(*node, parsed) || parsed < lo || parsed > hi) {
    error(key, "expected integer in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " +
                   describe(*node));
    return v;
  }
  return parsed;
}

double MapReader::number(const std::string& key, double lo, double hi, std::optional<double> fallback) {
  const auto node = lookup(key, !fallback);
  double v = fallback.value_or(lo);
  if (!node) return v;
  double parsed = 0;
  if (!node->IsScalar() || !YAML::convert<double>::decode(*node, parsed) || !std::isfinite(parsed) ||
      parsed < lo || parsed > hi) {
    error(key, "expected number in [" + format_number(lo) + ", " + format_number(hi) + "], got " +
                   describe(*node));
    return v;
  }
  return parsed;
}

std::string MapReader::string(const std::string& key, std::optional<std::string> fallback) {
  const auto node = lookup(key, !fallback);
  if (!node) return fallback.value_or("");
  if (!node->IsScalar()) {
    error(key, "expected a string, got " + describe(*node));
    return fallback.value_or("");
  }
  return node->Scalar();
}

std::string MapReader::choice(const std::string& key, std::initializer_list<const char*> allowed,
                              std::optional<std::string> fallback) {
  const bool present = has(key);
  const std::string v = string(key, fallback);
  if (!present) return v;
  for (const char* a : allowed) {
    if (v == a) return v;
  }
  std::string list;
  for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
  error(key, "expected one of " + list + ", got \"" + v + "\"");
  return fallback.value_or(*allowed.begin());
}

std::vector<std::int64_t> MapReader::integers(const std::string& key, std::int64_t lo, std::int64_t hi) {
  std::vector<std::int64_t> out;
  const auto node = lookup(key, false);
  if (!node) return out;
  if (!node->IsSequence()) {
    error(key, "expected a list of integers, got " + describe(*node));
    return out;
  }
  for (std::size_t i = 0; i < node->size(); ++i) {
    long long v = 0;
    const YAML::Node item = (*node)[i];
    if (!item.IsScalar() || !YAML::convert<long long>::decode(item, v) || v < lo || v > hi) {
      error(key + "[" + std::to_string(i) + "]", "expected integer in " + std::to_string(lo) + ".." +
                                                     std::to_string(hi) + ", got " + describe(item));
      continue;
    }
    out.push_back(v);
  }
  return out;
}

MapReader MapReader::child(const std::string& key) {
  const auto node = lookup(key, false);
  return MapReader(node ? *node : YAML::Node(YAML::NodeType::Map), join_path(path_, key), *issues_);
}

void MapReader::for_each(const std::string& key, const std::function<void(MapReader&)>& f) {
  for_each(key, std::numeric_limits<std::size_t>::max(), f);
}

void MapReader::for_each(const std::string& key, std::size_t max_items, const std::function<void(MapReader&)>& f) {
  const auto node = lookup(key, false);
  if (!node || node->IsNull()) return;
  if (!node->IsSequence()) {
    error(key, "expected a list, got " + describe(*node));
    return;
  }
  if (node->size() > max_items) {
    error(key, "more than " + std::to_string(max_items) + " items");
    return;
  }
  for (std::size_t i = 0; i < node->size(); ++i) {
    MapReader item((*node)[i], join_path(path_, key) + "[" + std::to_string(i) + "]", *issues_);
    f(item);
  }
}

YAML::Node MapReader::opaque(const std::string& key) {
  const auto node = lookup(key, false);
  return node ? *node : YAML::Node(YAML::NodeType::Map);
}

}  // namespace licd::config
