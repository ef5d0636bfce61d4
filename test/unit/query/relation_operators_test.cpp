// Relation operators (issue 17): distance transform, penalty / reward / band maps and their use on
// S_comb, against small grids computed by hand.
#include "divnav/query/relation_operators.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace divnav {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

std::size_t at(const RelationGrid& g, int ix, int iy) {
  return static_cast<std::size_t>(iy) * static_cast<std::size_t>(g.size_x) +
         static_cast<std::size_t>(ix);
}

/// A mask with the given cells set (GCC's -Wnull-dereference does not see that a sized vector's
/// data is non-null when it is indexed inline; the helper checks the size once).
std::vector<std::uint8_t> maskOf(const RelationGrid& g,
                                 const std::vector<std::pair<int, int>>& cells) {
  std::vector<std::uint8_t> m(g.cells(), 0);
  if (m.empty()) return m;
  std::uint8_t* data = m.data();
  for (const auto& [ix, iy] : cells) data[at(g, ix, iy)] = 1;
  return m;
}

/// A scratch reserved for `g` (the reservation is checked).
RelationScratch reservedScratch(const RelationGrid& g) {
  RelationScratch scratch;
  EXPECT_TRUE(scratch.reserve(g.size_x, g.size_y).isOk());
  return scratch;
}

RelationOperatorConfig plainConfig() {
  RelationOperatorConfig c;
  c.beta = 0.5f;
  c.threshold = 0.5f;
  c.score_offset = 0.0f;
  return c;
}

// ---------------------------------------------------------------------------------------------
// Distance transform

TEST(RelationDistanceTransform, OneSeedGivesEuclideanDistancesByHand) {
  const RelationGrid g{5, 4, 0.5f};
  RelationScratch scratch = reservedScratch(g);
  const std::vector<std::uint8_t> mask = maskOf(g, {{1, 1}});
  std::vector<float> d(g.cells(), -1.0f);
  ASSERT_TRUE(distanceTransform(g, mask.data(), d.data(), scratch).isOk());
  EXPECT_EQ(d[at(g, 1, 1)], 0.0f);
  EXPECT_EQ(d[at(g, 2, 1)], 0.5f);                     // one cell
  EXPECT_EQ(d[at(g, 1, 3)], 1.0f);                     // two cells
  EXPECT_EQ(d[at(g, 4, 1)], 1.5f);                     // three cells
  EXPECT_EQ(d[at(g, 0, 0)], std::sqrt(2.0f) * 0.5f);   // diagonal
  EXPECT_EQ(d[at(g, 4, 3)], std::sqrt(13.0f) * 0.5f);  // (3, 2) away
  EXPECT_EQ(d[at(g, 3, 0)], std::sqrt(5.0f) * 0.5f);   // (2, 1) away
}

TEST(RelationDistanceTransform, NearestOfTwoSeeds) {
  const RelationGrid g{5, 4, 1.0f};
  RelationScratch scratch = reservedScratch(g);
  const std::vector<std::uint8_t> mask = maskOf(g, {{0, 0}, {4, 3}});
  std::vector<float> d(g.cells());
  ASSERT_TRUE(distanceTransform(g, mask.data(), d.data(), scratch).isOk());
  EXPECT_EQ(d[at(g, 4, 0)], 3.0f);             // 3 below (4, 3), 4 right of (0, 0)
  EXPECT_EQ(d[at(g, 0, 3)], 3.0f);             // 3 above (0, 0)
  EXPECT_EQ(d[at(g, 2, 1)], std::sqrt(5.0f));  // (2, 1) from (0, 0), (2, 2) from (4, 3)
  EXPECT_EQ(d[at(g, 3, 2)], std::sqrt(2.0f));  // (1, 1) from (4, 3)
}

TEST(RelationDistanceTransform, EmptyMaskIsInfinityEverywhere) {
  const RelationGrid g{3, 2, 0.1f};
  RelationScratch scratch = reservedScratch(g);
  std::vector<std::uint8_t> mask(g.cells(), 0);
  std::vector<float> d(g.cells(), 0.0f);
  ASSERT_TRUE(distanceTransform(g, mask.data(), d.data(), scratch).isOk());
  for (float v : d) EXPECT_EQ(v, kInf);
}

