// `licd check-config FILE`: the configuration checks the daemon makes before it opens a device,
// for operators and the package's postinst.
#include <exception>
#include <iostream>

#include "app.hpp"
#include "licd/core/config/map_reader.hpp"
#include "licd/daemon/exit_status.hpp"
#include "licd/pipeline/camera_front_end.hpp"

namespace licd::daemon {

CameraIntrinsics live_camera_intrinsics(const DaemonConfig& c) {
  if (c.camera.calibration.empty()) {
    throw config::ConfigError(config::Issues{{"sensors.camera.calibration", "required with the camera on"}});
  }
  try {
    return pipeline::camera_intrinsics(c.camera.calibration, c.camera.name);
  } catch (const config::ConfigError&) {
    throw;
  } catch (const std::exception& e) {  // unreadable camchain, no entry of that name
    throw config::ConfigError(config::Issues{{"sensors.camera.calibration", e.what()}});
  }
}

int run_check_config(const std::string& file) {
  try {
    const DaemonConfig c = load_licd_config(file);
    if (c.camera.enabled) (void)live_camera_intrinsics(c);
  } catch (const config::ConfigError& e) {
    for (const config::Issue& issue : e.issues()) std::cerr << file << ": " << issue.text() << "\n";
    if (e.issues().empty()) std::cerr << file << ": " << e.what() << "\n";
    return kExitConfigError;
  } catch (const std::exception& e) {
    std::cerr << file << ": " << e.what() << "\n";
    return kExitConfigError;
  }
  std::cout << file << ": configuration OK\n";
  return kExitOk;
}

}  // namespace licd::daemon
