#include "licd/daemon/instance_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace licd::daemon {
namespace {

// The pid the holder wrote into the lock file, or "" when unreadable.
std::string holder_pid(int fd) {
  char buffer[32] = {};
  const ssize_t n = ::pread(fd, buffer, sizeof buffer - 1, 0);
  if (n <= 0) return {};
  std::string text(buffer, static_cast<std::size_t>(n));
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text.find_first_not_of("0123456789") == std::string::npos ? text : std::string();
}

// "/dev/ttyUSB0" -> "dev-ttyUSB0": a file name for a path.
std::string file_name_for(const std::string& path) {
  std::string out;
  for (const char c : path) out.push_back(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' ? c : '-');
  while (!out.empty() && out.front() == '-') out.erase(out.begin());
  return out;
}

}  // namespace

std::unique_ptr<ResourceLock> ResourceLock::acquire(const std::string& lock_file, const std::string& what,
                                                    std::string& error) {
  const int fd = ::open(lock_file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd < 0) {
    error = "cannot create the lock file " + lock_file + " for " + what + ": " + std::strerror(errno);
    return nullptr;
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    const std::string pid = holder_pid(fd);
    ::close(fd);
    if (err == EWOULDBLOCK) {
      error = what + " is in use by " + (pid.empty() ? std::string("another licd") : "licd pid " + pid) +
              " (lock " + lock_file + ")";
    } else {
      error = "cannot lock " + lock_file + " for " + what + ": " + std::strerror(err);
    }
    return nullptr;
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    // The lock holds without the pid; a refused instance then says "another licd".
  }
  return std::unique_ptr<ResourceLock>(new ResourceLock(fd, lock_file));
}

ResourceLock::~ResourceLock() {
  // The file stays (unlinking it would race with an instance that just opened it); the lock
  // goes with the descriptor.
  ::close(fd_);
}

std::string runtime_lock_directory() {
  for (const char* name : {"LICD_RUNTIME_DIR", "RUNTIME_DIRECTORY"}) {
    const char* value = std::getenv(name);
    if (value == nullptr || *value == '\0') continue;
    std::string dir(value);
    return dir.substr(0, dir.find(':'));  // RUNTIME_DIRECTORY may list several
  }
  std::error_code ec;
  return std::filesystem::is_directory("/run/licd", ec) ? "/run/licd" : "/tmp";
}

std::vector<ClaimedResource> resources_of(const DaemonConfig& c, bool live, const std::string& runtime_dir) {
  std::vector<ClaimedResource> out;
  out.push_back({c.status_socket + ".lock", "the status socket " + c.status_socket});
  if (!live) return out;
  const std::filesystem::path dir(runtime_dir);
  if (c.imu.enabled) {
    std::error_code ec;
    const auto resolved = std::filesystem::weakly_canonical(c.imu.device, ec);
    const std::string device = ec ? c.imu.device : resolved.string();
    out.push_back({(dir / ("licd-imu-" + file_name_for(device) + ".lock")).string(), "the IMU device " + device});
  }
  if (c.lidar.enabled) {
    for (const std::uint16_t port : {c.lidar.data_port, c.lidar.position_port}) {
      out.push_back({(dir / ("licd-udp-" + std::to_string(port) + ".lock")).string(),
                     "the LiDAR UDP port " + std::to_string(port)});
    }
  }
  return out;
}

std::vector<std::unique_ptr<ResourceLock>> claim_instance(const DaemonConfig& config, bool live) {
  std::vector<std::unique_ptr<ResourceLock>> locks;
  for (const ClaimedResource& r : resources_of(config, live, runtime_lock_directory())) {
    std::string error;
    auto lock = ResourceLock::acquire(r.lock_file, r.what, error);
    if (!lock) throw std::runtime_error(error + "; refusing to start a second instance");
    locks.push_back(std::move(lock));
  }
  return locks;
}

}  // namespace licd::daemon
