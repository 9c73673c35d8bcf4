#pragma once
/// @file
/// The numbers the runtime's certificates rest on, computed for the data exactly as the
/// controller stores it (every matrix rounded to the controller's scalar):
///
///   μ ≤ λ_min(H), L ≥ λ_max(H), ‖H‖∞ bound   of the stored H, rounded outwards in the scalar;
///   M = H⁻¹                                   of the stored H (refined in long double, then rounded);
///   K, k0, c_j, c_0                           the unconstrained map of the stored H and F (unconstrained.hpp);
///   d_j, d_0                                  |fl(f)_i − f_i| ≤ Σ_j d_j |z_j| + d_0 for f = F z + f0 as the
///                                             step computes it (m = 2 nx + N np + nd products per row).
///
/// For a double controller the stored data are the condensed QP's own, and μ, L are the
/// computed eigenvalues widened by a relative 1e-9 (as always); for a float controller H, F, f0
/// are rounded to float first, so the constants describe the float problem, not the double one.

#include <cstddef>

#include <Eigen/Core>

#include "holdfast/gen/condense.hpp"
#include "holdfast/gen/spec.hpp"
#include "holdfast/gen/unconstrained.hpp"

namespace holdfast::gen {

struct SolverConstants {
  CondensedQp stored;                  ///< the QP as emitted (H, M, Fx, Fr, Fw, Fd, f0 rounded to the scalar)
  double eigenvalue_min = 0.0;         ///< μ, representable in the scalar
  double eigenvalue_max = 0.0;         ///< L, representable in the scalar
  double hessian_norm = 0.0;           ///< ≥ max_i Σ_j |H_ij|, representable in the scalar
  UnconstrainedMap unconstrained;      ///< K, k0 and their error constants
  Eigen::VectorXd linear_term_column_error;  ///< d_j, one per entry of z
  double linear_term_constant_error = 0.0;   ///< d_0
  std::size_t workspace_bytes = 0;     ///< sizeof the generated controller's Workspace
};

/// Throws std::runtime_error (naming the function and the fix) if the stored H is not positive
/// definite in the scalar (a float controller of a very ill-conditioned QP).
SolverConstants ComputeSolverConstants(const CondensedQp& qp, ScalarType scalar, int num_estimated);

}  // namespace holdfast::gen
