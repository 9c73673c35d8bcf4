#pragma once
/// @file
/// Offset-free MPC (Pannocchia & Rawlings 2003; Maeder, Borrelli & Morari 2009), designed offline.
///
/// Disturbance model: a constant generalised force d on the estimated channels,
///   δx[k+1] = A δx[k] + B δu[k] + W_p w[k] + W_d d[k] + e,    d[k+1] = d[k],
/// where w is the previewed part (the caller's c·w) and d the residual the preview misses, so the
/// two are never counted twice. A steady-state Kalman filter (DARE on the dual) estimates (x, d)
/// from the measured state; a target calculation gives the steady input δu_s that holds the
/// tracked states (those Q weighs: the pose) at the reference against d̂ and the last previewed
/// sample, the other states (velocities, delivered thrust) free:
///   Ac δx_s + Bc δu_s + Wc,d d̂ + Wc,p w_{N−1} + c = 0,  δx_s,tracked = δx_ref,tracked
/// (least squares, then minimum norm in (δx_s,free, δu_s))
/// and the MPC penalises (δu_j − δu_s)ᵀ R (δu_j − δu_s). Under a constant disturbance the closed
/// loop then settles with zero pose error.

#include <vector>

#include <Eigen/Core>

#include "holdfast/gen/condense.hpp"
#include "holdfast/gen/discretize.hpp"
#include "holdfast/gen/model_adapter.hpp"
#include "holdfast/gen/spec.hpp"

namespace holdfast::gen {

struct OffsetFreeDesign {
  std::vector<int> channels;                ///< disturbance channels of d
  Eigen::MatrixXd disturbance_input;        ///< W_d (nx × nd)
  Eigen::MatrixXd observer_state_gain;      ///< L_x (nx × nx), filter form
  Eigen::MatrixXd observer_disturbance_gain;///< L_d (nd × nx)
  Eigen::MatrixXd prior_covariance;         ///< P of the filter DARE ((nx+nd)²)
  double observer_spectral_radius = 0.0;    ///< of the estimation-error dynamics (I − L C) A_a
  Eigen::MatrixXd target_disturbance;       ///< δu_s = Td d̂ + Tw w_{N−1} + Tr δx_ref + t0
  Eigen::MatrixXd target_preview;
  Eigen::MatrixXd target_reference;
  Eigen::VectorXd target_constant;
};

/// Designs the observer and the target maps. `input_matrix` is Bc with disabled inputs zeroed.
OffsetFreeDesign DesignOffsetFree(const ControllerSpec& spec, const ModelAdapter& model, const Linearization& continuous,
                                  const Eigen::MatrixXd& input_matrix, const DiscreteModel& discrete);

/// Adds the disturbance estimate and the input target to the condensed linear term:
///   f += Fd d̂ with Fd = ΓᵀQ̄Λ_d + F_s Td;  Fw, Fr and f0 gain the F_s Tw, F_s Tr, F_s t0 parts,
/// where F_s = −R̄ (1_N ⊗ I) is the linear term of Σ (δu_j − δu_s)ᵀ R (δu_j − δu_s).
void AddOffsetFreeTerms(const OffsetFreeDesign& design, const ControllerSpec& spec, const DiscreteModel& discrete,
                        CondensedQp& qp);

}  // namespace holdfast::gen
