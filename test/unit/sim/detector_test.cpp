// SIMULATION ONLY: the simulated detector's rates and boxes.
#include "divnav/sim/sim_detector.hpp"

#include <gtest/gtest.h>

#include "sim_test_scenes.hpp"

namespace divnav::sim {
namespace {

/// A 100x100 label image with a block of `id` over [x0, x1) x [y0, y1).
std::vector<std::uint32_t> blockImage(std::uint32_t id, int x0, int y0, int x1, int y1) {
  std::vector<std::uint32_t> img(100 * 100, 1u);  // floor elsewhere
  for (int v = y0; v < y1; ++v) {
    for (int u = x0; u < x1; ++u) img[static_cast<std::size_t>(v) * 100 + u] = id;
  }
  return img;
}

struct Rates {
  double hit = 0, other = 0;
};

Rates run(SimDetector& det, const std::vector<std::uint32_t>& img, const std::string& cls,
          std::uint32_t id, int trials) {
  const EncoderInput in{{}, {img.data(), 100, 100}};
  std::vector<Detection> out;
  Rates r;
  for (int i = 0; i < trials; ++i) {
    EXPECT_TRUE(det.detect(in, {cls}, out).isOk());
    for (const auto& d : out) {
      if (d.instance_id == id) {
        r.hit += 1;
      } else {
        r.other += 1;
      }
    }
  }
  r.hit /= trials;
  r.other /= trials;
  return r;
}

TEST(SimDetector, RecallFollowsTheModel) {
  const Scene s = testing::makeTwoRemotesRoom();
  SimDetectorConfig c;
  c.false_positive_rate = 0.0;
  auto det = SimDetector::create(s, c);
  ASSERT_TRUE(det.hasValue());
  // Big, close table (id 4): 40x40 = 1600 px.
  const auto big = blockImage(4, 30, 30, 70, 70);
  const double expected_big = det->recall(1600, 0.0);
  EXPECT_NEAR(expected_big, 0.9 * 1600.0 / 1720.0, 1e-12);
  EXPECT_NEAR(run(*det, big, "table", 4, 4000).hit, expected_big, 0.025);
  // Small: 10x10 = 100 px -> much lower recall.
  const auto small = blockImage(4, 40, 40, 50, 50);
  const double expected_small = det->recall(100, 0.0);
  EXPECT_LT(expected_small, 0.5 * expected_big);
  EXPECT_NEAR(run(*det, small, "table", 4, 4000).hit, expected_small, 0.025);
  // Below min_pixels: never.
  EXPECT_EQ(run(*det, blockImage(4, 40, 40, 43, 43), "table", 4, 500).hit, 0.0);
  // Far away: the distance factor applies.
  det->setCameraPosition(1.5, 10.0, 0.88);  // 7.5 m from the table's footprint
  const double far = det->recall(1600, 7.5);
  EXPECT_NEAR(far, expected_big * 0.3, 1e-9);
  EXPECT_NEAR(run(*det, big, "table", 4, 4000).hit, far, 0.025);
}

TEST(SimDetector, SynonymsDetectAndSimilarCategoriesConfuse) {
  const Scene s = testing::makeTwoRemotesRoom();
  SimDetectorConfig c;
  c.false_positive_rate = 0.0;
  c.confusion_probability = 0.2;
  auto det = SimDetector::create(s, c);
  ASSERT_TRUE(det.hasValue());
  const auto sofa = blockImage(5, 20, 20, 80, 80);  // 3600 px sofa
  const double p = det->recall(3600, 0.0);
  EXPECT_NEAR(run(*det, sofa, "couch", 5, 3000).hit, p, 0.03);
  // "armchair" is in the sofa's similarity group: confused at 0.2 * p / max_recall.
  EXPECT_NEAR(run(*det, sofa, "armchair", 5, 4000).hit, 0.2 * p / 0.9, 0.02);
  // "toilet" is not similar: never fires on the sofa.
  EXPECT_EQ(run(*det, sofa, "toilet", 5, 1000).hit, 0.0);
}

TEST(SimDetector, AttributeWordsDoNotHideTheCategory) {
  EXPECT_EQ(detectorCategory("brown chair"), "chair");
  EXPECT_EQ(detectorCategory("the small red wood chair"), canonicalCategory("chair"));
  EXPECT_EQ(detectorCategory("couch"), canonicalCategory("couch"));  // names stay as they are
  EXPECT_EQ(detectorCategory("brown"), "");
  EXPECT_EQ(detectorCategory("brown unicorn"), "");
  const AttributedCategory split = splitAttributes("the small red wood chair");
  EXPECT_EQ(split.category, canonicalCategory("chair"));
  EXPECT_EQ(split.attributes, (std::vector<std::string>{"small", "red", "wood"}));
  EXPECT_TRUE(splitAttributes("couch").attributes.empty());
  EXPECT_TRUE(attributesMatch({"small", "red"}, "red", "wood", "small"));
  EXPECT_FALSE(attributesMatch({"small", "blue"}, "red", "wood", "small"));
  EXPECT_TRUE(attributesMatch({}, "", "", ""));
  const Scene s = testing::makeTwoRemotesRoom();
  SimDetectorConfig c;
  c.false_positive_rate = 0.0;
  auto det = SimDetector::create(s, c);
  ASSERT_TRUE(det.hasValue());
  const auto sofa = blockImage(5, 20, 20, 80, 80);
  const double p = det->recall(3600, 0.0);
  EXPECT_NEAR(run(*det, sofa, "large grey couch", 5, 3000).hit, p, 0.03);
}

TEST(SimDetector, FalsePositivesAtTheConfiguredRateAndBoxesAreTight) {
  const Scene s = testing::makeTwoRemotesRoom();
  SimDetectorConfig c;
  c.false_positive_rate = 0.1;
  auto det = SimDetector::create(s, c);
  ASSERT_TRUE(det.hasValue());
  const auto img = blockImage(4, 30, 35, 70, 60);
  // Asking for "bed" (nothing of that kind visible): only spurious boxes.
  EXPECT_NEAR(run(*det, img, "bed", 9999, 4000).other, 0.1, 0.015);
  const EncoderInput in{{}, {img.data(), 100, 100}};
  std::vector<Detection> out;
  for (int i = 0; i < 50; ++i) {
    ASSERT_TRUE(det->detect(in, {"table"}, out).isOk());
    for (const auto& d : out) {
      if (d.instance_id != 4u) continue;
      EXPECT_EQ(d.box.x_min_px, 30);
      EXPECT_EQ(d.box.x_max_px, 70);
      EXPECT_EQ(d.box.y_min_px, 35);
      EXPECT_EQ(d.box.y_max_px, 60);
      EXPECT_EQ(d.label, "table");
      EXPECT_GT(d.score, 0.0f);
      EXPECT_LE(d.score, 1.0f);
    }
  }
}

TEST(SimDetector, RejectsBadInput) {
  const Scene s = testing::makeTwoRemotesRoom();
  auto det = SimDetector::create(s, SimDetectorConfig{});
  ASSERT_TRUE(det.hasValue());
  std::vector<Detection> out(3);
  EXPECT_EQ(det->detect(EncoderInput{}, {"table"}, out).code(), ErrorCode::kInvalidArgument);
  EXPECT_TRUE(out.empty());
  auto img = blockImage(4, 0, 0, 10, 10);
  img[5] = 12345u;
  EXPECT_EQ(det->detect({{}, {img.data(), 100, 100}}, {"table"}, out).code(),
            ErrorCode::kOutOfRange);
  // The scratch state was reset: a clean image still works.
  img[5] = 4u;
  EXPECT_TRUE(det->detect({{}, {img.data(), 100, 100}}, {"table"}, out).isOk());
  SimDetectorConfig c;
  c.max_recall = 1.5;
  EXPECT_EQ(SimDetector::create(s, c).status().code(), ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace divnav::sim
