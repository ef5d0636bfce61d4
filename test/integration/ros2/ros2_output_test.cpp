// The ros2_out and ros2_instructions stages (stages/ros2/output_stage.hpp, instruction_stage.hpp)
// in the test's own loopback DDS domain: local messages published on a dataflow::Bus come out on
// the ROS 2 topics (rt/..., the Jazzy types) with the values worked out by hand (occupancy grids,
// path, markers, status JSON, cmd_vel); a std_msgs/String becomes an InstructionMsg. Malformed
// input is refused, counted, and publishes nothing.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "dds_test_support.hpp"
#include "divnav/dataflow/bus.hpp"
#include "divnav/dds/qos.hpp"
#include "divnav/dds/writer.hpp"
#include "divnav/host/process_host.hpp"
#include "divnav/ros2/ingest_stage.hpp"
#include "divnav/ros2/instruction_stage.hpp"
#include "divnav/ros2/output_stage.hpp"
#include "divnav/runtime/clock.hpp"
#include "divnav/runtime/host_clock.hpp"

namespace divnav::ros2 {
namespace {

using dataflow::Delivery;
using dds::testing::joinTestDomain;
namespace topics = dataflow::topics;

constexpr std::int64_t kWaitMs = 10'000;

/// A reader of one ROS 2 output; latched: transient-local (the maps), else volatile.
template <typename T>
struct RosReader {
  dds::Topic<T> topic;
  dds::Reader<T> reader;
  dds::Sample<T> sample;
  dds_sample_info_t info{};

  static RosReader make(const dds::Participant& p, const std::string& name, bool latched) {
    RosReader r;
    auto t = dds::Topic<T>::create(p, name);
    EXPECT_TRUE(t) << t.status().toString();
    r.topic = std::move(*t);
    dds::QosBuilder qos = dds::QosBuilder().reliable().keepLast(16);
    if (latched) {
      qos.transientLocal(1);
    } else {
      qos.volatileDurability();
    }
    auto rd = dds::Reader<T>::create(p, r.topic, qos.get());
    EXPECT_TRUE(rd) << rd.status().toString();
    r.reader = std::move(*rd);
    return r;
  }
  bool matched() const {
    return dds::testing::waitFor(
        [&] {
          auto s = reader.subscriptionMatched();
          return s && s->current_count > 0;
        },
        kWaitMs);
  }
  /// The next sample, waiting up to kWaitMs for it.
  const T* next(const dds::Participant& p) {
    if (!dds::testing::waitForData(p, reader, kWaitMs)) return nullptr;
    auto got = reader.takeNext(sample, info);
    return got && *got ? &sample.get() : nullptr;
  }
  /// How many samples are waiting (taken and dropped).
  int drain() {
    int n = 0;
    for (;;) {
      auto got = reader.takeNext(sample, info);
      if (!got || !*got) return n;
      ++n;
    }
  }
};

std::string str(const char* s) { return s != nullptr ? s : "<null>"; }

std::int64_t stampNsOf(const std_msgs_msg_dds__Header_& h) { return stampNs(h.stamp); }

/// ros2_out on a bus whose every input the test publishes.
struct OutputRig {
  dds::testing::TestDomain dom;
  graph::StageRegistry registry;
  std::unique_ptr<dataflow::Stage> made;
  OutputStage* stage = nullptr;
  dataflow::Bus bus;
  dataflow::Publisher<dataflow::LayersMsg> layers;
  dataflow::Publisher<dataflow::MapWindowMsg> windows;
  dataflow::Publisher<dataflow::PathMsg> path;
  dataflow::Publisher<dataflow::CandidatesMsg> candidates;
  dataflow::Publisher<dataflow::MissionStatusMsg> status;
  dataflow::Publisher<dataflow::PoseMsg> pose;
  dataflow::Publisher<dataflow::ActionMsg> action;

  ::testing::AssertionResult setUp(const std::string& yaml) {
    auto d = joinTestDomain();
    if (!d) return ::testing::AssertionFailure() << d.status().toString();
    dom = std::move(*d);
    if (!registerRos2Stages(registry)) return ::testing::AssertionFailure() << "registry";
    auto m = registry.create("ros2_out", YAML::Load(yaml));
    if (!m) return ::testing::AssertionFailure() << m.status().toString();
    made = std::move(*m);
    stage = dynamic_cast<OutputStage*>(made.get());
    if (stage == nullptr) return ::testing::AssertionFailure() << "not an OutputStage";
    for (Status s : {bus.advertise(layers, topics::kLayers, "test"),
                     bus.advertise(windows, topics::kCombined, "test"),
                     bus.advertise(path, topics::kPath, "test"),
                     bus.advertise(candidates, topics::kCandidates, "test"),
                     bus.advertise(status, topics::kMissionStatus, "test"),
                     bus.advertise(pose, topics::kPose, "test"),
                     bus.advertise(action, topics::kAction, "test"),
                     dataflow::connectStage(*stage, bus), stage->useParticipant(dom.participant)}) {
      if (!s) return ::testing::AssertionFailure() << s.toString();
    }
    bus.freeze();
    if (Status s = stage->start(); !s) return ::testing::AssertionFailure() << s.toString();
    return ::testing::AssertionSuccess();
  }
  void tick(std::int64_t now_ns = runtime::monotonicNowNs()) { stage->tick({0, now_ns, 0, true}); }
  std::uint64_t rejected() const { return stage->health().snapshot().rejected; }
  const dds::Participant& p() const { return dom.participant; }

