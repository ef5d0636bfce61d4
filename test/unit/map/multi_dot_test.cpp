#include "divnav/query/multi_dot.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "synthetic_frames.hpp"

namespace divnav {
namespace {

TEST(MultiDot, ExactOnIntegerValuesOverSizes) {
  for (int dim : {1, 7, 8, 9, 64, 100, 768}) {
    for (int count : {1, 2, 3, 4, 5, 7, 9}) {
      std::vector<float> f(dim), q(static_cast<std::size_t>(count) * dim);
      for (int k = 0; k < dim; ++k)
        f[k] = static_cast<float>(static_cast<int>(testing::hashUniform(k + dim) * 10));
      for (std::size_t i = 0; i < q.size(); ++i)
        q[i] = static_cast<float>(static_cast<int>(testing::hashUniform(i * 3 + 1) * 10));
      std::vector<float> fast(count), ref(count);
      multiDot(f.data(), q.data(), count, dim, fast.data());
      multiDotReference(f.data(), q.data(), count, dim, ref.data());
      ASSERT_EQ(fast, ref) << dim << " " << count;
    }
  }
}

TEST(MultiDot, CloseOnRealValues) {
  const int dim = 768;
  std::vector<float> f(dim), q(3 * dim);
  for (int k = 0; k < dim; ++k) f[k] = testing::hashUniform(k) * 0.036f;
  for (int i = 0; i < 3 * dim; ++i) q[i] = testing::hashUniform(i + 5000) * 0.036f;
  std::vector<float> fast(3), ref(3);
  multiDot(f.data(), q.data(), 3, dim, fast.data());
  multiDotReference(f.data(), q.data(), 3, dim, ref.data());
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(fast[j], ref[j], 1e-6);
}

}  // namespace
}  // namespace divnav