// The two-pass transform equals the brute-force one exactly (squared distances are integers).
TEST(RelationDistanceTransform, EqualsBruteForceOverSizesAndDensities) {
  std::mt19937 rng(17);
  const std::vector<std::pair<int, int>> sizes = {{1, 1},  {1, 7},   {7, 1},
                                                  {13, 9}, {31, 17}, {16, 16}};
  for (const auto& [sx, sy] : sizes) {
    for (const double density : {0.0, 0.02, 0.2, 0.7, 1.0}) {
      const RelationGrid g{sx, sy, 0.25f};
      RelationScratch scratch = reservedScratch(g);
      std::bernoulli_distribution coin(density);
      std::vector<std::uint8_t> mask(g.cells());
      for (auto& m : mask) m = coin(rng) ? 1 : 0;
      std::vector<float> fast(g.cells()), slow(g.cells());
      ASSERT_TRUE(distanceTransform(g, mask.data(), fast.data(), scratch).isOk());
      distanceTransformReference(g, mask.data(), slow.data());
      for (std::size_t c = 0; c < g.cells(); ++c) {
        ASSERT_EQ(fast[c], slow[c]) << sx << "x" << sy << " density " << density << " cell " << c;
      }
    }
  }
}

TEST(RelationDistanceTransform, RejectsAScratchOfAnotherSize) {
  const RelationGrid g{4, 4, 0.1f};
  RelationScratch scratch;
  std::vector<std::uint8_t> mask(g.cells(), 1);
  std::vector<float> d(g.cells(), 7.0f);
  EXPECT_EQ(distanceTransform(g, mask.data(), d.data(), scratch).code(),
            ErrorCode::kInvalidArgument);  // never reserved
  ASSERT_TRUE(scratch.reserve(4, 3).isOk());
  EXPECT_EQ(distanceTransform(g, mask.data(), d.data(), scratch).code(),
            ErrorCode::kInvalidArgument);
  for (float v : d) EXPECT_EQ(v, 7.0f);  // nothing written
  EXPECT_EQ(scratch.reserve(0, 3).code(), ErrorCode::kInvalidArgument);
}

// ---------------------------------------------------------------------------------------------
// Scalar shapes

TEST(RelationShapes, PenaltyRewardAndBandByHand) {
  EXPECT_EQ(negativePenalty(0.0f, 2.0f), 1.0f);
  EXPECT_EQ(negativePenalty(0.5f, 2.0f), 0.75f);
  EXPECT_EQ(negativePenalty(2.0f, 2.0f), 0.0f);
  EXPECT_EQ(negativePenalty(kInf, 2.0f), 0.0f);
  EXPECT_EQ(negativePenalty(0.0f, 0.0f), 1.0f);  // r = 0: inside only
  EXPECT_EQ(negativePenalty(0.1f, 0.0f), 0.0f);
  EXPECT_EQ(farReward(0.0f, 2.0f), 0.0f);
  EXPECT_EQ(farReward(0.5f, 2.0f), 0.25f);
  EXPECT_EQ(farReward(3.0f, 2.0f), 1.0f);
  EXPECT_EQ(farReward(kInf, 2.0f), 1.0f);
  EXPECT_EQ(betweenBand(1.0f, 1.0f, 2.0f), 1.0f);
  EXPECT_EQ(betweenBand(2.0f, 1.0f, 2.0f), 0.5f);
  EXPECT_EQ(betweenBand(3.0f, 1.0f, 2.0f), 0.0f);
  EXPECT_EQ(betweenBand(1.5f, 1.0f, 0.0f), 0.0f);                       // hard band
  EXPECT_EQ(segmentDistance(3, 0, 1, 2, 5, 2, 0.5f), 1.0f);             // above the middle: 2 cells
  EXPECT_EQ(segmentDistance(7, 2, 1, 2, 5, 2, 1.0f), 2.0f);             // beyond the end Q
  EXPECT_EQ(segmentDistance(0, 0, 1, 2, 1, 2, 1.0f), std::sqrt(5.0f));  // P == Q
}

