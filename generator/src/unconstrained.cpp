#include "holdfast/gen/unconstrained.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <fmt/format.h>

namespace holdfast::gen {

// K is solved in long double and its error bound takes the long-double solve as the reference for
// the rounding of K to double (the `representation` term): with a long double no wider than
// double that term is 0 and the bound is wrong, not merely loose.
static_assert(std::numeric_limits<long double>::digits > std::numeric_limits<double>::digits,
              "ComputeUnconstrainedMap() needs a long double wider than double (x86-64: 64-bit mantissa, "
              "AArch64/RISC-V Linux: 113); this compiler's long double is double (MSVC, Apple arm64, "
              "-mlong-double-64). Fix: build the generator on such a host, or replace long double in "
              "generator/src/unconstrained.cpp by a wider type (__float128 or double-double)");

UnconstrainedMap ComputeUnconstrainedMap(const CondensedQp& qp, double unit_roundoff) {
  using LongMatrix = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  const int nz = static_cast<int>(qp.hessian.rows());
  const int nx = qp.num_states;
  const int nw = static_cast<int>(qp.preview_map.cols());
  const int nd = static_cast<int>(qp.disturbance_map.cols());
  const int m = 2 * nx + nw + nd;
  Eigen::MatrixXd F(nz, m + 1);
  F.leftCols(2 * nx + nw) << qp.state_map, qp.reference_map, qp.preview_map;
  if (nd > 0) F.middleCols(2 * nx + nw, nd) = qp.disturbance_map;
  F.col(m) = qp.constant_term;
  const LongMatrix H = qp.hessian.cast<long double>();
  const Eigen::LLT<LongMatrix> llt(H);
  if (llt.info() != Eigen::Success) {
    throw std::runtime_error("ComputeUnconstrainedMap(): H is not positive definite in long double");
  }
  const LongMatrix F_long = F.cast<long double>();
  const LongMatrix K_long = -llt.solve(F_long);
  // Residual of the long-double solve, mapped back: |K_long − K_exact| ≤ ‖H⁻¹‖ ‖H K_long + F‖.
  const long double residual = (H * K_long + F_long).cwiseAbs().maxCoeff();
  const double solve_error = static_cast<double>(residual / static_cast<long double>(qp.eigenvalue_min)) *
                             std::sqrt(static_cast<double>(nz)) * 2.0;
  const double gamma = (m + 2) * unit_roundoff / (1.0 - (m + 2) * unit_roundoff);
  UnconstrainedMap u;
  u.map.resize(nz, m);
  u.column_error.resize(m);
  Eigen::MatrixXd K(nz, m + 1);
  for (int j = 0; j <= m; ++j) {
    for (int i = 0; i < nz; ++i) {
      const double rounded = unit_roundoff < 1e-10 ? static_cast<double>(K_long(i, j))
                                                   : static_cast<double>(static_cast<float>(K_long(i, j)));
      K(i, j) = rounded;
    }
    const double largest = K.col(j).cwiseAbs().maxCoeff();
    double representation = 0.0;
    for (int i = 0; i < nz; ++i) {
      representation = std::max(representation, static_cast<double>(std::fabs(static_cast<long double>(K(i, j)) - K_long(i, j))));
    }
    const double c = gamma * largest + representation + solve_error;
    if (j < m) {
      u.column_error(j) = c * (1.0 + 1e-6);
    } else {
      u.constant_error = c * (1.0 + 1e-6);
    }
  }
  u.map = K.leftCols(m);
  u.constant = K.col(m);
  if (!u.map.allFinite() || !u.column_error.allFinite()) {
    throw std::runtime_error(fmt::format("ComputeUnconstrainedMap(): the map is not finite. Fix: check the weights (R > 0)"));
  }
  return u;
}

}  // namespace holdfast::gen
