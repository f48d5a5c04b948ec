#pragma once
// Shared by the bag tests: running the reference writers (python3-rosbag, @mcap/core) and
// reading the JSON description of what they wrote.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "licd/drivers/recording/bag_source.hpp"

namespace bag_test {

inline const std::filesystem::path kBagTests = std::filesystem::path(LICD_SOURCE_DIR) / "tests" / "bags";

// Runs a writer; returns its exit status (77: its third-party packages are missing).
inline int run(const std::string& command) {
  const int status = std::system((command + " > /dev/null").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline int write_ros1_bag(const std::filesystem::path& bag, const std::string& compression,
                          const std::filesystem::path& json) {
  return run("PYTHONPATH=" + kBagTests.string() + " /usr/bin/python3 " + (kBagTests / "write_ros1_bag.py").string() +
             " " + bag.string() + " " + compression + " " + json.string());
}

inline bool node_writer_available() {
  return std::filesystem::exists(kBagTests / "js" / "node_modules" / "@mcap" / "core") &&
         run("command -v node") == 0;
}

inline int write_mcap(const std::filesystem::path& out, const std::string& compression,
                      const std::filesystem::path& json, const std::string& extra = "") {
  return run("node " + (kBagTests / "js" / "write_mcap.js").string() + " " + out.string() + " " + compression + " " +
             json.string() + " " + extra);
}

inline std::vector<std::uint8_t> hex(const std::string& text) {
  std::vector<std::uint8_t> out(text.size() / 2);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = static_cast<std::uint8_t>(std::stoi(text.substr(2 * i, 2), nullptr, 16));
  return out;
}

inline std::vector<std::uint8_t> read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void write_file(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

// Every event of a bag source for the chosen topics.
inline std::vector<licd::recording::Event> drain(licd::recording::BagSource& source) {
  std::vector<licd::recording::Event> events;
  while (auto event = source.next()) events.push_back(std::move(*event));
  return events;
}

}  // namespace bag_test
