#pragma once
// Real-time helpers for the daemon's threads. Each returns an empty string on success or a
// clear error saying what was refused and how to permit it; none of them aborts.
#include <string>
#include <vector>

#include "licd/daemon/daemon_config.hpp"

namespace licd::daemon {

// SCHED_FIFO at priority 1..99 for the calling thread.
std::string set_thread_fifo(int priority);
// Pins the calling thread to these CPUs.
std::string set_thread_affinity(const std::vector<int>& cpus);
// mlockall(MCL_CURRENT | MCL_FUTURE).
std::string lock_all_memory();
// Both of the above from the configuration (priority 0 / no cpus: nothing done). Errors joined.
std::string apply_thread_realtime(const std::string& thread_name, const ThreadRealtime& config);
// The same, a refusal logged as a warning (the thread runs on with normal scheduling).
void apply_thread_realtime_or_warn(const std::string& thread_name, const ThreadRealtime& config);

}  // namespace licd::daemon
