#pragma once
// Whitespace-separated text lines shared by the COV.txt and CALIB.txt readers.
#include <charconv>
#include <cmath>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

namespace licd::eval::detail {

// True for blank lines and '#' comments.
inline bool is_skippable(const std::string& line) {
  const auto first = line.find_first_not_of(" \t\r");
  return first == std::string::npos || line[first] == '#';
}

// Splits on spaces and tabs (and a trailing '\r').
inline std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) fields.push_back(line.substr(i, j - i));
    i = j;
  }
  return fields;
}

// The whole field as one finite double, or false.
inline bool parse_finite(std::string_view field, double& value) {
  const char* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, value);
  return ec == std::errc() && ptr == end && std::isfinite(value);
}

// Counts a rejected line and remembers the first reason.
struct RejectCounter {
  std::size_t& count;
  std::string& first_error;
  void operator()(std::size_t line_number, const std::string& why) {
    if (count++ == 0) first_error = "line " + std::to_string(line_number) + ": " + why;
  }
};

// The record loop of COV.txt and CALIB.txt: every line that is not blank or a comment must have
// `field_count` fields (else rejected as "expected <layout>, got N fields"); `parse(fields)`
// then returns the reason to reject it, or an empty string when it accepted the record.
template <class Parse>
void read_records(std::istream& in, std::size_t field_count, const std::string& layout,
                  RejectCounter reject, Parse parse) {
  std::string line;
  std::size_t line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (is_skippable(line)) continue;
    const auto fields = split_fields(line);
    if (fields.size() != field_count) {
      reject(line_number, "expected " + layout + ", got " + std::to_string(fields.size()) + " fields");
      continue;
    }
    if (const std::string why = parse(fields); !why.empty()) reject(line_number, why);
  }
}

}  // namespace licd::eval::detail
