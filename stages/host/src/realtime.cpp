#include "divnav/host/realtime.hpp"

#include <malloc.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "divnav/graph/stage_registry.hpp"

namespace divnav::host {

Expected<RealtimeOptions> parseRealtimeOptions(const YAML::Node& node, const std::string& where) {
  RealtimeOptions o;
  if (!node || node.IsNull()) return o;
  graph::ConfigFields f(node, where);
  for (Status s : {f.get("mlockall", o.mlockall), f.get("priority", o.priority),
                   f.get("malloc_keep", o.malloc_keep)}) {
    if (!s) return s;
  }
  (void)f.child("cpus");  // a list, read below
  if (Status s = f.finish(); !s) return s;
  if (o.priority < 0 || o.priority > 99) {
    return Status(ErrorCode::kInvalidArgument, where + ": priority must be 0..99 (0: unchanged)");
  }
  if (const YAML::Node cpus = node["cpus"]) {
    if (!cpus.IsSequence()) {
      return Status(ErrorCode::kInvalidArgument, where + ": cpus must be a list of CPU numbers");
    }
    for (const YAML::Node& c : cpus) {
      int cpu = -1;
      try {
        cpu = c.as<int>();
      } catch (const YAML::Exception&) {
        cpu = -1;
      }
      if (cpu < 0 || cpu >= CPU_SETSIZE) {
        return Status(ErrorCode::kInvalidArgument,
                      where + ": cpus: '" + c.Scalar() + "' is not a CPU number");
      }
      o.cpus.push_back(cpu);
    }
  }
  return o;
}

RealtimeReport applyRealtime(const RealtimeOptions& o) {
  RealtimeReport r;
  auto note = [&](bool ok, const std::string& what) {
    r.lines.push_back(
        what + (ok ? ": applied" : std::string(": not permitted (") + std::strerror(errno) + ")"));
    (ok ? r.applied : r.refused) += 1;
  };
  if (o.malloc_keep) {
    // Big sample buffers stay on the heap and freed memory is kept (no mmap/munmap per sample).
    const bool ok = mallopt(M_MMAP_THRESHOLD, kMallocKeepMmapThresholdBytes) == 1 &&
                    mallopt(M_TRIM_THRESHOLD, kMallocKeepTrimThresholdBytes) == 1;
    if (!ok) errno = EINVAL;
    note(ok, "malloc_keep");
  }
  if (!o.cpus.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    for (int c : o.cpus) CPU_SET(c, &set);
    note(sched_setaffinity(0, sizeof(set), &set) == 0, "cpus");
  }
  if (o.priority > 0) {
    sched_param p{};
    p.sched_priority = o.priority;
    note(sched_setscheduler(0, SCHED_FIFO, &p) == 0,
         "SCHED_FIFO priority " + std::to_string(o.priority));
  }
  if (o.mlockall) note(mlockall(MCL_CURRENT | MCL_FUTURE) == 0, "mlockall");
  return r;
}

}  // namespace divnav::host
