#include "holdfast/gen/solver_constants.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include "holdfast/runtime/mpc_step.hpp"
#include "scalar_rounding.hpp"

namespace holdfast::gen {

SolverConstants ComputeSolverConstants(const CondensedQp& qp, ScalarType scalar, int num_estimated) {
  static_assert(std::numeric_limits<long double>::digits > std::numeric_limits<double>::digits,
                "ComputeSolverConstants(): needs a long double wider than double (x86-64 or aarch64 hosts). Fix: "
                "build the generator on such a host");
  const bool is_float = scalar == ScalarType::kFloat;
  const double unit_roundoff = is_float ? std::ldexp(1.0, -24) : std::ldexp(1.0, -53);
  SolverConstants c;
  c.stored = qp;
  CondensedQp& s = c.stored;
  s.hessian = StoredInScalar(qp.hessian, is_float);
  s.state_map = StoredInScalar(qp.state_map, is_float);
  s.reference_map = StoredInScalar(qp.reference_map, is_float);
  s.preview_map = StoredInScalar(qp.preview_map, is_float);
  s.disturbance_map = StoredInScalar(qp.disturbance_map, is_float);
  s.constant_term = StoredInScalar(qp.constant_term, is_float);
  const int nz = static_cast<int>(s.hessian.rows());

  if (is_float) {
    // The float problem's own spectrum and inverse (not those of the double H it came from).
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(s.hessian, Eigen::EigenvaluesOnly);
    s.eigenvalue_min = eigen.eigenvalues().minCoeff();
    s.eigenvalue_max = eigen.eigenvalues().maxCoeff();
    if (!(s.eigenvalue_min > 0.0)) {
      throw std::runtime_error(fmt::format(
          "ComputeSolverConstants(): H rounded to float is not positive definite (smallest eigenvalue {:.3g}, cond(H) = "
          "{:.3g} in double). Fix: use scalar = \"double\", a shorter horizon or a larger input weight",
          s.eigenvalue_min, qp.eigenvalue_max / qp.eigenvalue_min));
    }
    using LongMatrix = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
    const LongMatrix h = s.hessian.cast<long double>();
    const Eigen::LLT<LongMatrix> llt(h);
    const LongMatrix inverse = llt.solve(LongMatrix::Identity(nz, nz));
    s.hessian_inverse = (0.5L * (inverse + inverse.transpose())).cast<float>().cast<double>();
  }
  // The same relative 1e-9 as always (a rigorous margin over the eigensolver's error), then
  // outwards into the scalar.
  c.eigenvalue_min = RoundDownTo(s.eigenvalue_min * (1.0 - 1e-9), is_float);
  c.eigenvalue_max = RoundUpTo(s.eigenvalue_max * (1.0 + 1e-9), is_float);
  c.hessian_norm = RowSumNormUpTo(s.hessian, is_float);

  c.unconstrained = ComputeUnconstrainedMap(s, unit_roundoff);

  // f_i = Σ_j F_ij z_j + f0_i as the step forms it: m products and m + 1 additions in some order.
  const int nx = s.num_states;
  const int nw = static_cast<int>(s.preview_map.cols());
  const int nd = static_cast<int>(s.disturbance_map.cols());
  const int m = 2 * nx + nw + nd;
  const double gamma = (m + 2) * unit_roundoff / (1.0 - (m + 2) * unit_roundoff);
  const auto column_bound = [&](const Eigen::MatrixXd& matrix, int col) {
    return RoundUpTo(gamma * matrix.col(col).cwiseAbs().maxCoeff() * (1.0 + 1e-6), is_float);
  };
  c.linear_term_column_error.resize(m);
  for (int j = 0; j < nx; ++j) c.linear_term_column_error(j) = column_bound(s.state_map, j);
  for (int j = 0; j < nx; ++j) c.linear_term_column_error(nx + j) = column_bound(s.reference_map, j);
  for (int j = 0; j < nw; ++j) c.linear_term_column_error(2 * nx + j) = column_bound(s.preview_map, j);
  for (int j = 0; j < nd; ++j) c.linear_term_column_error(2 * nx + nw + j) = column_bound(s.disturbance_map, j);
  c.linear_term_constant_error = RoundUpTo(gamma * s.constant_term.cwiseAbs().maxCoeff() * (1.0 + 1e-6), is_float);

  c.workspace_bytes = runtime::MpcWorkspaceBytes(s.num_states, s.num_inputs, s.num_previewed, s.horizon, num_estimated,
                                                 is_float ? sizeof(float) : sizeof(double), 0, 0, s.num_blocks);
  return c;
}

}  // namespace holdfast::gen