  /// A size_x x size_y layers message (cell 0.5 m) with the given navigable and observed cells.
  void publishLayers(int size_x, int size_y, std::vector<std::uint8_t> navigable,
                     std::vector<std::uint8_t> observed) {
    auto m = layers.loan();
    ASSERT_TRUE(m);
    m->cell_size_m = 0.5;
    m->layers.size_x = size_x;
    m->layers.size_y = size_y;
    m->layers.navigable = std::move(navigable);
    m->layers.observed = std::move(observed);
    m->layers.occupied.assign(m->layers.observed.size(), 0);
    layers.publish(std::move(m));
  }
  void publishWindow(std::uint64_t query_id, dataflow::CellWindow w, std::vector<float> values,
                     int grid_x = 3, int grid_y = 2) {
    auto m = windows.loan();
    ASSERT_TRUE(m);
    m->query_id = query_id;
    m->grid_size_x = grid_x;
    m->grid_size_y = grid_y;
    m->window = w;
    m->layers = 1;
    m->full = w.size_x == grid_x && w.size_y == grid_y;
    m->values = std::move(values);
    windows.publish(std::move(m));
  }
  void publishPath(std::uint64_t query_id, std::vector<nav::Waypoint> waypoints) {
    auto m = path.loan();
    ASSERT_TRUE(m);
    m->query_id = query_id;
    m->has_goal = !waypoints.empty();
    if (m->has_goal) m->goal = waypoints.back();
    m->waypoints = std::move(waypoints);
    path.publish(std::move(m));
  }
};

TEST(Ros2Output, LayersBecomeANavigableOccupancyGrid) {
  OutputRig rig;
  ASSERT_TRUE(
      rig.setUp("{frame_id: map, navigable: /nav, s_comb: '', path: '', cmd_vel: '',"
                " candidates: '', status: ''}"));
  auto grid = RosReader<nav_msgs_msg_dds__OccupancyGrid_>::make(rig.p(), "rt/nav", true);
  ASSERT_TRUE(grid.matched());
  // 3 x 2 cells: (2, 0) is not navigable, (1, 0) and (2, 1) never observed.
  rig.publishLayers(3, 2, {1, 1, 0, 1, 1, 1}, {1, 0, 1, 1, 1, 0});
  const std::int64_t before = runtime::wallNowNs();
  rig.tick();
  const std::int64_t after = runtime::wallNowNs();
  const auto* g = grid.next(rig.p());
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(str(g->header.frame_id), "map");
  EXPECT_GE(stampNsOf(g->header), before - 1000);  // ROS time: CLOCK_REALTIME at the tick
  EXPECT_LE(stampNsOf(g->header), after + 1000);
  EXPECT_EQ(g->info.width, 3u);
  EXPECT_EQ(g->info.height, 2u);
  EXPECT_FLOAT_EQ(g->info.resolution, 0.5f);
  // Cell (ix, iy) covers x from (ix - 3/2) * 0.5: the grid starts at x = -0.5, y = -0.5.
  EXPECT_DOUBLE_EQ(g->info.origin.position.x, -0.5);
  EXPECT_DOUBLE_EQ(g->info.origin.position.y, -0.5);
  EXPECT_DOUBLE_EQ(g->info.origin.orientation.w, 1.0);
  const auto data = dds::view(g->data);
  EXPECT_EQ(std::vector<std::int8_t>(data.begin(), data.end()),
            (std::vector<std::int8_t>{0, -1, 100, 0, 0, -1}));

  // Sizes that disagree: refused and counted; nothing goes out for it.
  const std::uint64_t rejected = rig.rejected();
  rig.publishLayers(3, 2, {1, 1, 1, 1, 1}, {1, 1, 1, 1, 1, 1});
  rig.tick();
  EXPECT_EQ(rig.rejected(), rejected + 1);
  rig.publishLayers(3, 2, {0, 0, 0, 0, 0, 0}, {1, 1, 1, 1, 1, 1});
  rig.tick();
  g = grid.next(rig.p());
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(dds::view(g->data)[0], 100) << "the next sample is the good message's";
  EXPECT_EQ(grid.drain(), 0);
}

TEST(Ros2Output, SCombWindowsBecomeAScaledOccupancyGrid) {
  OutputRig rig;
  ASSERT_TRUE(
      rig.setUp("{navigable: '', s_comb: /scomb, path: '', cmd_vel: '', candidates: '',"
                " status: ''}"));
  auto grid = RosReader<nav_msgs_msg_dds__OccupancyGrid_>::make(rig.p(), "rt/scomb", true);
  ASSERT_TRUE(grid.matched());
  auto values = [](const nav_msgs_msg_dds__OccupancyGrid_* g) {
    const auto d = dds::view(g->data);
    return std::vector<std::int8_t>(d.begin(), d.end());
  };
  // Before any layers the cell size is unknown: nothing yet.
  rig.publishWindow(1, {1, 0, 2, 2}, {0.25f, 0.5f, 1.2f, -0.3f});
  rig.tick();
  // Cell (0, 1) never observed.
  rig.publishLayers(3, 2, {1, 1, 1, 1, 1, 1}, {1, 1, 1, 0, 1, 1});
  rig.tick();
  const auto* g = grid.next(rig.p());
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(str(g->header.frame_id), "odom");
  EXPECT_EQ(g->info.width, 3u);
  EXPECT_EQ(g->info.height, 2u);
  EXPECT_FLOAT_EQ(g->info.resolution, 0.5f);
  EXPECT_DOUBLE_EQ(g->info.origin.position.x, -0.5);
  // Column 0 not covered by the window yet (-1); 0.25 -> 25, 0.5 -> 50, 1.2 clamped to 100,
  // -0.3 clamped to 0; (0, 1) unobserved.
  EXPECT_EQ(values(g), (std::vector<std::int8_t>{-1, 25, 50, -1, 100, 0}));
  EXPECT_EQ(grid.drain(), 0) << "one sample for the window and the layers together";

  // The full window of the same query covers the rest.
  rig.publishWindow(1, {0, 0, 3, 2}, {0.0f, 0.25f, 0.5f, 0.7f, 1.0f, 0.994f});
  rig.tick();
  g = grid.next(rig.p());
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(values(g), (std::vector<std::int8_t>{0, 25, 50, -1, 100, 99}));
  // A new query starts from nothing known.
  rig.publishWindow(2, {0, 0, 1, 1}, {0.9f});
  rig.tick();
  g = grid.next(rig.p());
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(values(g), (std::vector<std::int8_t>{90, -1, -1, -1, -1, -1}));

  // A window whose values do not fill it, one outside the grid, one of a grid too large:
  // refused, counted, not published.
  const std::uint64_t rejected = rig.rejected();
  rig.publishWindow(2, {0, 0, 2, 2}, {0.1f, 0.2f, 0.3f});
  rig.publishWindow(2, {2, 1, 2, 1}, {0.1f, 0.2f});
  rig.publishWindow(2, {0, 0, 1, 1}, {0.1f}, 5000, 2);  // a grid larger than any map
  rig.tick();
  EXPECT_EQ(rig.rejected(), rejected + 3);
  rig.publishWindow(2, {1, 0, 1, 1}, {0.5f});
  rig.tick();
  g = grid.next(rig.p());
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(values(g), (std::vector<std::int8_t>{90, 50, -1, -1, -1, -1}));
  EXPECT_EQ(grid.drain(), 0);
}

TEST(Ros2Output, APathBecomesPosesFacingTheNextWaypoint) {
  OutputRig rig;
  ASSERT_TRUE(rig.setUp("{path: /plan, cmd_vel: ''}"));
  auto path = RosReader<nav_msgs_msg_dds__Path_>::make(rig.p(), "rt/plan", true);
  ASSERT_TRUE(path.matched());
  rig.publishPath(1, {{0, 0}, {1, 0}, {1, 1}});
  rig.tick();
  const auto* m = path.next(rig.p());
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(str(m->header.frame_id), "odom");
  const auto poses = dds::view(m->poses);
  ASSERT_EQ(poses.size(), 3u);
  const double h = std::sqrt(0.5);  // cos / sin of pi/4: yaw pi/2 as a quaternion
  const double expect[3][4] = {{0, 0, 0, 1}, {1, 0, h, h}, {1, 1, h, h}};  // x, y, qz, qw
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(str(poses[i].header.frame_id), "odom");
    EXPECT_EQ(stampNsOf(poses[i].header), stampNsOf(m->header));
    EXPECT_DOUBLE_EQ(poses[i].pose.position.x, expect[i][0]) << i;
    EXPECT_DOUBLE_EQ(poses[i].pose.position.y, expect[i][1]) << i;
    EXPECT_DOUBLE_EQ(poses[i].pose.position.z, 0.0) << i;
    EXPECT_DOUBLE_EQ(poses[i].pose.orientation.x, 0.0) << i;
    EXPECT_DOUBLE_EQ(poses[i].pose.orientation.y, 0.0) << i;
    EXPECT_NEAR(poses[i].pose.orientation.z, expect[i][2], 1e-12) << i;
    EXPECT_NEAR(poses[i].pose.orientation.w, expect[i][3], 1e-12) << i;
  }
  // A non-finite waypoint: refused, counted, not published.
  const std::uint64_t rejected = rig.rejected();
  rig.publishPath(1, {{0, 0}, {NAN, 0}});
  rig.tick();
  EXPECT_EQ(rig.rejected(), rejected + 1);
  rig.publishPath(1, {});  // planning failed: an empty path
  rig.tick();
  m = path.next(rig.p());
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->poses._length, 0u);
  EXPECT_EQ(path.drain(), 0);
}

