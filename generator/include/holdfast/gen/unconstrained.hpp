#pragma once
/// @file
/// The unconstrained minimiser as one precomputed map, with an a-priori rounding bound — the
/// runtime's common case (no bound active) in a single pass over one matrix:
///
///   U_unc = −H⁻¹ f = K z + k0,   z = [x − x_p; x_ref − x_p; vec(preview); d̂],  K = −H⁻¹ [Fx Fr Fw Fd],
///   k0 = −H⁻¹ f0,
///   |fl(K z + k0) − U_unc,i| ≤ e = Σ_j c_j |z_j| + c_0   for every component i,
///
/// with H and F the emitted data (they define the QP). K is computed in long double and rounded
/// to the controller's scalar; c_j = γ_m·max_i |K_ij| + max_i |K_ij − K̂_ij| (dot-product
/// rounding of m terms, any order or FMA, plus K's own rounding), widened by the long-double
/// solve's residual. If U lies at least e inside the box, the exact minimiser does too, so it is
/// the QP's solution and ‖U − U*‖₂ ≤ √Nz·e: no gradient, no H, no f needed.

#include <Eigen/Core>

#include "holdfast/gen/condense.hpp"

namespace holdfast::gen {

struct UnconstrainedMap {
  Eigen::MatrixXd map;          ///< K (Nz × (2 nx + N np + nd)), columns in the order of z
  Eigen::VectorXd constant;     ///< k0
  Eigen::VectorXd column_error; ///< c_j
  double constant_error = 0.0;  ///< c_0
};

/// `unit_roundoff`: 2⁻⁵³ for a double controller, 2⁻²⁴ for float (K is rounded to that type).
UnconstrainedMap ComputeUnconstrainedMap(const CondensedQp& qp, double unit_roundoff);

}  // namespace holdfast::gen
