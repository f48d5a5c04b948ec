#include "licd/daemon/realtime.hpp"

#include "licd/daemon/log.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace licd::daemon {

std::string set_thread_fifo(int priority) {
  const int lo = sched_get_priority_min(SCHED_FIFO);
  const int hi = sched_get_priority_max(SCHED_FIFO);
  if (priority < lo || priority > hi) {
    return "SCHED_FIFO priority " + std::to_string(priority) + " out of range " + std::to_string(lo) + ".." +
           std::to_string(hi);
  }
  sched_param param{};
  param.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (rc == 0) return {};
  std::string text = "SCHED_FIFO priority " + std::to_string(priority) + " refused: " + std::strerror(rc);
  if (rc == EPERM) {
    text += " (needs CAP_SYS_NICE: AmbientCapabilities=CAP_SYS_NICE in licd.service, or LimitRTPRIO)";
  }
  return text;
}

std::string set_thread_affinity(const std::vector<int>& cpus) {
  if (cpus.empty()) return "CPU affinity: empty CPU list";
  cpu_set_t set;
  CPU_ZERO(&set);
  const long online = sysconf(_SC_NPROCESSORS_CONF);
  for (int cpu : cpus) {
    if (cpu < 0 || cpu >= CPU_SETSIZE || cpu >= online) {
      return "CPU affinity: CPU " + std::to_string(cpu) + " does not exist (this machine has " +
             std::to_string(online) + ")";
    }
    CPU_SET(cpu, &set);
  }
  const int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  if (rc == 0) return {};
  return std::string("CPU affinity refused: ") + std::strerror(rc) +
         (rc == EINVAL ? " (CPUs outside this process's allowed set, e.g. a cgroup cpuset)" : "");
}

std::string lock_all_memory() {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) return {};
  const int e = errno;
  std::string text = std::string("mlockall refused: ") + std::strerror(e);
  if (e == EPERM || e == ENOMEM) text += " (needs CAP_IPC_LOCK or a larger LimitMEMLOCK)";
  return text;
}

std::string apply_thread_realtime(const std::string& thread_name, const ThreadRealtime& config) {
  std::string errors;
  auto add = [&](const std::string& e) {
    if (e.empty()) return;
    if (!errors.empty()) errors.append("; ");
    errors.append(thread_name).append(": ").append(e);
  };
  if (!config.cpus.empty()) add(set_thread_affinity(config.cpus));
  if (config.priority > 0) add(set_thread_fifo(config.priority));
  return errors;
}

void apply_thread_realtime_or_warn(const std::string& thread_name, const ThreadRealtime& config) {
  const std::string error = apply_thread_realtime(thread_name, config);
  if (!error.empty()) log_line(LogPriority::kWarning, error);
}

}  // namespace licd::daemon
