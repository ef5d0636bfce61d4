// Each LVLM fault scenario of `divnav faults` passes at 4 Hz: the decompose stage falls back to
// the rule-based decomposition in time, refuses injected replies and keeps ticking.
#include <gtest/gtest.h>

#include <iostream>
#include <set>
#include <sstream>

#include "faults.hpp"

namespace divnav::cli {
namespace {

std::string describe(const FaultScenarioResult& r) {
  std::ostringstream s;
  s << r.scenario << " (" << r.family << "): ran " << r.ran << ", skipped '" << r.skipped
    << "', period " << r.period_ms << " ms, detection " << r.detection_ms << " ms ("
    << r.detected_by << "), recovery " << r.recovery_ms << " ms, rejected " << r.rejected << "\n";
  for (const auto& f : r.failed) s << "  FAILED: " << f << "\n";
  for (const auto& n : r.notes) s << "  note: " << n << "\n";
  return s.str();
}

TEST(LvlmFaults, ListsFiveScenarios) {
  const auto list = lvlmFaultScenarios();
  std::set<std::string> names;
  for (const auto& s : list) {
    EXPECT_EQ(s.family, "lvlm");
    EXPECT_FALSE(s.description.empty());
    names.insert(s.name);
  }
  EXPECT_EQ(names, (std::set<std::string>{"lvlm-timeout", "lvlm-http-500", "lvlm-garbage",
                                          "lvlm-injection", "lvlm-dead"}));
}

TEST(LvlmFaults, UnknownScenarioDoesNotRun) {
  FaultRunOptions options;
  const FaultScenarioResult r = runLvlmFaultScenario("lvlm-nonsense", options);
  EXPECT_FALSE(r.ran);
  EXPECT_FALSE(r.skipped.empty());
  EXPECT_FALSE(r.pass());
}

class LvlmFaultScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(LvlmFaultScenario, FallsBackToTheRules) {
  FaultRunOptions options;
  options.period_ms = 250.0;
  options.progress = false;
  const FaultScenarioResult r = runLvlmFaultScenario(GetParam(), options);
  std::cout << describe(r);
  EXPECT_TRUE(r.pass()) << describe(r);
  EXPECT_EQ(r.scenario, GetParam());
  EXPECT_EQ(r.family, "lvlm");
  EXPECT_GE(r.recovery_ms, 0.0) << describe(r);
  EXPECT_EQ(r.rejected, 0u) << describe(r);
}

INSTANTIATE_TEST_SUITE_P(All, LvlmFaultScenario,
                         ::testing::Values("lvlm-timeout", "lvlm-http-500", "lvlm-garbage",
                                           "lvlm-injection", "lvlm-dead"),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                           std::string n = p.param;
                           for (char& c : n) {
                             if (c == '-') c = '_';
                           }
                           return n;
                         });

}  // namespace
}  // namespace divnav::cli