TEST(Ros2Output, CandidatesBecomeSpheresColouredByScoreAndTheTarget) {
  OutputRig rig;
  ASSERT_TRUE(rig.setUp("{candidates: /cands, cmd_vel: '', marker_scale_m: 0.4}"));
  auto markers =
      RosReader<visualization_msgs_msg_dds__MarkerArray_>::make(rig.p(), "rt/cands", true);
  ASSERT_TRUE(markers.matched());
  auto publish = [&](std::vector<float> scores, int chosen) {
    auto m = rig.candidates.loan();
    ASSERT_TRUE(m);
    m->query_id = 1;
    m->items.clear();
    for (std::size_t i = 0; i < scores.size(); ++i) {
      nav::NavCandidate c;
      c.x_m = 1.0 + 2.0 * static_cast<double>(i);
      c.y_m = 2.0 + 2.0 * static_cast<double>(i);
      c.score = scores[i];
      m->items.push_back(c);
    }
    m->chosen_index = chosen;
    rig.candidates.publish(std::move(m));
  };
  publish({1.0f, 1.5f, 2.0f}, 1);
  rig.tick();
  const auto* a = markers.next(rig.p());
  ASSERT_NE(a, nullptr);
  const auto ms = dds::view(a->markers);
  ASSERT_EQ(ms.size(), 5u);  // DELETEALL, 3 spheres, the target
  EXPECT_EQ(ms[0].action, 3);
  const float colour[3][3] = {{0, 0, 1}, {0.5f, 0, 0.5f}, {1, 0, 0}};  // blue -> red
  for (int i = 0; i < 3; ++i) {
    const auto& m = ms[static_cast<std::size_t>(1 + i)];
    EXPECT_EQ(str(m.ns), "divnav_candidates");
    EXPECT_EQ(str(m.header.frame_id), "odom");
    EXPECT_EQ(m.id, i);
    EXPECT_EQ(m.type, 2);  // SPHERE
    EXPECT_EQ(m.action, 0);
    EXPECT_DOUBLE_EQ(m.pose.position.x, 1.0 + 2.0 * i);
    EXPECT_DOUBLE_EQ(m.pose.position.y, 2.0 + 2.0 * i);
    EXPECT_DOUBLE_EQ(m.pose.orientation.w, 1.0);
    EXPECT_DOUBLE_EQ(m.scale.x, 0.4);
    EXPECT_FLOAT_EQ(m.color.r, colour[i][0]) << i;
    EXPECT_FLOAT_EQ(m.color.g, colour[i][1]) << i;
    EXPECT_FLOAT_EQ(m.color.b, colour[i][2]) << i;
    EXPECT_FLOAT_EQ(m.color.a, 1.0f);
  }
  const auto& t = ms[4];
  EXPECT_EQ(str(t.ns), "divnav_target");
  EXPECT_EQ(t.type, 3);  // CYLINDER
  EXPECT_DOUBLE_EQ(t.pose.position.x, 3.0);
  EXPECT_DOUBLE_EQ(t.pose.position.y, 4.0);
  EXPECT_DOUBLE_EQ(t.pose.position.z, 0.4);
  EXPECT_DOUBLE_EQ(t.scale.z, 0.8);
  EXPECT_FLOAT_EQ(t.color.g, 1.0f);
  EXPECT_FLOAT_EQ(t.color.r, 0.0f);

  // A chosen index outside the set: refused. An empty set: DELETEALL alone.
  const std::uint64_t rejected = rig.rejected();
  publish({1.0f}, 3);
  rig.tick();
  EXPECT_EQ(rig.rejected(), rejected + 1);
  publish({}, -1);
  rig.tick();
  a = markers.next(rig.p());
  ASSERT_NE(a, nullptr);
  ASSERT_EQ(a->markers._length, 1u);
  EXPECT_EQ(a->markers._buffer[0].action, 3);
  EXPECT_EQ(markers.drain(), 0);
}

