// Steady state of the YOLO decode (issue 18): once its scratch has grown, decode + NMS allocate
// nothing (malloc interposed; label nosan).
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "divnav/models/yolo_decode.hpp"
#include "malloc_counter.hpp"

namespace divnav::models {
namespace {

TEST(YoloDecodeAllocation, NoAllocationOnceWarm) {
  YoloDecodeConfig c;
  c.num_classes = 80;
  c.input_width_px = 320;
  c.input_height_px = 256;
  c.score_threshold = 0.3f;
  auto dec = YoloDecoder::create(c);
  ASSERT_TRUE(dec.hasValue());
  const int channels = 4 * 16 + 80, anchors = 40 * 32 + 20 * 16 + 10 * 8;
  std::vector<float> head(static_cast<std::size_t>(channels) * anchors);
  std::mt19937 rng(1);
  std::normal_distribution<float> n01(0.0f, 1.0f);
  for (float& v : head) v = n01(rng) - 1.0f;
  YoloTensorView view;
  view.data = head.data();
  view.rank = 3;
  view.dims = {1, channels, anchors, 0, 0};
  std::vector<std::uint8_t> mask(80, 0);
  mask[3] = mask[41] = 1;
  std::vector<YoloBox> out;
  const InputTransform t{0.5f, 0.5f, 0.0f, 8.0f};
  ASSERT_TRUE(dec->decode({&view, 1}, mask, t, 640, 480, out).isOk());  // warm-up
  ASSERT_GT(out.size(), 0u);
  long allocations = 0;
  for (int frame = 0; frame < 3; ++frame) {
    divnav::testing::CountAllocations count;
    const Status s = dec->decode({&view, 1}, mask, t, 640, 480, out);
    allocations += count.count();
    ASSERT_TRUE(s.isOk());
  }
  EXPECT_EQ(allocations, 0);
}

}  // namespace
}  // namespace divnav::models
