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
///
/// Move blocking (block lengths L_0 … L_{B−1}, Σ L_b = N): the input is held over each block,
/// δu_j = v_b for the steps j of block b, and the QP is in V = [v_0; …; v_{B−1}] (B·nu variables):
/// Γ's columns of a block are summed (Γ_V = Γ E with E the 0/1 blocking matrix) and R̄_V =
/// blkdiag(L_b R) = Eᵀ R̄ E, so every map above is its unblocked counterpart times Eᵀ from the
/// left, and H_V = Eᵀ H E. Without blocking B = N and E = I (the same arithmetic, bit for bit).

#include <vector>

#include <Eigen/Core>

#include "holdfast/gen/discretize.hpp"

namespace holdfast::gen {

struct CondensedQp {
  int horizon = 0;
  int num_states = 0, num_inputs = 0, num_previewed = 0;
  /// B, the decision stages: N without move blocking.
  int num_blocks = 0;
  /// First prediction step of each block (B entries; j without blocking).
  std::vector<int> block_start;
  Eigen::MatrixXd prediction_state;        ///< Φ (N·nx × nx)
  Eigen::MatrixXd prediction_input;        ///< Γ (N·nx × B·nu)
  Eigen::MatrixXd prediction_disturbance;  ///< Λ (N·nx × N·np)
  Eigen::VectorXd prediction_affine;       ///< D (N·nx)
  Eigen::MatrixXd hessian;                 ///< H (B·nu × B·nu), symmetric positive definite
  Eigen::MatrixXd hessian_inverse;         ///< H⁻¹
  Eigen::MatrixXd state_map;               ///< Fx (B·nu × nx)
  Eigen::MatrixXd reference_map;           ///< Fr (B·nu × nx)
  Eigen::MatrixXd preview_map;             ///< Fw (B·nu × N·np)
  Eigen::VectorXd constant_term;           ///< f0 (B·nu)
  Eigen::MatrixXd disturbance_map;         ///< Fd (B·nu × nd): f += Fd d̂ (offset-free only, else empty)
  Eigen::MatrixXd terminal_weight;         ///< Qt used
  double eigenvalue_min = 0.0;             ///< λ_min(H)
  double eigenvalue_max = 0.0;             ///< λ_max(H)

  /// Whether the input is held over blocks (B < N or any block longer than one step).
  bool blocked() const { return num_blocks != horizon; }
  /// B·nu, the QP's variables.
  int num_decision_variables() const { return num_blocks * num_inputs; }
  /// The block that holds prediction step `step` (0…N−1).
  int BlockOf(int step) const;

  /// f for a measured state deviation, reference deviation and preview sequence.
  Eigen::VectorXd LinearTerm(const Eigen::VectorXd& state_deviation, const Eigen::VectorXd& reference_deviation,
                             const Eigen::VectorXd& preview_sequence) const;
};

/// Condenses the discrete model over `horizon` steps. `previewed` lists the disturbance
/// columns of W that the controller is told about; `block_lengths` the move blocks (empty: none;
/// else positive and summing to `horizon`). Throws if H is not positive definite or the blocks
/// are malformed.
CondensedQp Condense(const DiscreteModel& model, const std::vector<int>& previewed, const Eigen::MatrixXd& state_weight,
                     const Eigen::MatrixXd& input_weight, const Eigen::MatrixXd& terminal_weight, int horizon,
                     const std::vector<int>& block_lengths = {});

}  // namespace holdfast::gen
