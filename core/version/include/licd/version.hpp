#pragma once
// The build's identity, printed by `--version` of licd and every tool (core/version/CMakeLists.txt
// says where each part comes from).
#include <string>
#include <string_view>

namespace licd {

struct BuildInfo {
  std::string_view version;     // CMake's project version, e.g. "0.1.0"
  std::string_view git_commit;  // 12 hex digits, "-dirty" with uncommitted changes; or "unknown"
  std::string_view build_type;  // CMAKE_BUILD_TYPE, e.g. "Release"
  std::string_view processor;   // target processor, e.g. "x86_64", "aarch64"
};

const BuildInfo& build_info();

// "<program> <version>\ngit commit <commit>, build type <type>, <processor>": the first line as
// help2man reads a version, the second what an operator needs to name the build.
std::string version_text(std::string_view program);

}  // namespace licd