TEST(Ros2Output, MissionStatusBecomesJson) {
  OutputRig rig;
  ASSERT_TRUE(rig.setUp("{status: /st, cmd_vel: ''}"));
  auto st = RosReader<std_msgs_msg_dds__String_>::make(rig.p(), "rt/st", false);
  ASSERT_TRUE(st.matched());
  {
    auto m = rig.status.loan();
    ASSERT_TRUE(m);
    m->query_id = 2;
    m->target_index = 1;
    m->target_count = 3;
    m->instruction = "find the \"red\" mug";
    m->state = nav::MissionState::kApproaching;
    m->step = 17;
    m->distance_to_goal_m = 2.5;
    m->found = 1;
    m->finished = false;
    m->validations = 4;
    m->rejections = 2;
    m->termination = nav::TerminationReason::kNone;
    rig.status.publish(std::move(m));
  }
  rig.tick();
  const auto* s = st.next(rig.p());
  ASSERT_NE(s, nullptr);
  const auto j = nlohmann::json::parse(str(s->data), nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << str(s->data);
  EXPECT_EQ(j.at("query_id"), 2);
  EXPECT_EQ(j.at("target_index"), 1);
  EXPECT_EQ(j.at("target_count"), 3);
  EXPECT_EQ(j.at("instruction"), "find the \"red\" mug");
  EXPECT_EQ(j.at("state"), "approaching");
  EXPECT_EQ(j.at("step"), 17);
  EXPECT_DOUBLE_EQ(j.at("distance_to_goal_m").get<double>(), 2.5);
  EXPECT_EQ(j.at("found"), 1);
  EXPECT_EQ(j.at("finished"), false);
  EXPECT_EQ(j.at("validations"), 4);
  EXPECT_EQ(j.at("rejections"), 2);
  EXPECT_EQ(j.at("termination"), "none");
  // Invalid UTF-8 in the (untrusted) instruction is replaced, not thrown on.
  {
    auto m = rig.status.loan();
    ASSERT_TRUE(m);
    m->instruction = "bad \xff byte";
    rig.status.publish(std::move(m));
  }
  rig.tick();
  s = st.next(rig.p());
  ASSERT_NE(s, nullptr);
  const auto j2 = nlohmann::json::parse(str(s->data), nullptr, false);
  ASSERT_FALSE(j2.is_discarded()) << str(s->data);
  EXPECT_EQ(j2.at("instruction"), "bad \xEF\xBF\xBD byte");
}

TEST(Ros2Output, CmdVelFollowsThePathFromTheBasePose) {
  // The camera 0.2 m ahead of and 0.5 m above the base, optical axis along the base's x.
  const Eigen::Quaterniond q_B_C(0.5, -0.5, 0.5, -0.5);  // w, x, y, z
  OutputRig rig;
  ASSERT_TRUE(rig.setUp(
      "{cmd_vel: /cmd, path: '', status: '', max_linear_mps: 0.4, max_angular_radps: 0.8,"
      " lookahead_m: 1.0, goal_tolerance_m: 0.2, pose_timeout_ms: 500, camera_x_m: 0.2,"
      " camera_z_m: 0.5, camera_qx: -0.5, camera_qy: 0.5, camera_qz: -0.5, camera_qw: 0.5}"));
  auto cmd = RosReader<geometry_msgs_msg_dds__Twist_>::make(rig.p(), "rt/cmd", false);
  ASSERT_TRUE(cmd.matched());
  ASSERT_NEAR((q_B_C.toRotationMatrix().col(2) - Eigen::Vector3d::UnitX()).norm(), 0.0, 1e-12);
  // Base at (1, 2) facing +y (yaw pi/2).
  Eigen::Matrix4d T_W_B = Eigen::Matrix4d::Identity();
  T_W_B.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).matrix();
  T_W_B(0, 3) = 1.0;
  T_W_B(1, 3) = 2.0;
  Eigen::Matrix4d T_B_C = Eigen::Matrix4d::Identity();
  T_B_C.topLeftCorner<3, 3>() = q_B_C.toRotationMatrix();
  T_B_C(0, 3) = 0.2;
  T_B_C(2, 3) = 0.5;
  auto publishPose = [&] {
    auto m = rig.pose.loan();
    ASSERT_TRUE(m);
    m->T_W_C = T_W_B * T_B_C;
    rig.pose.publish(std::move(m));
  };
  auto next = [&]() -> std::optional<std::array<double, 6>> {
    const auto* t = cmd.next(rig.p());
    if (t == nullptr) return std::nullopt;
    return std::array<double, 6>{t->linear.x,  t->linear.y,  t->linear.z,
                                 t->angular.x, t->angular.y, t->angular.z};
  };
  // No path yet: nothing on cmd_vel.
  publishPose();
  rig.tick();
  // Straight ahead along +y: full speed, no turn.
  rig.publishPath(1, {{1, 2}, {1, 7}});
  const std::int64_t t0 = runtime::monotonicNowNs();
  rig.tick(t0);
  auto c = next();
  ASSERT_TRUE(c);
  EXPECT_NEAR((*c)[0], 0.4, 1e-12) << "the first command is the path's";
  EXPECT_NEAR((*c)[1], 0.0, 1e-12);
  EXPECT_NEAR((*c)[5], 0.0, 1e-12);
  EXPECT_EQ(cmd.drain(), 0);
  // A goal behind and to the left, (-1, -3): bearing pi - atan(0.4) in the base frame; turn in
  // place, 1.5 * 2.76 clamped to 0.8.
  rig.publishPath(1, {{1, 2}, {-1, -3}});
  rig.tick(t0);
  c = next();
  ASSERT_TRUE(c);
  EXPECT_EQ(*c, (std::array<double, 6>{0, 0, 0, 0, 0, 0.8}));
  // A path 0.5 m to the base's left (x = 0.5): target (0.5, 3), (1, 0.5) in the base frame;
  // curvature 2 * 0.5 / 1.25 = 0.8, wz = 0.8 * 0.4 = 0.32.
  rig.publishPath(1, {{0.5, 2}, {0.5, 7}});
  rig.tick(t0);
  c = next();
  ASSERT_TRUE(c);
  EXPECT_NEAR((*c)[0], 0.4, 1e-9);
  EXPECT_NEAR((*c)[1], 0.0, 1e-12);
  EXPECT_NEAR((*c)[5], 0.32, 1e-9);
  EXPECT_EQ(rig.stage->lastCommand().state, robot_io::FollowState::kFollowing);
  // The pose older than pose_timeout_ms: zero.
  rig.tick(t0 + 600'000'000);
  c = next();
  ASSERT_TRUE(c);
  EXPECT_EQ(*c, (std::array<double, 6>{0, 0, 0, 0, 0, 0}));
  // A fresh pose again, then the mission finished: zero.
  publishPose();
  rig.tick(t0 + 700'000'000);
  c = next();
  ASSERT_TRUE(c);
  EXPECT_NEAR((*c)[5], 0.32, 1e-9);
  {
    auto m = rig.status.loan();
    ASSERT_TRUE(m);
    m->query_id = 1;
    m->finished = true;
    m->state = nav::MissionState::kComplete;
    rig.status.publish(std::move(m));
  }
  rig.tick(t0 + 700'000'000);
  c = next();
  ASSERT_TRUE(c);
  EXPECT_EQ(*c, (std::array<double, 6>{0, 0, 0, 0, 0, 0}));
  // A pose that is not rigid: refused and counted.
  const std::uint64_t rejected = rig.rejected();
  {
    auto m = rig.pose.loan();
    ASSERT_TRUE(m);
    m->T_W_C = Eigen::Matrix4d::Constant(NAN);
    rig.pose.publish(std::move(m));
  }
  rig.tick(t0 + 700'000'000);
  EXPECT_EQ(rig.rejected(), rejected + 1);
}

