#include "divnav/core/patch_grid.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <vector>

namespace divnav {
namespace {

TEST(PatchGrid, ValidatesSizesAndValues) {
  std::vector<float> data(2 * 3 * 4, 0.5f);
  PatchGridView grid{data.data(), 2, 3, 4};
  EXPECT_TRUE(grid.validate().isOk());
  EXPECT_EQ(grid.patchCount(), 6u);
  EXPECT_EQ(grid.patch(1), data.data() + 4);

  data[7] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(grid.validate().code(), ErrorCode::kNonFinite);
  data[7] = 0.5f;
  for (int k = 0; k < 4; ++k) data[8 + k] = 0.0f;  // patch 2 all zero
  EXPECT_EQ(grid.validate().code(), ErrorCode::kInvalidArgument);

  PatchGridView empty{};
  EXPECT_FALSE(empty.validate().isOk());
}

}  // namespace
}  // namespace divnav
