// Stage::noteInputAge: a frame's age is taken on the monotonic clock of its own host and on
// the shared clock (CLOCK_REALTIME) when the frame came from another host.
#include "divnav/dataflow/stage.hpp"

#include <gtest/gtest.h>

#include "divnav/runtime/host_clock.hpp"

namespace divnav::dataflow {
namespace {

class AgeStage final : public Stage {
 public:
  AgeStage() : Stage("age") { setMaxInputAgeNs(1'000'000'000); }
  Status connect(Bus&) override { return Status::ok(); }
  void tick(const TickContext&) override {}
  bool age(const MsgHeader& h, std::int64_t now_ns) { return noteInputAge(h, now_ns, "input"); }
};

TEST(StageInputAge, FromAnotherHostTheSharedClockFromThisHostTheMonotonicOne) {
  runtime::setLocalHost("robot");
  AgeStage s;
  MsgHeader h;
  h.source_stamp_ns = 5'000'000'000;  // another host's monotonic time: meaningless here
  h.source_host = runtime::hostIdOf("offboard");
  h.source_wall_ns = runtime::wallNowNs() - 100'000'000;    // 0.1 s ago on the shared clock
  EXPECT_TRUE(s.age(h, 900'000'000'000));                   // the monotonic difference is 895 s
  h.source_wall_ns = runtime::wallNowNs() - 3'000'000'000;  // 3 s ago: stale
  EXPECT_FALSE(s.age(h, 5'100'000'000));
  // The same host: the monotonic stamps, exactly.
  h.source_host = runtime::hostIdOf("robot");
  EXPECT_TRUE(s.age(h, 5'500'000'000));
  EXPECT_FALSE(s.age(h, 7'000'000'000));
  // Not marked (lockstep, in one process): the monotonic stamps.
  h.source_host = 0;
  EXPECT_TRUE(s.age(h, 5'500'000'000));
  EXPECT_EQ(s.health().snapshot().stale, 2u);
  runtime::setLocalHost("");
}

}  // namespace
}  // namespace divnav::dataflow
