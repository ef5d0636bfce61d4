#pragma once
/// @file host_clock.hpp
/// Stamps that mean the same on every host. A message's source stamp is CLOCK_MONOTONIC, which
/// is per host. When a process first sends an observation-derived message over DDS, the bridge
/// adds its host's id and the stamp on CLOCK_REALTIME (shared across hosts that chrony or PTP
/// keep in step, as ROS 2 robots assume). A stage on another host then takes the input's age
/// from the shared clock; on the same host it keeps the exact monotonic one. The monotonic clock
/// stays the one for local scheduling.

#include <cstdint>
#include <string_view>

namespace divnav::runtime {

/// This process's host: FNV-1a of its name (the layout's host name, else gethostname). 0 (the
/// default, lockstep and tests) means "not on a network": no stamp is marked with a host.
void setLocalHost(std::string_view name) noexcept;
std::uint64_t localHostId() noexcept;
/// The id of a host name (never 0).
std::uint64_t hostIdOf(std::string_view name) noexcept;

/// CLOCK_REALTIME in nanoseconds.
std::int64_t wallNowNs() noexcept;
/// A CLOCK_MONOTONIC stamp of this host on CLOCK_REALTIME (the two clocks' offset now).
std::int64_t monotonicToWallNs(std::int64_t monotonic_ns) noexcept;

}  // namespace divnav::runtime