// drive: actions: the mission's discrete steps as velocities for their durations (forward 0.25 m
// at 0.4 m/s = 0.625 s; a turn of 15 deg at 0.8 rad/s = 0.327 s), zero after them.
TEST(Ros2Output, CmdVelExecutesTheMissionsActionsForTheirDurations) {
  OutputRig rig;
  ASSERT_TRUE(rig.setUp(
      "{cmd_vel: /cmd, path: '', status: '', drive: actions, max_linear_mps: 0.4,"
      " max_angular_radps: 0.8, forward_step_m: 0.25, turn_step_deg: 15, pose_timeout_ms: 5000}"));
  auto cmd = RosReader<geometry_msgs_msg_dds__Twist_>::make(rig.p(), "rt/cmd", false);
  ASSERT_TRUE(cmd.matched());
  auto next = [&]() -> std::optional<std::array<double, 2>> {
    const auto* t = cmd.next(rig.p());
    if (t == nullptr) return std::nullopt;
    return std::array<double, 2>{t->linear.x, t->angular.z};
  };
  auto act = [&](std::uint64_t id, dataflow::ActionKind kind) {
    auto m = rig.action.loan();
    ASSERT_TRUE(m);
    m->action_id = id;
    m->kind = kind;
    rig.action.publish(std::move(m));
  };
  {
    auto m = rig.pose.loan();
    ASSERT_TRUE(m);
    m->T_W_C = Eigen::Matrix4d::Identity();
    rig.pose.publish(std::move(m));
  }
  const std::int64_t t0 = runtime::monotonicNowNs();
  rig.tick(t0);  // no action yet: nothing sent
  EXPECT_EQ(cmd.drain(), 0);
  act(1, dataflow::ActionKind::kMoveForward);
  rig.tick(t0);
  auto c = next();
  ASSERT_TRUE(c);
  EXPECT_EQ(*c, (std::array<double, 2>{0.4, 0.0}));
  rig.tick(t0 + 624'000'000);  // still within 0.625 s
  c = next();
  ASSERT_TRUE(c);
  EXPECT_EQ((*c)[0], 0.4);
  rig.tick(t0 + 626'000'000);  // the step is done
  c = next();
  ASSERT_TRUE(c);
  EXPECT_EQ(*c, (std::array<double, 2>{0.0, 0.0}));
  const std::int64_t t1 = t0 + 1'000'000'000;
  act(2, dataflow::ActionKind::kTurnRight);
  rig.tick(t1);
  c = next();
  ASSERT_TRUE(c);
  EXPECT_EQ(*c, (std::array<double, 2>{0.0, -0.8}));
  const double turn_s = 15.0 * std::numbers::pi / 180.0 / 0.8;  // 0.3272 s
  rig.tick(t1 + static_cast<std::int64_t>((turn_s - 0.001) * 1e9));
  c = next();
  ASSERT_TRUE(c);
  EXPECT_EQ((*c)[1], -0.8);
  rig.tick(t1 + static_cast<std::int64_t>((turn_s + 0.001) * 1e9));
  c = next();
  ASSERT_TRUE(c);
  EXPECT_EQ((*c)[1], 0.0);
  // The same action again (a re-delivery) is not executed twice; a stop is zero at once.
  act(2, dataflow::ActionKind::kTurnLeft);
  rig.tick(t1 + 400'000'000);
  c = next();
  ASSERT_TRUE(c);
  EXPECT_EQ((*c)[1], 0.0);
  act(3, dataflow::ActionKind::kTurnLeft);
  rig.tick(t1 + 500'000'000);
  c = next();
  ASSERT_TRUE(c);
  EXPECT_EQ((*c)[1], 0.8);
  act(4, dataflow::ActionKind::kStop);
  rig.tick(t1 + 510'000'000);
  c = next();
  ASSERT_TRUE(c);
  EXPECT_EQ(*c, (std::array<double, 2>{0.0, 0.0}));
  // A velocity action beyond the limits: refused, counted.
  const std::uint64_t rejected = rig.rejected();
  {
    auto m = rig.action.loan();
    ASSERT_TRUE(m);
    m->action_id = 5;
    m->kind = dataflow::ActionKind::kVelocity;
    m->linear_mps = 3.0;
    m->duration_s = 1.0;
    rig.action.publish(std::move(m));
  }
  rig.tick(t1 + 520'000'000);
  EXPECT_EQ(rig.rejected(), rejected + 1);
}

