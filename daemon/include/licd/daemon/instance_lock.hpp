#pragma once
// One licd per set of devices, ports and status socket. Each resource an instance uses is
// claimed with flock(LOCK_EX | LOCK_NB) on a lock file holding the claimant's pid (what gpsd and
// chronyd do with their pid files, but per resource): a second instance naming the same IMU
// device, LiDAR port or status socket refuses to start and names the holder. The kernel drops
// a flock when its holder dies, even by SIGKILL, so a stale lock file never blocks a restart.
#include <memory>
#include <string>
#include <vector>

#include "licd/daemon/daemon_config.hpp"

namespace licd::daemon {

class ResourceLock {
 public:
  // nullptr when the lock is held elsewhere or cannot be taken; `error` then says so, naming
  // the holder's pid ("the IMU device /dev/ttyUSB0 is in use by licd pid 4711 (lock FILE)").
  static std::unique_ptr<ResourceLock> acquire(const std::string& lock_file, const std::string& what,
                                               std::string& error);
  ~ResourceLock();
  ResourceLock(const ResourceLock&) = delete;
  ResourceLock& operator=(const ResourceLock&) = delete;
  const std::string& file() const { return file_; }

 private:
  ResourceLock(int fd, std::string file) : fd_(fd), file_(std::move(file)) {}
  int fd_;
  std::string file_;
};

// Where the device and port lock files live: $LICD_RUNTIME_DIR, else systemd's
// $RUNTIME_DIRECTORY (RuntimeDirectory=licd: /run/licd), else /run/licd when it exists, else /tmp.
std::string runtime_lock_directory();

struct ClaimedResource {
  std::string lock_file;
  std::string what;  // for the message: "the IMU device /dev/ttyUSB0"
};
// The resources a configuration uses: the status socket (lock SOCKET.lock beside it) always;
// live, also the IMU device (its resolved path: /dev/xsens and /dev/ttyUSB0 are one device) and
// the LiDAR data and position ports (lock files in `runtime_dir`).
std::vector<ClaimedResource> resources_of(const DaemonConfig& config, bool live, const std::string& runtime_dir);

// Claims every resource, or none: throws std::runtime_error with the first refusal.
std::vector<std::unique_ptr<ResourceLock>> claim_instance(const DaemonConfig& config, bool live);

}  // namespace licd::daemon
