#include "divnav/map/grid_geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace divnav {
namespace {

TEST(GridGeometry, CellOfWorldPoint) {
  GridGeometry g;  // 600 x 600 @ 0.1 m
  EXPECT_EQ(g.cellAt(0.0, 0.0), (CellIndex{300, 300}));
  EXPECT_EQ(g.cellAt(-0.01, -0.01), (CellIndex{299, 299}));
  EXPECT_EQ(g.cellAt(1.25, -2.0), (CellIndex{312, 280}));
  EXPECT_EQ(g.cellAt(-30.0, -30.0), (CellIndex{0, 0}));
  EXPECT_FALSE(g.cellAt(30.0, 0.0).has_value());  // [-30, 30): 30 is outside
  EXPECT_EQ(g.cellAt(29.99, 29.99), (CellIndex{599, 599}));
}

TEST(GridGeometry, RejectsNonFiniteAndHugeWithoutUB) {
  GridGeometry g;
  EXPECT_FALSE(g.cellAt(std::nan(""), 0.0).has_value());
  EXPECT_FALSE(g.cellAt(0.0, std::numeric_limits<double>::infinity()).has_value());
  EXPECT_FALSE(g.cellAt(1e9, 0.0).has_value());
  EXPECT_FALSE(g.cellAt(-1e300, 0.0).has_value());
}

TEST(GridGeometry, LinearIndexAndCentres) {
  GridGeometry g{300, 200, 0.2};
  const CellIndex c{7, 11};
  EXPECT_EQ(g.linear(c), 11 * 300 + 7);
  EXPECT_EQ(g.fromLinear(g.linear(c)), c);
  EXPECT_DOUBLE_EQ(g.centerX(150), 0.1);
  EXPECT_DOUBLE_EQ(g.centerY(99), -0.1);
  EXPECT_EQ(g.cellAt(g.centerX(7), g.centerY(11)), c);
}

}  // namespace
}  // namespace divnav
