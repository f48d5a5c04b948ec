#pragma once
// Internal to licd_core: the flat YAML schema that every core configuration parser uses
// (estimator config.cpp, LiDAR lidar_options.cpp). Dotted keys with typed targets and
// inclusive ranges, read with licd::config::MapReader (the reader the daemon's configuration
// uses too): unknown keys, wrong types and out-of-range values are all collected and thrown
// as one config::ConfigError naming each key.
#include <functional>
#include <limits>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include "licd/core/config/map_reader.hpp"
#include "licd/core/estimator/config.hpp"

namespace licd::estimator::config_schema {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

using Target = std::variant<double*, int*, bool*, Eigen::Vector3d*, Eigen::Matrix3d*, TimeOffsetModel*>;

struct Field {
  std::string key;
  Target target;
  double min = -kInf, max = kInf;  // inclusive range for numbers
  std::string unit{};
  std::string description{};
};

// Reads every key of `node` (a mapping) into its field; absent keys keep the field's value.
// Throws config::ConfigError listing every problem.
void walk(const YAML::Node& node, const std::vector<Field>& fields);

// Parses `yaml_text` and hands the document to `read`; returns the error text (a YAML syntax
// error or every ConfigError issue), empty when the document was read.
std::string read_document(const std::string& yaml_text, const std::function<void(const YAML::Node&)>& read);

// A cross-key problem (`key` must exceed another), as the same error type.
[[noreturn]] inline void fail(const std::string& key, const std::string& message) {
  throw config::ConfigError({{key, message}});
}

}  // namespace licd::estimator::config_schema
