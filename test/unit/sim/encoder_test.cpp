// SIMULATION ONLY: the simulated vision-language space, text and patch encoders.
#include "divnav/sim/sim_vision_language_encoder.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "divnav/sim/agent.hpp"
#include "divnav/sim/renderer.hpp"
#include "sim_test_scenes.hpp"

namespace divnav::sim {
namespace {

class SimEncoderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scene_ = testing::makeTwoRemotesRoom();
    auto e = SimVisionLanguageEncoder::create(scene_, SimEncoderConfig{});
    ASSERT_TRUE(e.hasValue()) << e.status().toString();
    encoder_.emplace(std::move(*e));
  }
  std::vector<float> text(std::string_view phrase) {
    std::vector<float> v(static_cast<std::size_t>(encoder_->dim()));
    EXPECT_TRUE(encoder_->encode(phrase, v).isOk()) << phrase;
    return v;
  }
  float sim(std::string_view a, std::string_view b) { return dot(text(a), text(b)); }

  Scene scene_;
  std::optional<SimVisionLanguageEncoder> encoder_;
};

TEST_F(SimEncoderTest, TextEmbeddingsAreUnitAndDeterministic) {
  for (const char* p : {"towel", "a couch", "the blue rug", "mantel clock", "zxqv wibble",
                        "remote on the table", "bathroom"}) {
    const auto v = text(p);
    EXPECT_NEAR(dot(v, v), 1.0f, 1e-5f) << p;
    EXPECT_EQ(v, text(p));
  }
  EXPECT_EQ(encoder_->dim(), 768);
}

TEST_F(SimEncoderTest, SpaceHasTheDesignedStructure) {
  EXPECT_GT(sim("sofa", "couch"), 0.9f);                                // synonyms
  EXPECT_LT(sim("sofa", "toilet"), 0.3f);                               // unrelated
  EXPECT_GT(sim("sofa", "armchair"), sim("sofa", "toilet") + 0.15f);    // same group
  EXPECT_GT(sim("bathroom", "towel"), sim("bathroom", "sofa") + 0.1f);  // room ~ typical objects
  EXPECT_GT(sim("bathroom", "toilet"), sim("bathroom", "laptop") + 0.1f);
  // Fine-grained names only partly known: closer to their base than to others, far from 1.
  const float fine = sim("mantel clock", "clock");
  EXPECT_GT(fine, 0.25f);
  EXPECT_LT(fine, 0.9f);
  EXPECT_GT(fine, sim("mantel clock", "towel") + 0.15f);
  // Attributes compose: "blue rug" is nearer "rug" than "blue" is, and nearer "blue" than "rug" is.
  EXPECT_GT(sim("blue rug", "rug"), 0.8f);
  EXPECT_GT(sim("blue rug", "blue"), sim("rug", "blue") + 0.2f);
  // Unknown words hash to unrelated directions.
  EXPECT_LT(std::abs(sim("zxqv", "wibble")), 0.2f);
}

