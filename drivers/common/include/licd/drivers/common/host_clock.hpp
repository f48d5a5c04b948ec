#pragma once
// The host time base: CLOCK_MONOTONIC in nanoseconds. See docs/time-model.md.
// The one place licd reads a clock as int64 nanoseconds (clock_gettime). The wall clock is read
// only to put UTC into outputs and files that outside tools read (pcap times are absolute by
// convention) and to carry the kernel's CLOCK_REALTIME receive stamps onto the monotonic base;
// it never computes host time.
#include <cstdint>

namespace licd {

// Host CLOCK_MONOTONIC now, in ns. Never steps when the wall clock is set.
std::int64_t host_monotonic_ns();

// Host CLOCK_REALTIME now, in ns since the Unix epoch (UTC). Steps when the wall clock is set.
std::int64_t host_realtime_ns();

// CLOCK_REALTIME minus CLOCK_MONOTONIC now, in ns (sampled so that the pair is tight).
// Used once per recording to write absolute pcap times; never used to compute host time.
std::int64_t realtime_minus_monotonic_ns();

}  // namespace licd
