#pragma once
// The stage health table as JSON (summary.json of `divnav demo`, `divnav eval --transport dds`).
#include <nlohmann/json.hpp>
#include <vector>

#include "divnav/runtime/health_table.hpp"

namespace divnav::cli {

/// One object per row: process, stage, period_ms, ticks, overruns, skipped, dropped, lost,
/// rejected, stale, deadline_missed, tick_p50_ms, tick_p99_ms, age_p50_ms, age_p99_ms, age_count.
nlohmann::json healthToJson(const std::vector<runtime::HealthRow>& rows);

}  // namespace divnav::cli
