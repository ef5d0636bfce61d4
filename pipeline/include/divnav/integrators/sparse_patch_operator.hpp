#pragma once
/// @file sparse_patch_operator.hpp
/// The per-frame sparse (cells x patches) weight matrix W and its product with the dense
/// (patches x f) patch matrix E: F_new = W E, without ever materialising an H x W x f tensor.

#include <cstdint>
#include <memory>
#include <vector>

#include "divnav/core/status.hpp"

namespace divnav {

/// CSR matrix: row r's non-zeros are col[row_ptr[r] .. row_ptr[r+1]) with values val[...].
struct SparsePatchOperator {
  int rows = 0;
  int cols = 0;
  std::vector<std::int32_t> row_ptr{0};
  std::vector<std::int32_t> col;
  std::vector<float> val;

  void clear() noexcept {
    rows = 0;
    row_ptr.assign(1, 0);  // no reallocation once capacity is there
    col.clear();
    val.clear();
  }
  std::size_t nonZeros() const noexcept { return val.size(); }
};

/// out (A.rows x dim, row-major) = A * E, E (A.cols x dim, row-major). Float, vectorised (Eigen).
/// No allocation. @pre out has A.rows * dim floats.
void multiplyCsr(const SparsePatchOperator& A, const float* E, int dim, float* out) noexcept;

/// Straightforward reference: double accumulation, one output element at a time.
void multiplyReference(const SparsePatchOperator& A, const float* E, int dim, float* out);

/// SuiteSparse CHOLMOD path: cholmod_sdmult in double precision (CHOLMOD 4/5 has no single
/// precision), with the transposes CHOLMOD's column-major dense matrices need. Keeps its workspace.
/// NOT thread safe.
class CholmodMultiplier {
 public:
  CholmodMultiplier();
  ~CholmodMultiplier();
  CholmodMultiplier(const CholmodMultiplier&) = delete;
  CholmodMultiplier& operator=(const CholmodMultiplier&) = delete;
  CholmodMultiplier(CholmodMultiplier&&) noexcept;
  CholmodMultiplier& operator=(CholmodMultiplier&&) noexcept;

  Status multiply(const SparsePatchOperator& A, const float* E, int dim, float* out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace divnav
