#pragma once
/// @file
/// The offline data of the runtime's box-QP solver (runtime/box_qp.hpp) for any strictly convex
/// box QP, on the host: for a user who calls SolveBoxQp on their own H, not through a generated
/// controller. The generator rounds its controllers' numbers the same way (solver_constants.hpp;
/// a double controller keeps the condensing's double-precision M).
///
///   BoxQpOffline off = ComputeBoxQpOffline(H);                 // double; or ScalarType::kFloat
///   const auto data = runtime::MakeBoxQpData<double, Nz>(off.hessian.data(), off.inverse_hessian.data(),
///                                                        off.min_eigenvalue, off.max_eigenvalue,
///                                                        off.hessian_norm);
///   // keep `off` alive as long as `data` (the solver reads H and M through maps)
///
/// For ScalarType::kFloat, copy the matrices into float arrays first (StoredAs<float>): every
/// number here is exactly representable in float then, and describes the float problem.

#include <vector>

#include <Eigen/Core>

#include "holdfast/gen/spec.hpp"

namespace holdfast::gen {

struct BoxQpOffline {
  /// H as the solver stores it: the input rounded to the scalar (unchanged in double).
  Eigen::MatrixXd hessian;
  /// M = H⁻¹ of the stored H: a long-double Cholesky solve (about 11 more bits than double),
  /// symmetrised, then rounded to the scalar.
  Eigen::MatrixXd inverse_hessian;
  /// μ ≤ λ_min(H) and L ≥ λ_max(H) of the stored H: the computed eigenvalues widened by a relative
  /// 1e-9, then rounded outwards into the scalar (the certificate's ‖U − U*‖ ≤ ‖v‖/μ rests on μ).
  double min_eigenvalue = 0.0;
  double max_eigenvalue = 0.0;
  /// ≥ max_i Σ_j |H_ij| of the stored H (long-double sums rounded up), for the certificate's
  /// rounding term in double.
  double hessian_norm = 0.0;
};

/// Throws std::invalid_argument (naming the function, the entry and the fix) for an empty,
/// non-square, non-finite or non-symmetric H (|H_ij − H_ji| above 1e-12 of max |H|), and for an H
/// that is not positive definite in the scalar (a float H can lose definiteness by rounding).
BoxQpOffline ComputeBoxQpOffline(const Eigen::MatrixXd& hessian, ScalarType scalar = ScalarType::kDouble);

/// A column-major copy of `m` in the solver's scalar (for float: the values are exact).
template <typename Scalar>
std::vector<Scalar> StoredAs(const Eigen::MatrixXd& m) {
  std::vector<Scalar> out(static_cast<std::size_t>(m.size()));
  for (Eigen::Index i = 0; i < m.size(); ++i) out[static_cast<std::size_t>(i)] = static_cast<Scalar>(m.data()[i]);
  return out;
}

}  // namespace holdfast::gen
