#pragma once
/// @file
/// The data of the multi-rate estimator (runtime/estimator.hpp) of a controller with an
/// [estimator] table: its model is the controller's own discrete model,
///   δx[k+1] = A δx[k] + B δu[k] + W_p w[k] + e + v[k],
///   Q = cov(v) = W diag(σ_w²) Wᵀ + diag(σ_x²),
/// where W is the discrete disturbance matrix of every wrench channel (an unmodelled wrench of
/// σ_w, held over each sample, the same zero-order hold as the inputs), σ_x a small noise on
/// each state and P₀ = diag(initial_std²) the covariance after a reset.

#include <vector>

#include <Eigen/Core>

#include "holdfast/gen/discretize.hpp"
#include "holdfast/gen/model_adapter.hpp"
#include "holdfast/gen/offset_free.hpp"
#include "holdfast/gen/spec.hpp"

namespace holdfast::gen {

struct EstimatorDesign {
  Eigen::MatrixXd state;             ///< A (nx × nx)
  Eigen::MatrixXd input;             ///< B (nx × nu), disabled inputs' columns zero
  Eigen::MatrixXd preview;           ///< W_p (nx × np): the previewed channels
  Eigen::VectorXd affine;            ///< e (nx)
  Eigen::MatrixXd process_noise;     ///< Q (nx × nx), symmetric positive semidefinite
  Eigen::VectorXd initial_variance;  ///< diag P₀ (nx)
  /// Steady-state posterior standard deviation of each state with every vehicle state read once
  /// per sample at the default noise of docs/spec.md ([estimator]), for the generator's report.
  Eigen::VectorXd reference_posterior_std;
};

/// Throws std::invalid_argument when the spec has no [estimator] table. With [offset_free]
/// (`offset_free` its observer design, else null) the estimator's state is [δx; d]: A_e = [A W_d;
/// 0 I], B_e = [B; 0], W_e = [W_p; 0], e_e = [e; 0], Q_e = blkdiag(Q, diag(disturbance_noise)),
/// P₀ = blkdiag(diag(initial_std²), 100 diag(disturbance_noise)).
EstimatorDesign DesignEstimator(const ControllerSpec& spec, const DiscreteModel& discrete, int num_vehicle_states,
                                const std::vector<Signal>& states, const OffsetFreeDesign* offset_free = nullptr);

}  // namespace holdfast::gen
