#pragma once
/// @file
/// Condensing (thesis eqs. 3.8 / 3.11) of the MPC with disturbance preview into a box QP in
/// U = [δu_0; …; δu_{N−1}] (inputs in deviation from trim):
///
///   X = Φ δx_0 + Γ U + Λ Wseq + D,       X = [δx_1; …; δx_N],  Wseq = [w_0; …; w_{N−1}]
///   J = Σ_{j=1..N} (δx_j − δx_r)ᵀ Q_j (δx_j − δx_r) + Σ_{j=0..N−1} δu_jᵀ R δu_j,   Q_N = Qt
///     = 2 (½ UᵀHU + fᵀU) + const,
///   H = Γᵀ Q̄ Γ + R̄,   f = Fx δx_0 + Fr δx_r + Fw Wseq + f0,
///   Fx = ΓᵀQ̄Φ,  Fr = −ΓᵀQ̄ (1_N ⊗ I),  Fw = ΓᵀQ̄Λ,  f0 = ΓᵀQ̄D.
///
/// Step j of the prediction uses the previewed disturbance w_j = w[k + j], j = 0…N−1, on the
/// previewed channels only. δx = x − x_p, δx_r = x_ref − x_p.

#include <vector>

#include <Eigen/Core>

#include "holdfast/gen/discretize.hpp"

namespace holdfast::gen {

struct CondensedQp {
  int horizon = 0;
  int num_states = 0, num_inputs = 0, num_previewed = 0;
  Eigen::MatrixXd prediction_state;        ///< Φ (N·nx × nx)
  Eigen::MatrixXd prediction_input;        ///< Γ (N·nx × N·nu)
  Eigen::MatrixXd prediction_disturbance;  ///< Λ (N·nx × N·np)
  Eigen::VectorXd prediction_affine;       ///< D (N·nx)
  Eigen::MatrixXd hessian;                 ///< H (N·nu × N·nu), symmetric positive definite
  Eigen::MatrixXd hessian_inverse;         ///< H⁻¹
  Eigen::MatrixXd state_map;               ///< Fx (N·nu × nx)
  Eigen::MatrixXd reference_map;           ///< Fr (N·nu × nx)
  Eigen::MatrixXd preview_map;             ///< Fw (N·nu × N·np)
  Eigen::VectorXd constant_term;           ///< f0 (N·nu)
  Eigen::MatrixXd disturbance_map;         ///< Fd (N·nu × nd): f += Fd d̂ (offset-free only, else empty)
  Eigen::MatrixXd terminal_weight;         ///< Qt used
  double eigenvalue_min = 0.0;             ///< λ_min(H)
  double eigenvalue_max = 0.0;             ///< λ_max(H)

  /// f for a measured state deviation, reference deviation and preview sequence.
  Eigen::VectorXd LinearTerm(const Eigen::VectorXd& state_deviation, const Eigen::VectorXd& reference_deviation,
                             const Eigen::VectorXd& preview_sequence) const;
};

/// Condenses the discrete model over `horizon` steps. `previewed` lists the disturbance
/// columns of W that the controller is told about. Throws if H is not positive definite.
CondensedQp Condense(const DiscreteModel& model, const std::vector<int>& previewed, const Eigen::MatrixXd& state_weight,
                     const Eigen::MatrixXd& input_weight, const Eigen::MatrixXd& terminal_weight, int horizon);

}  // namespace holdfast::gen