// ---------------------------------------------------------------------------------------------
// Operators

TEST(RelationOperators, NotNearPenalisesLinearlyToTheRadius) {
  // 5 x 1 row, 1 m cells, X at ix = 2, r = 2 m, beta 0.5:
  // d = [2, 1, 0, 1, 2], penalty = [0, 0.5, 1, 0.5, 0], m = [1, 0.75, 0.5, 0.75, 1].
  const RelationGrid g{5, 1, 1.0f};
  RelationScratch scratch = reservedScratch(g);
  const std::vector<float> x = {0.0f, 0.2f, 0.9f, 0.4f, -0.3f};
  const std::vector<float> s = {2.0f, 2.0f, 2.0f, 2.0f, 2.0f};
  std::vector<float> out(5, 0.0f);
  RelationOperatorReport rep;
  ASSERT_TRUE(applyRelation(g, RelationKind::kNegativeProximity, {x.data(), nullptr}, 2.0f,
                            plainConfig(), scratch, s.data(), out.data(), &rep)
                  .isOk());
  EXPECT_EQ(out, (std::vector<float>{2.0f, 1.5f, 1.0f, 1.5f, 2.0f}));
  EXPECT_TRUE(rep.applied);
  EXPECT_EQ(rep.related_cells, 1u);
  EXPECT_EQ(rep.min_factor, 0.5f);
  EXPECT_EQ(scratch.factor()[1], 0.75f);
  EXPECT_EQ(scratch.distance()[4], 2.0f);
}

TEST(RelationOperators, ScoreOffsetAppliesToSPlusOne) {
  // Same row, offset 1 (raw dot products): (S + 1) * m - 1 with S = 1 -> [1, 0.5, 0, 0.5, 1].
  const RelationGrid g{5, 1, 1.0f};
  RelationScratch scratch = reservedScratch(g);
  const std::vector<float> x = {0.0f, 0.0f, 1.0f, 0.0f, 0.0f};
  std::vector<float> s(5, 1.0f);
  RelationOperatorConfig c = plainConfig();
  c.score_offset = 1.0f;
  ASSERT_TRUE(applyRelation(g, RelationKind::kNegativeProximity, {x.data(), nullptr}, 2.0f, c,
                            scratch, s.data(), s.data())  // in place
                  .isOk());
  EXPECT_EQ(s, (std::vector<float>{1.0f, 0.5f, 0.0f, 0.5f, 1.0f}));
}

TEST(RelationOperators, NotInARoomWithTheDefaultRadiusPenalisesOnlyItsCells) {
  // 4 x 3, room = the two left columns; r = 0 (config default), beta 0.5 -> m 0.5 inside, 1 out.
  const RelationGrid g{4, 3, 0.1f};
  RelationScratch scratch = reservedScratch(g);
  std::vector<float> room(g.cells(), 0.1f);
  for (int iy = 0; iy < 3; ++iy) room[at(g, 0, iy)] = room[at(g, 1, iy)] = 0.8f;
  std::vector<float> s(g.cells(), 4.0f);
  std::vector<float> out(g.cells(), 0.0f);
  ASSERT_TRUE(applyRelation(g, RelationKind::kNegativeContainment, {room.data(), nullptr}, -1.0f,
                            plainConfig(), scratch, s.data(), out.data())
                  .isOk());
  for (int iy = 0; iy < 3; ++iy) {
    EXPECT_EQ(out[at(g, 0, iy)], 2.0f);
    EXPECT_EQ(out[at(g, 1, iy)], 2.0f);
    EXPECT_EQ(out[at(g, 2, iy)], 4.0f);
    EXPECT_EQ(out[at(g, 3, iy)], 4.0f);
  }
}

