#include "holdfast/gen/box_qp_offline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include "scalar_rounding.hpp"

namespace holdfast::gen {

BoxQpOffline ComputeBoxQpOffline(const Eigen::MatrixXd& hessian, ScalarType scalar) {
  static_assert(std::numeric_limits<long double>::digits > std::numeric_limits<double>::digits,
                "ComputeBoxQpOffline(): needs a long double wider than double (x86-64 or aarch64 hosts). Fix: "
                "run it on such a host");
  const Eigen::Index n = hessian.rows();
  if (n == 0 || hessian.cols() != n) {
    throw std::invalid_argument(fmt::format(
        "ComputeBoxQpOffline(): H is {}x{}. Fix: pass the QP's square, non-empty Hessian", n, hessian.cols()));
  }
  const bool is_float = scalar == ScalarType::kFloat;
  double largest = 0.0;
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const double v = hessian(i, j);
      if (!std::isfinite(v) || (is_float && std::fabs(v) > std::numeric_limits<float>::max())) {
        throw std::invalid_argument(fmt::format("ComputeBoxQpOffline(): H({}, {}) = {} is not finite{}. Fix: scale the QP",
                                                i, j, v, is_float ? " in float" : ""));
      }
      largest = std::max(largest, std::fabs(v));
    }
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j + 1; i < n; ++i) {
      if (std::fabs(hessian(i, j) - hessian(j, i)) > 1e-12 * largest) {
        throw std::invalid_argument(fmt::format(
            "ComputeBoxQpOffline(): H is not symmetric: H({0}, {1}) = {2} but H({1}, {0}) = {3}. Fix: pass (H + Hᵀ)/2 "
            "(the QP's objective is unchanged)",
            i, j, hessian(i, j), hessian(j, i)));
      }
    }
  }
  BoxQpOffline off;
  off.hessian = StoredInScalar(hessian, is_float);
  // The solver's certificate assumes the stored H is exactly symmetric (its maps read both halves).
  off.hessian = (0.5 * (off.hessian + off.hessian.transpose())).eval();
  off.hessian = StoredInScalar(off.hessian, is_float);

  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(off.hessian, Eigen::EigenvaluesOnly);
  const double lambda_min = eigen.eigenvalues().minCoeff();
  const double lambda_max = eigen.eigenvalues().maxCoeff();
  if (!(lambda_min > 0.0)) {
    throw std::invalid_argument(fmt::format(
        "ComputeBoxQpOffline(): H{} is not positive definite (smallest eigenvalue {:.3g}, largest {:.3g}). Fix: the "
        "solver needs a strictly convex QP: add a small multiple of the identity{}",
        is_float ? " rounded to float" : "", lambda_min, lambda_max, is_float ? ", or use double" : ""));
  }
  off.min_eigenvalue = RoundDownTo(lambda_min * (1.0 - 1e-9), is_float);
  off.max_eigenvalue = RoundUpTo(lambda_max * (1.0 + 1e-9), is_float);
  if (!(off.min_eigenvalue > 0.0)) {
    throw std::invalid_argument(fmt::format(
        "ComputeBoxQpOffline(): λ_min(H) = {:.3g} underflows in the scalar. Fix: scale the QP", lambda_min));
  }

  using LongMatrix = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  const Eigen::LLT<LongMatrix> llt(off.hessian.cast<long double>());
  const LongMatrix inverse = llt.solve(LongMatrix::Identity(n, n));
  const LongMatrix symmetric = 0.5L * (inverse + inverse.transpose());
  // Rounded once, straight from long double into the scalar.
  off.inverse_hessian = is_float ? Eigen::MatrixXd(symmetric.cast<float>().cast<double>()) : Eigen::MatrixXd(symmetric.cast<double>());
  off.hessian_norm = RowSumNormUpTo(off.hessian, is_float);
  return off;
}

}  // namespace holdfast::gen
