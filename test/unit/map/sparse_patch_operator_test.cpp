#include "divnav/integrators/sparse_patch_operator.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "synthetic_frames.hpp"

namespace divnav {
namespace {

/// Integer-valued random CSR (faiss' trick: small integers make float sums exact in any order).
SparsePatchOperator randomIntegerOperator(int rows, int cols, int per_row, std::uint64_t seed) {
  SparsePatchOperator A;
  A.cols = cols;
  for (int r = 0; r < rows; ++r) {
    for (int j = 0; j < per_row; ++j) {
      const int col =
          static_cast<int>((testing::hashUniform(seed + r * 131 + j) + 1.0f) * 0.5f * cols) % cols;
      A.col.push_back(col);
      A.val.push_back(
          static_cast<float>(static_cast<int>(testing::hashUniform(seed * 7 + r * 31 + j) * 8)));
    }
    A.row_ptr.push_back(static_cast<int>(A.col.size()));
    ++A.rows;
  }
  return A;
}

class SparseProductSweep : public ::testing::TestWithParam<std::tuple<int, int, int>> {};

TEST_P(SparseProductSweep, CsrAndCholmodEqualReferenceExactly) {
  const auto [rows, cols, dim] = GetParam();
  const auto A = randomIntegerOperator(rows, cols, 6, rows * 1000 + dim);
  std::vector<float> E(static_cast<std::size_t>(cols) * dim);
  for (std::size_t i = 0; i < E.size(); ++i)
    E[i] = static_cast<float>(static_cast<int>(testing::hashUniform(i + 99) * 16));
  std::vector<float> ref(static_cast<std::size_t>(rows) * dim), csr(ref.size(), -1),
      chol(ref.size(), -1);
  multiplyReference(A, E.data(), dim, ref.data());
  multiplyCsr(A, E.data(), dim, csr.data());
  CholmodMultiplier cholmod;
  ASSERT_TRUE(cholmod.multiply(A, E.data(), dim, chol.data()).isOk());
  for (std::size_t i = 0; i < ref.size(); ++i) {
    ASSERT_EQ(csr[i], ref[i]) << i;
    ASSERT_EQ(chol[i], ref[i]) << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, SparseProductSweep,
                         ::testing::Values(std::tuple{1, 1, 1}, std::tuple{7, 5, 3},
                                           std::tuple{50, 576, 17}, std::tuple{300, 576, 768},
                                           std::tuple{33, 64, 65}));

TEST(SparsePatchOperator, EmptyOperatorIsFine) {
  SparsePatchOperator A;
  A.cols = 4;
  std::vector<float> E(16, 1.0f);
  CholmodMultiplier cholmod;
  EXPECT_TRUE(cholmod.multiply(A, E.data(), 4, nullptr).isOk());
  multiplyCsr(A, E.data(), 4, nullptr);
}

}  // namespace
}  // namespace divnav
