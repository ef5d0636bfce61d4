// SIMULATION ONLY: the detect stage on simulated frames: detections of the primary target with a
// world position from depth, query sets of the wrong dim rejected, nothing before a query set.
#include "divnav/graph/detect_stage.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "divnav/dataflow/lockstep_executor.hpp"
#include "divnav/sim/sim_vision_language_encoder.hpp"
#include "divnav/sim_stages/sim_stage.hpp"
#include "divnav/sim_stages/simulated_stages.hpp"
#include "io_stage_fixtures.hpp"

namespace divnav::graph {
namespace {

using namespace dataflow;

struct DetectRig {
  DetectRig() : scene(testing::makeTwoRemotesRoom()), exec(clock, 100'000'000) {
    SimStageConfig sc;
    sc.generate_episode = false;
    sc.start_pose = sim::AgentPose{0.6, 2.0, 0.0};  // looking along +x at the table remote
    sim = std::move(*SimStage::create("sim", sc, scene));
    sim::SimDetectorConfig dc;
    dc.max_recall = 1.0;
    dc.area_half_px = 1e-6;
    dc.false_positive_rate = 0.0;
    dc.confusion_probability = 0.0;
    dc.min_pixels = 4;
    DetectStageConfig cfg;
    cfg.expected_dim = 768;
    auto d = makeSimDetectStage("detect", cfg, scene, dc);
    EXPECT_TRUE(d.hasValue()) << d.status().toString();
    detect = std::move(*d);
    EXPECT_TRUE(sim->connect(bus).isOk());
    EXPECT_TRUE(detect->connect(bus).isOk());
    queries = *bus.advertise<QuerySetMsg>(topics::kQuerySet.name, topics::kQuerySet.kind, "test");
    detections = *bus.subscribe<DetectionsMsg>(topics::kDetections.name, topics::kDetections.kind,
                                               Delivery::kQueue);
    bus.freeze();
    exec.add(*sim);
    exec.add(*detect);
    EXPECT_TRUE(exec.start().isOk());
    text = std::make_unique<sim::SimVisionLanguageEncoder>(
        std::move(*sim::SimVisionLanguageEncoder::create(*scene, sim::SimEncoderConfig{})));
  }
  void sendQuery(std::uint64_t id, const std::vector<std::string>& texts, int bad_dim = 0) {
    Loan<QuerySetMsg> q = queries.loan();
    ASSERT_TRUE(q);
    testing::fillQuerySet(*q, id, texts, *text);
    if (bad_dim > 0) {
      q->embedding_dim = bad_dim;
      q->embeddings.assign(texts.size() * static_cast<std::size_t>(bad_dim),
                           1.0f / std::sqrt(static_cast<float>(bad_dim)));
    }
    queries.publish(std::move(q));
  }
  std::shared_ptr<const sim::Scene> scene;
  runtime::SimulatedClock clock;
  Bus bus;
  std::unique_ptr<SimStage> sim;
  std::unique_ptr<DetectStage> detect;
  LockstepExecutor exec;
  Publisher<QuerySetMsg> queries;
  Subscription<DetectionsMsg> detections;
  std::unique_ptr<sim::SimVisionLanguageEncoder> text;
};

TEST(DetectStage, NothingBeforeAQuerySet) {
  DetectRig rig;
  for (int i = 0; i < 3; ++i) rig.exec.step();
  EXPECT_FALSE(rig.detections.take());
  EXPECT_EQ(rig.detect->framesDetected(), 0u);
}

TEST(DetectStage, FindsThePrimaryTargetWithItsPositionFromDepth) {
  DetectRig rig;
  rig.sendQuery(3, {"remote", "table"});
  rig.exec.step();
  auto m = rig.detections.take();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->query_id, 3u);
  EXPECT_EQ(m->header.source_seq, 1u);
  const sim::Box& remote = rig.scene->instances[5].bounds;  // id 6, on the table
  bool found = false;
  for (const DetectionItem& it : m->items) {
    EXPECT_EQ(it.detection.label, "remote");
    if (it.detection.instance_id != 6) continue;
    found = true;
    ASSERT_TRUE(it.has_position);
    const Eigen::Vector3d p(it.position_W[0], it.position_W[1], it.position_W[2]);
    // Depth hits the remote's near face; the centre is at most half its size behind.
    EXPECT_LT(remote.distanceTo(p), 0.05) << p.transpose();
  }
  EXPECT_TRUE(found);
}

TEST(DetectStage, RejectsAQuerySetOfTheWrongDimAndKeepsTheCurrentOne) {
  DetectRig rig;
  rig.sendQuery(1, {"remote"});
  rig.exec.step();
  ASSERT_TRUE(rig.detections.take());
  rig.sendQuery(2, {"sofa"}, 16);  // well-formed, but not the encoder's 768
  rig.exec.step();
  EXPECT_EQ(rig.detect->health().snapshot().rejected, 1u);
  EXPECT_EQ(rig.detect->currentQueryId(), 1u);
  auto m = rig.detections.take();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->query_id, 1u);
  {
    Loan<QuerySetMsg> q = rig.queries.loan();
    ASSERT_TRUE(q);
    testing::fillQuerySet(*q, 3, {"sofa"}, *rig.text);
    q->embeddings.resize(10);  // sizes disagree
    rig.queries.publish(std::move(q));
  }
  rig.exec.step();
  EXPECT_EQ(rig.detect->health().snapshot().rejected, 2u);
  EXPECT_EQ(rig.detect->currentQueryId(), 1u);
}

TEST(DetectionPosition, MedianDepthThroughTheBoxCentre) {
  ObservationMsg o;
  o.width_px = 10;
  o.height_px = 10;
  o.intrinsics = CameraIntrinsics::fromHorizontalFov(10, 10, 90.0);
  o.depth_m.assign(100, 0.0f);
  for (int v = 2; v < 6; ++v) {
    for (int u = 2; u < 6; ++u) o.depth_m[static_cast<std::size_t>(v * 10 + u)] = 2.0f;
  }
  o.depth_m[22] = 50.0f;  // beyond max depth: ignored
  o.T_W_C = Eigen::Matrix4d::Identity();
  o.T_W_C(0, 3) = 1.0;
  std::vector<float> scratch;
  double p[3];
  ASSERT_TRUE(detectionPositionFromDepth(o, PixelBox{2, 2, 6, 6}, 10.0, 5, scratch, p));
  const double u = 3.5;
  EXPECT_NEAR(p[0], 1.0 + (u - o.intrinsics.cx_px) / o.intrinsics.fx_px * 2.0, 1e-9);
  EXPECT_NEAR(p[2], 2.0, 1e-9);
  EXPECT_FALSE(detectionPositionFromDepth(o, PixelBox{7, 7, 9, 9}, 10.0, 1, scratch, p));
  EXPECT_FALSE(detectionPositionFromDepth(o, PixelBox{5, 5, 2, 2}, 10.0, 1, scratch, p));
  EXPECT_FALSE(detectionPositionFromDepth(o, PixelBox{2, 2, 6, 6}, 10.0, 100, scratch, p));
}

}  // namespace
}  // namespace divnav::graph