TEST(RelationOperators, FarFromRewardsDistanceUpToSaturation) {
  // 6 x 1, 0.5 m cells, X at ix = 0, D = 2 m, beta 1: reward = [0, .25, .5, .75, 1, 1].
  const RelationGrid g{6, 1, 0.5f};
  RelationScratch scratch = reservedScratch(g);
  const std::vector<float> x = {0.7f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
  const std::vector<float> s(6, 4.0f);
  std::vector<float> out(6);
  RelationOperatorConfig c = plainConfig();
  c.beta = 1.0f;
  ASSERT_TRUE(applyRelation(g, RelationKind::kFarFrom, {x.data(), nullptr}, 2.0f, c, scratch,
                            s.data(), out.data())
                  .isOk());
  EXPECT_EQ(out, (std::vector<float>{0.0f, 1.0f, 2.0f, 3.0f, 4.0f, 4.0f}));
  // beta 0.5: m = 0.5 + 0.5 * reward = [0.5, 0.625, 0.75, 0.875, 1, 1].
  c.beta = 0.5f;
  ASSERT_TRUE(applyRelation(g, RelationKind::kFarFrom, {x.data(), nullptr}, 2.0f, c, scratch,
                            s.data(), out.data())
                  .isOk());
  EXPECT_EQ(out, (std::vector<float>{2.0f, 2.5f, 3.0f, 3.5f, 4.0f, 4.0f}));
}

TEST(RelationOperators, UnseenRelatedObjectLeavesTheMapUnchanged) {
  const RelationGrid g{3, 3, 0.1f};
  RelationScratch scratch = reservedScratch(g);
  const std::vector<float> x(g.cells(), 0.2f);  // nothing reaches the threshold 0.5
  std::vector<float> s = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  const std::vector<float> before = s;
  for (RelationKind k : {RelationKind::kNegativeProximity, RelationKind::kNegativeContainment,
                         RelationKind::kFarFrom}) {
    RelationOperatorReport rep;
    ASSERT_TRUE(applyRelation(g, k, {x.data(), nullptr}, 1.0f, plainConfig(), scratch, s.data(),
                              s.data(), &rep)
                    .isOk());
    EXPECT_FALSE(rep.applied);
    EXPECT_EQ(rep.related_cells, 0u);
    EXPECT_EQ(s, before) << relationKindName(k);
  }
}

TEST(RelationOperators, BetweenKeepsTheBandAroundThePeaksSegment) {
  // 7 x 5, 1 m cells; peak of X at (1, 2), of Y at (5, 2); w = 1 m, f = 2 m, beta 1, S = 2.
  const RelationGrid g{7, 5, 1.0f};
  RelationScratch scratch = reservedScratch(g);
  std::vector<float> x(g.cells(), 0.0f), y(g.cells(), 0.0f);
  x[at(g, 1, 2)] = 0.9f;
  x[at(g, 6, 4)] = 0.5f;  // a lower second bump does not move the peak
  y[at(g, 5, 2)] = 0.8f;
  const std::vector<float> s(g.cells(), 2.0f);
  std::vector<float> out(g.cells());
  RelationOperatorConfig c = plainConfig();
  c.beta = 1.0f;
  c.between_falloff_m = 2.0f;
  RelationOperatorReport rep;
  ASSERT_TRUE(applyRelation(g, RelationKind::kBetween, {x.data(), y.data()}, 1.0f, c, scratch,
                            s.data(), out.data(), &rep)
                  .isOk());
  EXPECT_TRUE(rep.applied);
  EXPECT_EQ(rep.peak_a, static_cast<std::int64_t>(at(g, 1, 2)));
  EXPECT_EQ(rep.peak_b, static_cast<std::int64_t>(at(g, 5, 2)));
  EXPECT_EQ(out[at(g, 3, 2)], 2.0f);  // on the segment
  EXPECT_EQ(out[at(g, 3, 1)], 2.0f);  // d = 1 = w
  EXPECT_EQ(out[at(g, 0, 2)], 2.0f);  // d = 1 to P
  EXPECT_EQ(out[at(g, 3, 0)], 1.0f);  // d = 2: band 1 - (2 - 1) / 2 = 0.5
  EXPECT_EQ(out[at(g, 3, 4)], 1.0f);
  // (6, 4): d = sqrt(1 + 4) to Q, band = 1 - (sqrt(5) - 1) / 2.
  EXPECT_FLOAT_EQ(out[at(g, 6, 4)], 2.0f * (1.0f - (std::sqrt(5.0f) - 1.0f) / 2.0f));
  // (0, 0): d = sqrt(1 + 4) to P, the same.
  EXPECT_FLOAT_EQ(out[at(g, 0, 0)], 2.0f * (1.0f - (std::sqrt(5.0f) - 1.0f) / 2.0f));
}

TEST(RelationOperators, BetweenTiesTakeTheFirstCellAndLowPeaksDoNothing) {
  const RelationGrid g{4, 1, 1.0f};
  RelationScratch scratch = reservedScratch(g);
  const std::vector<float> x = {0.3f, 0.6f, 0.6f, 0.1f};
  const std::vector<float> y = {0.6f, 0.0f, 0.0f, 0.6f};
  std::vector<float> s = {1.0f, 1.0f, 1.0f, 1.0f};
  RelationOperatorConfig c = plainConfig();
  c.between_min_peak = 0.5f;
  RelationOperatorReport rep;
  ASSERT_TRUE(
      relationFactor(g, RelationKind::kBetween, {x.data(), y.data()}, 0.0f, c, scratch, &rep)
          .isOk());
  EXPECT_EQ(rep.peak_a, 1);
  EXPECT_EQ(rep.peak_b, 0);
  c.between_min_peak = 0.7f;  // neither peak reaches it
  ASSERT_TRUE(applyRelation(g, RelationKind::kBetween, {x.data(), y.data()}, 0.0f, c, scratch,
                            s.data(), s.data(), &rep)
                  .isOk());
  EXPECT_FALSE(rep.applied);
  EXPECT_EQ(s, (std::vector<float>{1.0f, 1.0f, 1.0f, 1.0f}));
}

TEST(RelationOperators, TwoRelationsMultiplyTheirFactors) {
  // not near X (m = [0.5, 0.75, 1, 1]) then far from Y at ix = 3 with D = 3, beta 0.5
  // (m = [1, 0.8333, 0.6667, 0.5] exactly 0.5 + 0.5 d / 3): S = 6 -> 6 * m1 * m2.
  const RelationGrid g{4, 1, 1.0f};
  RelationScratch scratch = reservedScratch(g);
  const std::vector<float> x = {1.0f, 0.0f, 0.0f, 0.0f};
  const std::vector<float> y = {0.0f, 0.0f, 0.0f, 1.0f};
  std::vector<float> s(4, 6.0f);
  ASSERT_TRUE(applyRelation(g, RelationKind::kNegativeProximity, {x.data(), nullptr}, 2.0f,
                            plainConfig(), scratch, s.data(), s.data())
                  .isOk());
  ASSERT_TRUE(applyRelation(g, RelationKind::kFarFrom, {y.data(), nullptr}, 3.0f, plainConfig(),
                            scratch, s.data(), s.data())
                  .isOk());
  EXPECT_FLOAT_EQ(s[0], 6.0f * 0.5f * 1.0f);
  EXPECT_FLOAT_EQ(s[1], 6.0f * 0.75f * (0.5f + 0.5f * 2.0f / 3.0f));
  EXPECT_FLOAT_EQ(s[2], 6.0f * 1.0f * (0.5f + 0.5f * 1.0f / 3.0f));
  EXPECT_FLOAT_EQ(s[3], 6.0f * 1.0f * 0.5f);
}

// ---------------------------------------------------------------------------------------------
// Bad input: a clear error and nothing changed.

TEST(RelationOperators, BadInputIsAnErrorAndChangesNothing) {
  const RelationGrid g{3, 1, 1.0f};
  RelationScratch scratch = reservedScratch(g);
  std::vector<float> x = {1.0f, 0.0f, 0.0f};
  const std::vector<float> s = {1.0f, 2.0f, 3.0f};
  std::vector<float> out = {9.0f, 9.0f, 9.0f};
  const auto run = [&](RelationKind k, RelationMaps maps, float radius,
                       const RelationOperatorConfig& c, const RelationGrid& grid) {
    return applyRelation(grid, k, maps, radius, c, scratch, s.data(), out.data()).code();
  };
  const RelationOperatorConfig ok = plainConfig();
  EXPECT_EQ(run(RelationKind::kProximity, {x.data(), nullptr}, 1.0f, ok, g),
            ErrorCode::kInvalidArgument);
  EXPECT_EQ(run(RelationKind::kDirectional, {x.data(), nullptr}, 1.0f, ok, g),
            ErrorCode::kInvalidArgument);
  EXPECT_EQ(run(RelationKind::kOther, {x.data(), nullptr}, 1.0f, ok, g),
            ErrorCode::kInvalidArgument);
  EXPECT_EQ(run(RelationKind::kNegativeProximity, {nullptr, nullptr}, 1.0f, ok, g),
            ErrorCode::kInvalidArgument);
  EXPECT_EQ(run(RelationKind::kBetween, {x.data(), nullptr}, 1.0f, ok, g),
            ErrorCode::kInvalidArgument);
  EXPECT_EQ(run(RelationKind::kFarFrom, {x.data(), nullptr}, 0.0f, ok, g),
            ErrorCode::kInvalidArgument);  // saturation 0
  EXPECT_EQ(run(RelationKind::kFarFrom, {x.data(), nullptr}, std::nanf(""), ok, g),
            ErrorCode::kInvalidArgument);
  RelationOperatorConfig bad = ok;
  bad.beta = 1.5f;
  EXPECT_EQ(run(RelationKind::kNegativeProximity, {x.data(), nullptr}, 1.0f, bad, g),
            ErrorCode::kInvalidArgument);
  bad = ok;
  bad.far_saturation_m = 0.0f;
  EXPECT_EQ(run(RelationKind::kFarFrom, {x.data(), nullptr}, -1.0f, bad, g),
            ErrorCode::kInvalidArgument);
  EXPECT_EQ(run(RelationKind::kNegativeProximity, {x.data(), nullptr}, 1.0f, ok,
                RelationGrid{3, 2, 1.0f}),
            ErrorCode::kInvalidArgument);  // scratch is 3 x 1
  EXPECT_EQ(run(RelationKind::kNegativeProximity, {x.data(), nullptr}, 1.0f, ok,
                RelationGrid{3, 1, 0.0f}),
            ErrorCode::kInvalidArgument);
  x[1] = std::nanf("");
  EXPECT_EQ(run(RelationKind::kNegativeProximity, {x.data(), nullptr}, 1.0f, ok, g),
            ErrorCode::kNonFinite);
  x[1] = 0.0f;
  std::vector<float> s_bad = {1.0f, kInf, 3.0f};
  EXPECT_EQ(applyRelation(g, RelationKind::kNegativeProximity, {x.data(), nullptr}, 1.0f, ok,
                          scratch, s_bad.data(), out.data())
                .code(),
            ErrorCode::kNonFinite);
  EXPECT_EQ(out, (std::vector<float>{9.0f, 9.0f, 9.0f}));
}

TEST(RelationOperators, RelativeThreshold) {
  const std::vector<float> m = {-0.5f, 0.5f, 1.5f};
  auto t = relativeThreshold(m.data(), m.size(), 0.75f);
  ASSERT_TRUE(t.hasValue());
  EXPECT_EQ(*t, 1.0f);  // -0.5 + 0.75 * 2
  EXPECT_EQ(relativeThreshold(m.data(), m.size(), 1.5f).status().code(),
            ErrorCode::kInvalidArgument);
  EXPECT_EQ(relativeThreshold(m.data(), 0, 0.5f).status().code(), ErrorCode::kInvalidArgument);
  const std::vector<float> nan = {0.0f, std::nanf("")};
  EXPECT_EQ(relativeThreshold(nan.data(), 2, 0.5f).status().code(), ErrorCode::kNonFinite);
}

}  // namespace
}  // namespace divnav
