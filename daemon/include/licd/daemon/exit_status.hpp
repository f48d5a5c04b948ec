#pragma once
// licd's exit statuses (docs/licd.md, "Exit status"). systemd/licd.service names
// kExitConfigError in RestartPreventExitStatus=: a configuration that does not load will not load
// on the next start either, so the service stops instead of restarting in a loop.
#include <sysexits.h>

namespace licd::daemon {

inline constexpr int kExitOk = 0;
// Any failure at run time (a socket that cannot be bound, a recording that cannot be read):
// Restart=on-failure tries again, the cause may be gone.
inline constexpr int kExitFailure = 1;
// The command line is malformed (CLI11's own codes, 100-115, are mapped onto this).
inline constexpr int kExitUsage = EX_USAGE;         // 64
// The configuration file (or a file it names) is unreadable or invalid; also from
// `licd check-config FILE`.
inline constexpr int kExitConfigError = EX_CONFIG;  // 78

}  // namespace licd::daemon
