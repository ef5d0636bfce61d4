// The ros2_ingest stage (stages/ros2/ingest_stage.hpp): ROS 2 camera, camera-info and odometry
// samples written over DDS as a robot's rmw_cyclonedds writes them (rt/ topics, the Jazzy types)
// come out as one observation and pose with the values worked out by hand; a sample in an
// unsupported encoding is refused and counted. In a process host it is handed the process's
// participant; without DDS it refuses to start, saying why.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <thread>

#include "dds_test_support.hpp"
#include "divnav/dataflow/bus.hpp"
#include "divnav/dds/writer.hpp"
#include "divnav/host/process_host.hpp"
#include "divnav/ros2/ingest_stage.hpp"
#include "divnav/ros2/ros2_types.hpp"
#include "divnav/runtime/clock.hpp"

namespace divnav::ros2 {
namespace {

using dds::testing::joinTestDomain;

builtin_interfaces_msg_dds__Time_ stamp(std::int64_t ns) {
  return {static_cast<std::int32_t>(ns / 1'000'000'000),
          static_cast<std::uint32_t>(ns % 1'000'000'000)};
}

constexpr std::int64_t kT0 = 1'700'000'000'000'000'000;  // a ROS time (CLOCK_REALTIME)
constexpr std::int64_t kMs = 1'000'000;

template <typename T>
dds::Writer<T> writerOn(const dds::Participant& p, dds::Topic<T>& keep, const std::string& name) {
  auto t = dds::Topic<T>::create(p, name);
  EXPECT_TRUE(t) << t.status().toString();
  keep = std::move(*t);
  // As a camera driver: best effort (sensor data QoS).
  const dds::QosBuilder qos = dds::QosBuilder().bestEffort().keepLast(5);
  auto w = dds::Writer<T>::create(p, keep, qos.get());
  EXPECT_TRUE(w) << w.status().toString();
  return std::move(*w);
}

/// An Image sample over `data` (not copied): `encoding`, w x h, `step` bytes per row.
sensor_msgs_msg_dds__Image_ imageSample(std::int64_t stamp_ns, std::uint32_t w, std::uint32_t h,
                                        char* encoding, std::uint32_t step, std::uint8_t* data,
                                        std::uint32_t bytes, char* frame_id) {
  sensor_msgs_msg_dds__Image_ m{};
  m.header.frame_id = frame_id;
  m.header.stamp = stamp(stamp_ns);
  m.width = w;
  m.height = h;
  m.step = step;
  m.encoding = encoding;
  m.data._buffer = data;
  m.data._length = m.data._maximum = bytes;
  return m;
}

/// A robot's four writers on rt/<prefix>/{color,depth,info} and `odom_topic` (the camera
/// best effort, as a driver's sensor-data QoS), once the stage's readers matched them.
struct RobotWriters {
  dds::Topic<sensor_msgs_msg_dds__Image_> ct, dt;
  dds::Topic<sensor_msgs_msg_dds__CameraInfo_> it;
  dds::Topic<nav_msgs_msg_dds__Odometry_> ot;
  dds::Writer<sensor_msgs_msg_dds__Image_> color, depth;
  dds::Writer<sensor_msgs_msg_dds__CameraInfo_> info;
  dds::Writer<nav_msgs_msg_dds__Odometry_> odom;

  RobotWriters(const dds::Participant& p, const std::string& prefix, const std::string& odom_topic)
      : color(writerOn(p, ct, "rt/" + prefix + "/color")),
        depth(writerOn(p, dt, "rt/" + prefix + "/depth")),
        info(writerOn(p, it, "rt/" + prefix + "/info")),
        odom(writerOn(p, ot, odom_topic)) {}
  /// Whether every writer has matched a reader (waits up to 10 s).
  bool matched() const {
    auto one = [](dds_entity_t w) {
      dds_publication_matched_status_t st{};
      return dds_get_publication_matched_status(w, &st) >= 0 && st.current_count > 0;
    };
    return dds::testing::waitFor(
        [&] {
          return one(color.handle()) && one(depth.handle()) && one(info.handle()) &&
                 one(odom.handle());
        },
        10'000);
  }
};

TEST(Ros2Ingest, CameraAndOdometrySamplesBecomeOneObservation) {
  auto dom = joinTestDomain();
  ASSERT_TRUE(dom) << dom.status().toString();
  const dds::Participant& p = dom->participant;
  graph::StageRegistry registry;
  ASSERT_TRUE(registerRos2Stages(registry));
  YAML::Node cfg = YAML::Load(
      "{period_ms: 10, publish_period_ms: 0, camera_z_m: 0.5, color_topic: /cam/color,"
      " depth_topic: /cam/depth, camera_info_topic: /cam/info, odometry_topic: /odom}");
  auto made = registry.create("ros2_ingest", cfg);
  ASSERT_TRUE(made) << made.status().toString();
  auto* stage = dynamic_cast<IngestStage*>(made->get());
  ASSERT_NE(stage, nullptr);
  dataflow::Bus bus;
  ASSERT_TRUE(dataflow::connectStage(*stage, bus));
  dataflow::Subscription<dataflow::ObservationMsg> obs_in;
  dataflow::Subscription<dataflow::PoseMsg> pose_in;
  ASSERT_TRUE(bus.subscribe(obs_in, dataflow::topics::kObservation, dataflow::Delivery::kQueue));
  ASSERT_TRUE(bus.subscribe(pose_in, dataflow::topics::kPose, dataflow::Delivery::kQueue));
  bus.freeze();
  ASSERT_TRUE(stage->useParticipant(p));
  ASSERT_TRUE(stage->start());

  RobotWriters robot(p, "cam", "rt/odom");

  sensor_msgs_msg_dds__CameraInfo_ info{};
  info.width = 2;
  info.height = 1;
  const double k[9] = {300, 0, 0.5, 0, 310, 0, 0, 0, 1};
  std::memcpy(info.k, k, sizeof k);
  char empty[] = "";
  info.header.frame_id = empty;
  info.distortion_model = empty;
  nav_msgs_msg_dds__Odometry_ odom{};
  odom.header.frame_id = empty;
  odom.child_frame_id = empty;
  odom.pose.pose.orientation.w = 1.0;
  // 2x1 images at kT0 + 50 ms; poses at kT0 (x = 0) and kT0 + 100 ms (x = 2).
  std::uint8_t bgr[6] = {1, 2, 3, 4, 5, 6};
  std::uint8_t mm[4] = {0xE8, 0x03, 0xD0, 0x07};  // 1000 mm, 2000 mm (little-endian)
  char bgr8[] = "bgr8", u16[] = "16UC1", yuv[] = "yuv422";
  sensor_msgs_msg_dds__Image_ color = imageSample(kT0 + 50 * kMs, 2, 1, bgr8, 6, bgr, 6, empty);
  sensor_msgs_msg_dds__Image_ depth = imageSample(kT0 + 50 * kMs, 2, 1, u16, 4, mm, 4, empty);

  // Once the stage's readers matched the writers (local: at once; the test does not assume it).
  ASSERT_TRUE(robot.matched());
  ASSERT_TRUE(robot.info.write(info));
  for (int i = 0; i < 2; ++i) {
    odom.header.stamp = stamp(kT0 + i * 100 * kMs);
    odom.pose.pose.position.x = 2.0 * i;
    ASSERT_TRUE(robot.odom.write(odom));
  }
  ASSERT_TRUE(robot.color.write(color));
  ASSERT_TRUE(robot.depth.write(depth));
  std::optional<dataflow::ObservationMsg> got;
  for (int i = 0; i < 500 && !got; ++i) {
    stage->tick({0, runtime::monotonicNowNs(), 0, false});
    if (auto o = obs_in.take()) got = *o;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(got.has_value()) << "frames " << stage->counters().frames << ", refused "
                               << stage->counters().rejected();
  EXPECT_EQ(got->width_px, 2);
  EXPECT_EQ(got->height_px, 1);
  EXPECT_EQ(got->rgb, (std::vector<std::uint8_t>{3, 2, 1, 6, 5, 4}));  // bgr8 -> rgb
  EXPECT_EQ(got->depth_m, (std::vector<float>{1.0f, 2.0f}));
  EXPECT_EQ(got->intrinsics.fx_px, 300.0);
  EXPECT_EQ(got->intrinsics.fy_px, 310.0);
  // Halfway between x = 0 and x = 2, the camera 0.5 m above the base.
  EXPECT_NEAR(got->T_W_C(0, 3), 1.0, 1e-9);
  EXPECT_NEAR(got->T_W_C(2, 3), 0.5, 1e-9);
  EXPECT_EQ(got->header.source_seq, 1u);
  auto pose = pose_in.take();
  ASSERT_TRUE(pose);
  EXPECT_EQ(pose->header.source_seq, 1u);
  EXPECT_NEAR(pose->T_W_C(0, 3), 1.0, 1e-9);

  // An image in an encoding the pipeline cannot use: refused, counted in the stage's health.
  const std::uint64_t before = stage->health().snapshot().rejected;
  color.encoding = yuv;
  ASSERT_TRUE(robot.color.write(color));
  for (int i = 0; i < 200 && stage->health().snapshot().rejected == before; ++i) {
    stage->tick({0, runtime::monotonicNowNs(), 0, false});
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_GT(stage->health().snapshot().rejected, before);
  EXPECT_GE(stage->counters().unsupported_encoding, 1u);
}

// A camera at the pipeline's rate loses no frame to the thinning, and a faster one is thinned to
// the newest frame per period: a frame that comes early is held until the period is up; a newer
// one replaces it (counted dropped).
TEST(Ros2Ingest, FramesAreThinnedToThePeriodByHoldingTheNewest) {
  auto dom = joinTestDomain();
  ASSERT_TRUE(dom) << dom.status().toString();
  const dds::Participant& p = dom->participant;
  graph::StageRegistry registry;
  ASSERT_TRUE(registerRos2Stages(registry));
  auto made = registry.create(
      "ros2_ingest",
      YAML::Load(
          "{period_ms: 10, publish_period_ms: 200, color_topic: /th/color,"
          " depth_topic: /th/depth, camera_info_topic: /th/info, odometry_topic: /th/odom}"));
  ASSERT_TRUE(made) << made.status().toString();
  auto* stage = dynamic_cast<IngestStage*>(made->get());
  ASSERT_NE(stage, nullptr);
  dataflow::Bus bus;
  ASSERT_TRUE(dataflow::connectStage(*stage, bus));
  dataflow::Subscription<dataflow::ObservationMsg> obs_in;
  ASSERT_TRUE(bus.subscribe(obs_in, dataflow::topics::kObservation, dataflow::Delivery::kQueue));
  bus.freeze();
  ASSERT_TRUE(stage->useParticipant(p));
  ASSERT_TRUE(stage->start());
  RobotWriters robot(p, "th", "rt/th/odom");
  ASSERT_TRUE(robot.matched());
  char empty[] = "", rgb8[] = "rgb8", u16[] = "16UC1";
  sensor_msgs_msg_dds__CameraInfo_ info{};
  info.width = 1;
  info.height = 1;
  const double k[9] = {300, 0, 0, 0, 300, 0, 0, 0, 1};
  std::memcpy(info.k, k, sizeof k);
  info.header.frame_id = empty;
  info.distortion_model = empty;
  ASSERT_TRUE(robot.info.write(info));
  // Frame i at kT0 + 10 i ms with a pose at the same stamp (x = i): 1x1 images.
  auto frame = [&](int i) {
    nav_msgs_msg_dds__Odometry_ odom{};
    odom.header.frame_id = empty;
    odom.child_frame_id = empty;
    odom.header.stamp = stamp(kT0 + i * 10 * kMs);
    odom.pose.pose.orientation.w = 1.0;
    odom.pose.pose.position.x = i;
    ASSERT_TRUE(robot.odom.write(odom));
    std::uint8_t px[3] = {static_cast<std::uint8_t>(i), 0, 0};
    std::uint8_t mm[2] = {0xE8, 0x03};
    const auto c = imageSample(kT0 + i * 10 * kMs, 1, 1, rgb8, 3, px, 3, empty);
    const auto d = imageSample(kT0 + i * 10 * kMs, 1, 1, u16, 2, mm, 2, empty);
    ASSERT_TRUE(robot.color.write(c));
    ASSERT_TRUE(robot.depth.write(d));
  };
  // The stage's clock is the tick's: t (ms) below.
  std::vector<std::pair<int, std::uint8_t>> out;  // (tick time ms, frame index from the pixel)
  auto tickUntil = [&](std::int64_t t_ms, std::size_t want) {
    for (int i = 0; i < 300 && out.size() < want; ++i) {
      stage->tick({0, t_ms * kMs, 0, false});
      while (auto o = obs_in.take()) out.emplace_back(static_cast<int>(t_ms), o->rgb[0]);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  };
  frame(0);
  tickUntil(1000, 1);  // the first frame goes out at once
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].second, 0);
  // 50 and 100 ms later: not due; frame 1 is held, then replaced by frame 2. (Each is taken by
  // ticks of its own: 100 ticks, 0.5 s, for the samples to arrive.)
  auto tickFor = [&](std::int64_t t_ms) {
    for (int i = 0; i < 100; ++i) {
      stage->tick({0, t_ms * kMs, 0, false});
      while (auto o = obs_in.take()) out.emplace_back(static_cast<int>(t_ms), o->rgb[0]);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  };
  frame(1);
  tickFor(1050);
  frame(2);
  tickFor(1100);
  EXPECT_EQ(out.size(), 1u);
  tickUntil(1200, 2);  // due: the newest held frame
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].first, 1200);
  EXPECT_EQ(out[1].second, 2);
  EXPECT_EQ(stage->health().snapshot().dropped, 1u);
  frame(3);  // a frame at the pipeline's rate: none lost
  tickUntil(1400, 3);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[2].second, 3);
  EXPECT_EQ(stage->health().snapshot().dropped, 1u);
}

TEST(Ros2Ingest, AProcessHostHandsItTheParticipantAndWithoutDdsItRefusesToStart) {
  graph::StageRegistry registry;
  ASSERT_TRUE(registerRos2Stages(registry));
  const YAML::Node no_dds = YAML::Load(
      "{name: robot-io, dds: {enabled: false}, stages: [{type: ros2_ingest, period_ms: 50}]}");
  auto host = host::ProcessHost::create(no_dds, registry);
  ASSERT_TRUE(host) << host.status().toString();
  const Status s = (*host)->start();
  EXPECT_FALSE(s);
  EXPECT_NE(s.message().find("needs DDS"), std::string::npos) << s.toString();
  (*host)->stop();

  auto dom = joinTestDomain();
  ASSERT_TRUE(dom);
  YAML::Node with_dds =
      YAML::Load("{name: robot-io, stages: [{type: ros2_ingest, period_ms: 50}]}");
  with_dds["dds"]["domain"] = static_cast<int>(dom->id);
  auto host2 = host::ProcessHost::create(with_dds, registry);
  ASSERT_TRUE(host2) << host2.status().toString();
  EXPECT_TRUE((*host2)->start()) << "with DDS it starts";
  (*host2)->stop();
}

TEST(Ros2Ingest, BadConfigIsRefusedNamingTheKey) {
  graph::StageRegistry registry;
  ASSERT_TRUE(registerRos2Stages(registry));
  for (const char* bad : {"{pose_source: gps}", "{camera_qw: 0.5}", "{max_pose_dt_ms: -1}",
                          "{color_topic: ''}", "{unknown_key: 1}", "{pose_buffer: 1}"}) {
    auto made = registry.create("ros2_ingest", YAML::Load(bad));
    EXPECT_FALSE(made) << bad;
  }
}

}  // namespace
}  // namespace divnav::ros2
