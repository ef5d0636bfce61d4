#include "divnav/runtime/health_table.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace divnav::runtime {
namespace {

TEST(HealthTable, OneLinePerStageAndAWarningAboveFivePercentOverruns) {
  HealthRow ok{"p1", "integrate", {}};
  ok.health.period_ns = 625'000'000;
  ok.health.ticks = 100;
  ok.health.overruns = 5;  // exactly 5 %: no warning
  ok.health.tick_p50_ns = 12'300'000;
  ok.health.tick_p99_ns = 40'000'000;
  HealthRow slow{"p2", "update", {}};
  slow.health.period_ns = 625'000'000;
  slow.health.ticks = 100;
  slow.health.overruns = 6;
  slow.health.age_count = 3;
  slow.health.age_p50_ns = 50'000'000;
  slow.health.age_p99_ns = 90'000'000;
  const std::string table = formatHealthTable({ok, slow});
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 3);  // header + 2 rows
  EXPECT_NE(table.find("12.3/40.0"), std::string::npos) << table;
  EXPECT_NE(table.find("50.0/90.0"), std::string::npos) << table;
  const auto warnings = healthWarnings({ok, slow});
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("'update'"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("6 of 100"), std::string::npos) << warnings[0];
}

}  // namespace
}  // namespace divnav::runtime
