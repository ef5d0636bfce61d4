#pragma once
/// @file realtime.hpp
/// Real-time settings of a process, from the `rt:` map of its config (process_host.hpp):
///
///   rt:
///     mlockall: true     # lock current and future pages in RAM (no page faults in a tick)
///     priority: 10       # SCHED_FIFO priority 1..99 for the process's threads (0: leave as is)
///     cpus: [1]          # CPU affinity (empty: leave as is)
///     malloc_keep: true  # glibc keeps freed memory and big blocks (no mmap/trim churn for the
///                        # multi-MB sample buffers; dds-notes.md sec. 4)
///
/// Applied at the start of the process, before any stage or DDS thread exists, so every thread
/// inherits them. A setting the system does not permit (no CAP_SYS_NICE, RLIMIT_MEMLOCK too low,
/// a CPU that does not exist) is reported and skipped, never fatal.

#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "divnav/core/status.hpp"

namespace divnav::host {

/// What `malloc_keep` sets (mallopt): blocks below this come from the heap, not from mmap...
inline constexpr int kMallocKeepMmapThresholdBytes = 64 << 20;
/// ... and freed memory at the top of the heap is returned to the system only above this.
inline constexpr int kMallocKeepTrimThresholdBytes = 256 << 20;

struct RealtimeOptions {
  bool mlockall = false;
  int priority = 0;
  std::vector<int> cpus;
  bool malloc_keep = false;

  bool any() const noexcept { return mlockall || priority > 0 || !cpus.empty() || malloc_keep; }
};

/// Parses the `rt:` map (null: all off). Unknown keys and bad values are errors.
Expected<RealtimeOptions> parseRealtimeOptions(const YAML::Node& node, const std::string& where);

/// What happened to each requested setting: "mlockall: applied", "SCHED_FIFO 10: not permitted
/// (Operation not permitted)", ...
struct RealtimeReport {
  std::vector<std::string> lines;
  int applied = 0;
  int refused = 0;
};

/// Applies the settings to the calling process (call before creating threads).
RealtimeReport applyRealtime(const RealtimeOptions& options);

}  // namespace divnav::host
