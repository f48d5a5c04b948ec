#include "licd/version.hpp"

namespace licd {
namespace build {
// Defined in the generated build_info.cpp and git_commit.cpp (build directory).
extern const char kVersion[];
extern const char kBuildType[];
extern const char kProcessor[];
extern const char kGitCommit[];
}  // namespace build

const BuildInfo& build_info() {
  static const BuildInfo info{build::kVersion, build::kGitCommit, build::kBuildType, build::kProcessor};
  return info;
}

std::string version_text(std::string_view program) {
  const BuildInfo& b = build_info();
  std::string text(program);
  text.append(" ").append(b.version);
  text.append("\ngit commit ").append(b.git_commit);
  text.append(", build type ").append(b.build_type);
  text.append(", ").append(b.processor);
  return text;
}

}  // namespace licd
