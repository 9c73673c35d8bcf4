#pragma once
/// @file
/// State and output constraints (spec [[constraints]], issue 17) as rows of the condensed QP.
///
/// A constraint lower ≤ cₓᵀ x_k + c_uᵀ u_k ≤ upper at prediction step k becomes, with
/// x_k = x_p + Φ_k δx_0 + Γ_k U + Λ_k W + D_k (+ Λ_{d,k} d̂ offset-free) and u_k = F_trim + δu_k,
///
///   lower ≤ g_kᵀ U + o_k(z) ≤ upper,   g_k = Γ_kᵀcₓ + E_kᵀc_u,
///   o_k(z) = cₓᵀ(x_p + D_k) + c_uᵀF_trim + [cₓᵀΦ_k, 0, cₓᵀΛ_k, cₓᵀΛ_{d,k}] z,
///
/// z = [δx_0; δx_ref; vec(W); d̂] the step's parameter vector. Each finite side is one row, and
/// each step of a constraint one slack s ≥ 0, priced ρ s + ½ q s² in the QP: g_kᵀU + s ≥ lower − o_k,
/// g_kᵀU − s ≤ upper − o_k. A soft row's slack is used whenever the row must give way; a hard
/// row's only when the hard rows have no common point with the box (the least-violation plan, at
/// 1000 times the soft rule's price).
///
/// Penalty-weight rule (docs/spec.md): ρ is an exact penalty when it exceeds the multiplier the
/// hard row would take. For a row active alone (no other constraint active) whose unconstrained
/// plan violates it by Δ, that multiplier is Δ / (g_kᵀ H⁻¹ g_k); the derived ρ is 10 × its maximum
/// over the steps, Δ the spec's design_violation (default: the row's range, or 1 when one-sided).
/// Other active constraints can raise the multiplier, hence the factor 10; the generator reports
/// the figures, and the validation measures whether the soft row held when it could.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "holdfast/gen/condense.hpp"
#include "holdfast/gen/discretize.hpp"
#include "holdfast/gen/spec.hpp"

namespace holdfast::gen {

struct ConstraintRows {
  int num_rows = 0;    ///< Nc
  int num_slacks = 0;  ///< Ns: one per constraint and step, the soft rows' first
  int num_soft_slacks = 0;  ///< the first num_soft_slacks slacks are soft rows'; the rest, hard rows' (least violation)
  Eigen::MatrixXd matrix;         ///< G (Nc × (Nz + Ns)): [g_kᵀ, ±e_s]
  Eigen::MatrixXd parameter_map;  ///< (Nc × Nq): o(z) − offset
  Eigen::VectorXd offset;         ///< (Nc)
  Eigen::VectorXd lower, upper;   ///< (Nc), ±infinity where a side is absent
  Eigen::VectorXd slack_price;    ///< ρ (Ns), QP units (half the cost J's)
  Eigen::VectorXd slack_quadratic;  ///< q (Ns), QP units
  Eigen::VectorXd slack_upper;    ///< (Ns)
  std::vector<std::string> row_names;  ///< "name[k=3].upper"
  std::vector<std::string> report;     ///< one line per soft constraint: the weight used and why
};

/// The rows of spec.constraints. `disturbance_prediction` is Λ_d (N·nx × nd) for offset-free
/// controllers, else empty. Throws std::invalid_argument naming the constraint when a row cannot
/// be influenced by the inputs at its step.
ConstraintRows BuildConstraintRows(const ControllerSpec& spec, const CondensedQp& qp, const Eigen::VectorXd& trim_input,
                                   const Eigen::MatrixXd& disturbance_prediction);

/// Λ_d: block row j (x_{j+1}) = Σ_{i=0..j} A^i W_d (the offset-free disturbance's prediction).
Eigen::MatrixXd DisturbancePrediction(const DiscreteModel& discrete, const Eigen::MatrixXd& disturbance_input, int horizon);

}  // namespace holdfast::gen
