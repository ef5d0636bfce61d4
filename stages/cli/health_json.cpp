#include "health_json.hpp"

namespace divnav::cli {

nlohmann::json healthToJson(const std::vector<runtime::HealthRow>& rows) {
  nlohmann::json out = nlohmann::json::array();
  for (const runtime::HealthRow& r : rows) {
    const runtime::StageHealthSnapshot& h = r.health;
    out.push_back({{"process", r.process},
                   {"stage", r.stage},
                   {"period_ms", h.period_ns * 1e-6},
                   {"ticks", h.ticks},
                   {"overruns", h.overruns},
                   {"skipped", h.skipped},
                   {"dropped", h.dropped},
                   {"lost", h.lost},
                   {"rejected", h.rejected},
                   {"stale", h.stale},
                   {"deadline_missed", h.deadline_missed},
                   {"tick_p50_ms", h.tick_p50_ns * 1e-6},
                   {"tick_p99_ms", h.tick_p99_ns * 1e-6},
                   {"age_count", h.age_count},
                   {"age_p50_ms", h.age_p50_ns * 1e-6},
                   {"age_p99_ms", h.age_p99_ns * 1e-6}});
  }
  return out;
}

}  // namespace divnav::cli
