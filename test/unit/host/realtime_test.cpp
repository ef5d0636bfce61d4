#include "divnav/host/realtime.hpp"

#include <gtest/gtest.h>
#include <sched.h>

namespace divnav::host {
namespace {

TEST(Realtime, ParsesTheRtMapAndRejectsBadValues) {
  auto o = parseRealtimeOptions(YAML::Load("{mlockall: true, priority: 10, cpus: [0, 1]}"), "rt");
  ASSERT_TRUE(o.hasValue());
  EXPECT_TRUE(o->mlockall);
  EXPECT_EQ(o->priority, 10);
  EXPECT_EQ(o->cpus, (std::vector<int>{0, 1}));
  EXPECT_TRUE(o->any());
  EXPECT_FALSE(parseRealtimeOptions(YAML::Node(), "rt")->any());
  EXPECT_EQ(parseRealtimeOptions(YAML::Load("{priority: 100}"), "rt").status().code(),
            ErrorCode::kInvalidArgument);
  EXPECT_EQ(parseRealtimeOptions(YAML::Load("{cpus: 3}"), "rt").status().code(),
            ErrorCode::kInvalidArgument);
  EXPECT_EQ(parseRealtimeOptions(YAML::Load("{cpus: [x]}"), "rt").status().code(),
            ErrorCode::kInvalidArgument);
  const auto unknown = parseRealtimeOptions(YAML::Load("{realtime: true}"), "rt");
  EXPECT_FALSE(unknown.hasValue());
  EXPECT_NE(unknown.status().message().find("realtime"), std::string::npos);
}

TEST(Realtime, EverySettingIsReportedAppliedOrNotPermittedNeverFatal) {
  // Affinity to the CPUs the process already has, and the malloc settings (except under a
  // sanitizer, whose runtime owns malloc), are always possible;
  // SCHED_FIFO depends on privileges: either outcome is reported, neither stops the process.
  cpu_set_t mine;
  ASSERT_EQ(sched_getaffinity(0, sizeof(mine), &mine), 0);
  RealtimeOptions o;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &mine)) o.cpus.push_back(c);
  }
  o.malloc_keep = true;
  o.priority = 1;
  sched_param before{};
  const int policy_before = sched_getscheduler(0);
  ASSERT_EQ(sched_getparam(0, &before), 0);
  const RealtimeReport r = applyRealtime(o);
  ASSERT_EQ(r.lines.size(), 3u);
  EXPECT_EQ(r.applied + r.refused, 3);
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  // The sanitizer runtimes own malloc and refuse mallopt: reported, not fatal.
  EXPECT_NE(r.lines[0].find("malloc_keep: not permitted"), std::string::npos) << r.lines[0];
#else
  EXPECT_NE(r.lines[0].find("malloc_keep: applied"), std::string::npos) << r.lines[0];
#endif
  EXPECT_NE(r.lines[1].find("cpus: applied"), std::string::npos) << r.lines[1];
  EXPECT_NE(r.lines[2].find("SCHED_FIFO priority 1"), std::string::npos) << r.lines[2];
  (void)sched_setscheduler(0, policy_before, &before);  // leave the test process as it was
  // A CPU the machine does not have is refused, and reported.
  RealtimeOptions bad;
  bad.cpus = {CPU_SETSIZE - 1};
  const RealtimeReport rb = applyRealtime(bad);
  EXPECT_EQ(rb.refused, 1);
  EXPECT_NE(rb.lines[0].find("not permitted"), std::string::npos) << rb.lines[0];
}

}  // namespace
}  // namespace divnav::host