TEST(Ros2Output, AStringBecomesAnInstructionAndEmptyOrOverlongOnesAreRefused) {
  auto dom = joinTestDomain();
  ASSERT_TRUE(dom) << dom.status().toString();
  const dds::Participant& p = dom->participant;
  graph::StageRegistry registry;
  ASSERT_TRUE(registerRos2Stages(registry));
  auto made = registry.create("ros2_instructions", YAML::Load("{topic: /ask, scope: primary}"));
  ASSERT_TRUE(made) << made.status().toString();
  auto* stage = dynamic_cast<InstructionStage*>(made->get());
  ASSERT_NE(stage, nullptr);
  dataflow::Bus bus;
  ASSERT_TRUE(dataflow::connectStage(*stage, bus));
  dataflow::Subscription<dataflow::InstructionMsg> in;
  ASSERT_TRUE(bus.subscribe(in, topics::kInstruction, Delivery::kQueue));
  bus.freeze();
  ASSERT_TRUE(stage->useParticipant(p));
  ASSERT_TRUE(stage->start());

  auto t = dds::Topic<std_msgs_msg_dds__String_>::create(p, "rt/ask");
  ASSERT_TRUE(t);
  const dds::QosBuilder qos = dds::QosBuilder().reliable().keepLast(16);  // as ros2 topic pub
  auto w = dds::Writer<std_msgs_msg_dds__String_>::create(p, *t, qos.get());
  ASSERT_TRUE(w);
  ASSERT_TRUE(dds::testing::waitFor(
      [&] {
        auto s = w->publicationMatched();
        return s && s->current_count > 0;
      },
      kWaitMs));
  auto send = [&](std::string text) {
    std_msgs_msg_dds__String_ m{};
    m.data = text.data();
    ASSERT_TRUE(w->write(m));
  };
  // Ticks until `n` inputs were handled (published or refused).
  auto handle = [&](std::uint64_t n) {
    const std::uint64_t goal = stage->published() + stage->health().snapshot().rejected + n;
    return dds::testing::waitFor(
        [&] {
          stage->tick({0, runtime::monotonicNowNs(), 0, true});
          return stage->published() + stage->health().snapshot().rejected >= goal;
        },
        kWaitMs);
  };
  send("find the mug on the table");
  ASSERT_TRUE(handle(1));
  auto m = in.take();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->query_id, 1u);
  EXPECT_EQ(m->text, "find the mug on the table");
  EXPECT_EQ(m->scope, QueryScope::kPrimary);

  const std::uint64_t rejected = stage->health().snapshot().rejected;
  send("");
  send(" \t\n");
  send(std::string(maxInstructionBytes() + 1, 'a'));
  ASSERT_TRUE(handle(3));
  EXPECT_EQ(stage->health().snapshot().rejected, rejected + 3);
  EXPECT_FALSE(in.take()) << "nothing published for a refused string";

  send(std::string(maxInstructionBytes(), 'b'));  // exactly the bound: accepted
  send("then go to the kitchen");
  ASSERT_TRUE(handle(2));
  m = in.take();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->query_id, 2u);
  EXPECT_EQ(m->text.size(), maxInstructionBytes());
  m = in.take();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->query_id, 3u) << "query ids increase";
  EXPECT_EQ(m->text, "then go to the kitchen");
}