TEST_F(SimEncoderTest, TextRejectsBadInputs) {
  std::vector<float> v(static_cast<std::size_t>(encoder_->dim()), 7.0f);
  EXPECT_EQ(encoder_->encode("", v).code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(encoder_->encode("the of a", v).code(), ErrorCode::kInvalidArgument);
  std::vector<float> small(10);
  EXPECT_EQ(encoder_->encode("towel", small).code(), ErrorCode::kSizeMismatch);
}

TEST_F(SimEncoderTest, PatchesAreUnitAndMatchWhatTheyShow) {
  auto r = Renderer::create(scene_, RendererConfig{});
  ASSERT_TRUE(r.hasValue());
  SimFrame f;
  // Stand south-west of the table and look at it across open floor.
  ASSERT_TRUE(r->render(cameraPose({0.3, 0.6, std::atan2(1.4, 1.2)}, AgentConfig{}), f).isOk());
  PatchGrid grid;
  ASSERT_TRUE(encoder_->encode(f.encoderInput(), grid).isOk());
  EXPECT_EQ(grid.grid_rows, 24);
  EXPECT_EQ(grid.grid_cols, 24);
  EXPECT_TRUE(grid.view().validate().isOk());
  for (std::size_t p = 0; p < grid.view().patchCount(); ++p) {
    const std::span<const float> e(grid.view().patch(p), 768);
    EXPECT_NEAR(dot(e, e), 1.0f, 1e-4f);
  }
  // A patch covered only by the floor is closer to "floor" than to "table" or "remote".
  const auto q_floor = text("floor"), q_table = text("table");
  const int W = f.width_px, H = f.height_px;
  int floor_patches = 0, table_patches = 0;
  for (int pr = 0; pr < 24; ++pr) {
    for (int pc = 0; pc < 24; ++pc) {
      std::set<std::uint32_t> ids;
      for (int v = pr * H / 24; v < (pr + 1) * H / 24; ++v) {
        for (int u = pc * W / 24; u < (pc + 1) * W / 24; ++u) {
          ids.insert(f.instance_id[static_cast<std::size_t>(v) * W + u]);
        }
      }
      if (ids.size() != 1) continue;
      const std::span<const float> e(grid.view().patch(static_cast<std::size_t>(pr) * 24 + pc),
                                     768);
      if (*ids.begin() == 1u) {
        EXPECT_GT(dot(e, q_floor), dot(e, q_table) + 0.2f);
        ++floor_patches;
      } else if (*ids.begin() == 4u) {
        EXPECT_GT(dot(e, q_table), dot(e, q_floor) + 0.2f);
        ++table_patches;
      }
    }
  }
  EXPECT_GT(floor_patches, 20);
  EXPECT_GT(table_patches, 5);
}

// Issue 4's S_comb acceptance at patch level: with Q = {remote, table}, S_comb = 0.9 min + 0.1 max
// peaks on the remote that lies on the table, not on the one on the sofa, although "remote"
// alone cannot tell them apart. (The map-level version needs divnav_map's integrator.)
TEST_F(SimEncoderTest, CombinedScorePeaksAtTheRemoteOnTheTable) {
  auto r = Renderer::create(scene_, RendererConfig{});
  ASSERT_TRUE(r.hasValue());
  const auto q_remote = text("remote"), q_table = text("table");
  int table_wins = 0, trials = 0;
  for (const double x : {0.3, 0.6}) {
    for (const double y : {1.4, 2.0, 2.6}) {
      // Look at the midpoint between the remotes so both are visible.
      const double yaw = std::atan2(2.0 - y, 3.1 - x);
      SimFrame f;
      ASSERT_TRUE(r->render(cameraPose({x, y, yaw}, AgentConfig{}), f).isOk());
      PatchGrid grid;
      ASSERT_TRUE(encoder_->encode(f.encoderInput(), grid).isOk());
      float best = -10.0f;
      std::size_t best_patch = 0;
      for (std::size_t p = 0; p < grid.view().patchCount(); ++p) {
        const std::span<const float> e(grid.view().patch(p), 768);
        const float s1 = dot(e, q_remote), s2 = dot(e, q_table);
        const float comb = 0.9f * std::min(s1, s2) + 0.1f * std::max(s1, s2);
        if (comb > best) {
          best = comb;
          best_patch = p;
        }
      }
      // Which remote is in the winning patch?
      const int pr = static_cast<int>(best_patch / 24), pc = static_cast<int>(best_patch % 24);
      bool has_table_remote = false, has_sofa_remote = false;
      for (int v = pr * f.height_px / 24; v < (pr + 1) * f.height_px / 24; ++v) {
        for (int u = pc * f.width_px / 24; u < (pc + 1) * f.width_px / 24; ++u) {
          const auto id = f.instance_id[static_cast<std::size_t>(v) * f.width_px + u];
          has_table_remote = has_table_remote || id == 6u;
          has_sofa_remote = has_sofa_remote || id == 7u;
        }
      }
      table_wins += has_table_remote && !has_sofa_remote;
      ++trials;
    }
  }
  EXPECT_EQ(table_wins, trials);
}

TEST_F(SimEncoderTest, PatchEncoderRejectsBadInputsAndLeavesOutputAlone) {
  PatchGrid grid;
  EncoderInput no_labels;
  EXPECT_EQ(encoder_->encode(no_labels, grid).code(), ErrorCode::kInvalidArgument);
  std::vector<std::uint32_t> labels(64 * 64, 1u);
  labels[100] = 999u;  // not an instance
  EncoderInput bad{{}, {labels.data(), 64, 64}};
  EXPECT_EQ(encoder_->encode(bad, grid).code(), ErrorCode::kOutOfRange);
  EXPECT_TRUE(grid.data.empty());
  std::vector<std::uint32_t> tiny(10 * 10, 1u);
  EncoderInput small{{}, {tiny.data(), 10, 10}};
  EXPECT_EQ(encoder_->encode(small, grid).code(), ErrorCode::kInvalidArgument);
  SimEncoderConfig c;
  c.grid_rows = 0;
  EXPECT_EQ(SimVisionLanguageEncoder::create(scene_, c).status().code(),
            ErrorCode::kInvalidArgument);
}

TEST_F(SimEncoderTest, SameSeedSamePatches) {
  std::vector<std::uint32_t> labels(128 * 128);
  for (std::size_t i = 0; i < labels.size(); ++i) labels[i] = static_cast<std::uint32_t>(i % 7);
  const EncoderInput in{{}, {labels.data(), 128, 128}};
  auto other = SimVisionLanguageEncoder::create(scene_, SimEncoderConfig{});
  ASSERT_TRUE(other.hasValue());
  PatchGrid a, b;
  ASSERT_TRUE(encoder_->encode(in, a).isOk());
  ASSERT_TRUE(other->encode(in, b).isOk());
  EXPECT_EQ(a.data, b.data);
  PatchGrid c;
  ASSERT_TRUE(encoder_->encode(in, c).isOk());  // second frame: new noise
  EXPECT_NE(a.data, c.data);
}

}  // namespace
}  // namespace divnav::sim
