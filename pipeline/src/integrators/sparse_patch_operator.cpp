#include "divnav/integrators/sparse_patch_operator.hpp"

#include <cholmod.h>

#include <Eigen/Core>
#include <algorithm>
#include <string>

namespace divnav {

void multiplyCsr(const SparsePatchOperator& A, const float* E, int dim, float* out) noexcept {
  using Vec = Eigen::Map<Eigen::VectorXf>;
  using ConstVec = Eigen::Map<const Eigen::VectorXf>;
  for (int r = 0; r < A.rows; ++r) {
    Vec o(out + static_cast<std::size_t>(r) * dim, dim);
    o.setZero();
    for (std::int32_t k = A.row_ptr[r]; k < A.row_ptr[r + 1]; ++k) {
      o += A.val[k] * ConstVec(E + static_cast<std::size_t>(A.col[k]) * dim, dim);
    }
  }
}

void multiplyReference(const SparsePatchOperator& A, const float* E, int dim, float* out) {
  for (int r = 0; r < A.rows; ++r) {
    for (int j = 0; j < dim; ++j) {
      double acc = 0.0;
      for (std::int32_t k = A.row_ptr[r]; k < A.row_ptr[r + 1]; ++k) {
        acc += static_cast<double>(A.val[k]) * E[static_cast<std::size_t>(A.col[k]) * dim + j];
      }
      out[static_cast<std::size_t>(r) * dim + j] = static_cast<float>(acc);
    }
  }
}

struct CholmodMultiplier::Impl {
  cholmod_common common;
  std::vector<double> x;  // E transposed: column-major patches x dim
  std::vector<double> y;  // result: column-major rows x dim
  Impl() {
    cholmod_start(&common);
    common.print = 0;
  }
  ~Impl() { cholmod_finish(&common); }
};

CholmodMultiplier::CholmodMultiplier() : impl_(std::make_unique<Impl>()) {}
CholmodMultiplier::~CholmodMultiplier() = default;
CholmodMultiplier::CholmodMultiplier(CholmodMultiplier&&) noexcept = default;
CholmodMultiplier& CholmodMultiplier::operator=(CholmodMultiplier&&) noexcept = default;

Status CholmodMultiplier::multiply(const SparsePatchOperator& A, const float* E, int dim,
                                   float* out) {
  if (A.rows == 0) return Status::ok();
  cholmod_common* c = &impl_->common;
  // Our CSR of W (rows x cols) is exactly the CSC of W^T (cols x rows).
  const std::size_t nnz = A.nonZeros();
  cholmod_sparse* wt =
      cholmod_allocate_sparse(static_cast<std::size_t>(A.cols), static_cast<std::size_t>(A.rows),
                              std::max<std::size_t>(nnz, 1), /*sorted=*/0,
                              /*packed=*/1, /*stype=*/0, CHOLMOD_REAL, c);
  if (wt == nullptr) return {ErrorCode::kInternal, "cholmod_allocate_sparse failed"};
  auto* p = static_cast<int*>(wt->p);
  auto* i = static_cast<int*>(wt->i);
  auto* x = static_cast<double*>(wt->x);
  std::copy(A.row_ptr.begin(), A.row_ptr.begin() + A.rows + 1, p);
  std::copy(A.col.begin(), A.col.end(), i);
  std::copy(A.val.begin(), A.val.end(), x);

  const std::size_t P = A.cols;
  const std::size_t R = A.rows;
  impl_->x.resize(P * dim);
  impl_->y.resize(R * dim);
  for (std::size_t patch = 0; patch < P; ++patch) {
    for (int k = 0; k < dim; ++k) impl_->x[patch + P * k] = E[patch * dim + k];
  }
  cholmod_dense X{};
  X.nrow = P;
  X.ncol = static_cast<std::size_t>(dim);
  X.nzmax = P * dim;
  X.d = P;
  X.x = impl_->x.data();
  X.xtype = CHOLMOD_REAL;
  X.dtype = CHOLMOD_DOUBLE;
  cholmod_dense Y = X;
  Y.nrow = R;
  Y.nzmax = R * dim;
  Y.d = R;
  Y.x = impl_->y.data();
  double alpha[2] = {1.0, 0.0};
  double beta[2] = {0.0, 0.0};
  const int ok = cholmod_sdmult(wt, /*transpose=*/1, alpha, beta, &X, &Y, c);
  cholmod_free_sparse(&wt, c);
  if (!ok) {
    return {ErrorCode::kInternal,
            "cholmod_sdmult failed (status " + std::to_string(c->status) + ")"};
  }
  for (std::size_t r = 0; r < R; ++r) {
    for (int k = 0; k < dim; ++k) out[r * dim + k] = static_cast<float>(impl_->y[r + R * k]);
  }
  return Status::ok();
}

}  // namespace divnav