TEST(Ros2Output, AProcessHostStartsThemOnlyWithDdsAndBadConfigIsRefused) {
  graph::StageRegistry registry;
  ASSERT_TRUE(registerRos2Stages(registry));
  for (const char* type : {"ros2_out", "ros2_instructions"}) {
    YAML::Node layout = YAML::Load("{name: robot-io, dds: {enabled: false}, stages: []}");
    YAML::Node stage;
    stage["type"] = type;
    stage["period_ms"] = 50;
    layout["stages"].push_back(stage);
    auto host = host::ProcessHost::create(layout, registry);
    ASSERT_TRUE(host) << host.status().toString();
    const Status s = (*host)->start();
    EXPECT_FALSE(s) << type;
    EXPECT_NE(s.message().find("needs DDS"), std::string::npos) << s.toString();
    (*host)->stop();
  }
  // With DDS both start in one process (the host bridges ros2_out's inputs in from DDS).
  auto dom = joinTestDomain();
  ASSERT_TRUE(dom);
  YAML::Node with_dds = YAML::Load(
      "{name: robot-io, stages: [{type: ros2_out, period_ms: 50},"
      " {type: ros2_instructions, period_ms: 50}]}");
  with_dds["dds"]["domain"] = static_cast<int>(dom->id);
  auto host = host::ProcessHost::create(with_dds, registry);
  ASSERT_TRUE(host) << host.status().toString();
  EXPECT_TRUE((*host)->start()) << "with DDS they start";
  (*host)->stop();

  for (const char* bad :
       {"{base: tracked}", "{max_linear_mps: 0}", "{max_lateral_mps: -1}", "{lookahead_m: 0}",
        "{s_comb_min: 1, s_comb_max: 1}", "{camera_qw: 0.5}", "{frame_id: ''}",
        "{pose_timeout_ms: 0}", "{marker_scale_m: 0}", "{unknown_key: 1}"}) {
    EXPECT_FALSE(registry.create("ros2_out", YAML::Load(bad))) << bad;
  }
  for (const char* bad :
       {"{scope: everything}", "{first_query_id: 0}", "{topic: ''}", "{unknown_key: 1}"}) {
    EXPECT_FALSE(registry.create("ros2_instructions", YAML::Load(bad))) << bad;
  }
  auto defaults = registry.create("ros2_out", YAML::Node());
  ASSERT_TRUE(defaults) << defaults.status().toString();
  const OutputConfig& c = dynamic_cast<OutputStage&>(**defaults).config();
  EXPECT_EQ(c.frame_id, "odom");
  EXPECT_EQ(c.navigable_topic, "/divnav/navigable");
  EXPECT_EQ(c.s_comb_topic, "/divnav/s_comb");
  EXPECT_EQ(c.path_topic, "/divnav/path");
  EXPECT_EQ(c.cmd_vel_topic, "/cmd_vel");
  EXPECT_EQ(c.candidates_topic, "/divnav/candidates");
  EXPECT_EQ(c.status_topic, "/divnav/status");
}

}  // namespace
}  // namespace divnav::ros2
