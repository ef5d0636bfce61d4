#include "divnav/runtime/health_table.hpp"

#include <cstdio>

namespace divnav::runtime {

namespace {
std::string ms(std::int64_t ns) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.1f", static_cast<double>(ns) * 1e-6);
  return b;
}
}  // namespace

std::string formatHealthTable(const std::vector<HealthRow>& rows) {
  std::string out;
  char line[320];
  std::snprintf(line, sizeof(line), "%-22s %-12s %7s %8s %7s %7s %6s %8s %6s %8s %15s %15s\n",
                "stage", "process", "ticks", "overruns", "skipped", "dropped", "lost", "rejected",
                "stale", "deadline", "tick p50/p99 ms", "age p50/p99 ms");
  out += line;
  for (const HealthRow& r : rows) {
    const StageHealthSnapshot& h = r.health;
    const std::string tick = ms(h.tick_p50_ns) + "/" + ms(h.tick_p99_ns);
    const std::string age = h.age_count > 0 ? ms(h.age_p50_ns) + "/" + ms(h.age_p99_ns) : "-";
    std::snprintf(
        line, sizeof(line),
        "%-22s %-12s %7llu %8llu %7llu %7llu %6llu %8llu %6llu %8llu %15s %15s\n", r.stage.c_str(),
        r.process.empty() ? "-" : r.process.c_str(), static_cast<unsigned long long>(h.ticks),
        static_cast<unsigned long long>(h.overruns), static_cast<unsigned long long>(h.skipped),
        static_cast<unsigned long long>(h.dropped), static_cast<unsigned long long>(h.lost),
        static_cast<unsigned long long>(h.rejected), static_cast<unsigned long long>(h.stale),
        static_cast<unsigned long long>(h.deadline_missed), tick.c_str(), age.c_str());
    out += line;
  }
  return out;
}

std::vector<std::string> healthWarnings(const std::vector<HealthRow>& rows) {
  std::vector<std::string> out;
  for (const HealthRow& r : rows) {
    const StageHealthSnapshot& h = r.health;
    if (h.ticks == 0) continue;
    const double share = static_cast<double>(h.overruns) / static_cast<double>(h.ticks);
    if (share <= kOverrunWarnShare) continue;
    char line[256];
    std::snprintf(line, sizeof(line),
                  "warning: stage '%s'%s%s%s overran its %.0f ms period on %llu of %llu ticks "
                  "(%.1f %%)",
                  r.stage.c_str(), r.process.empty() ? "" : " (process ", r.process.c_str(),
                  r.process.empty() ? "" : ")", static_cast<double>(h.period_ns) * 1e-6,
                  static_cast<unsigned long long>(h.overruns),
                  static_cast<unsigned long long>(h.ticks), 100.0 * share);
    out.emplace_back(line);
  }
  return out;
}

}  // namespace divnav::runtime
