#include <array>
#include <string_view>

#include "app.hpp"
#include "licd/daemon/daemon_config.hpp"

namespace licd::daemon {

namespace {

constexpr std::array<std::string_view, 7> kDaemonSections = {"sensors", "extrinsics", "noise", "estimator",
                                                             "outputs", "realtime",   "status"};

bool is_daemon_config(const YAML::Node& root) {
  if (!root.IsMap()) return true;  // let the daemon's validator report the type error
  for (const auto& kv : root) {
    const auto key = kv.first.as<std::string>("");
    for (const auto s : kDaemonSections) {
      if (key == s) return true;
    }
  }
  return root.size() == 0;
}

}  // namespace

DaemonConfig load_licd_config(const std::string& file) {
  const YAML::Node root = load_yaml_file(file);
  if (is_daemon_config(root)) return parse_daemon_config(root);
  YAML::Node wrapped(YAML::NodeType::Map);
  wrapped["estimator"] = root;
  DaemonConfig c = parse_daemon_config(wrapped);
  c.camera.enabled = c.estimator_config.camera.enabled;  // the file's own sensor switches
  c.lidar.enabled = c.estimator_config.lidar.enabled;
  return c;
}

}  // namespace licd::daemon
