#include "holdfast/gen/offset_free.hpp"

#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <fmt/format.h>

#include "holdfast/gen/constraints.hpp"
#include "holdfast/gen/riccati.hpp"

namespace holdfast::gen {

OffsetFreeDesign DesignOffsetFree(const ControllerSpec& spec, const ModelAdapter& model, const Linearization& continuous,
                                  const Eigen::MatrixXd& input_matrix, const DiscreteModel& discrete) {
  const int nx = model.num_states;
  const int nd = static_cast<int>(spec.estimated_channels.size());
  OffsetFreeDesign d;
  d.channels = spec.estimated_channels;
  d.disturbance_input.resize(nx, nd);
  for (int c = 0; c < nd; ++c) d.disturbance_input.col(c) = discrete.disturbance.col(d.channels[static_cast<size_t>(c)]);

  // Steady-state Kalman filter on the augmented model, full state measured (C = [I 0]).
  const int na = nx + nd;
  Eigen::MatrixXd Aa = Eigen::MatrixXd::Identity(na, na);
  Aa.topLeftCorner(nx, nx) = discrete.state;
  Aa.topRightCorner(nx, nd) = d.disturbance_input;
  Eigen::MatrixXd Ca = Eigen::MatrixXd::Zero(nx, na);
  Ca.leftCols(nx).setIdentity();
  Eigen::VectorXd process(na);
  process << spec.state_noise, spec.disturbance_noise;
  const Eigen::MatrixXd Qw = process.asDiagonal();
  const Eigen::MatrixXd Rv = spec.measurement_noise.asDiagonal();
  RiccatiSolution filter;
  try {
    filter = SolveDiscreteRiccati(Aa.transpose(), Ca.transpose(), Qw, Rv);
  } catch (const std::exception& e) {
    throw std::invalid_argument(fmt::format("{}: [offset_free]: the observer design failed: {}. Fix: estimate channels that "
                                            "act on the model (W_d must have full column rank) and keep the noise variances "
                                            "positive",
                                            spec.source_path, e.what()));
  }
  d.prior_covariance = filter.cost;
  const Eigen::MatrixXd S = Ca * filter.cost * Ca.transpose() + Rv;
  const Eigen::MatrixXd L = filter.cost * Ca.transpose() * S.llt().solve(Eigen::MatrixXd::Identity(nx, nx));
  d.observer_state_gain = L.topRows(nx);
  d.observer_disturbance_gain = L.bottomRows(nd);
  const Eigen::MatrixXd error_dynamics = (Eigen::MatrixXd::Identity(na, na) - L * Ca) * Aa;
  d.observer_spectral_radius = Eigen::EigenSolver<Eigen::MatrixXd>(error_dynamics).eigenvalues().cwiseAbs().maxCoeff();
  if (!(d.observer_spectral_radius < 1.0)) {
    throw std::invalid_argument(fmt::format("{}: [offset_free]: the observer is not stable (spectral radius {:.6g}). Fix: "
                                            "raise disturbance_noise or lower measurement_noise",
                                            spec.source_path, d.observer_spectral_radius));
  }

  // Target: the steady state of the continuous model with the tracked states (those Q weighs)
  // at the reference: solve Ac δx_s + Bc δu_s + Wc (d̂, w) + c = 0 for the untracked states
  // (velocities, delivered thrust) and δu_s, least squares then minimum norm (roll, which no
  // thruster reaches, is left to the least-squares residual).
  std::vector<int> tracked, untracked;
  for (int i = 0; i < nx; ++i) {
    const bool weighted = spec.state_weight.row(i).cwiseAbs().maxCoeff() > 0.0 || spec.state_weight.col(i).cwiseAbs().maxCoeff() > 0.0;
    (weighted ? tracked : untracked).push_back(i);
  }
  const int nu = static_cast<int>(input_matrix.cols());
  const int nf = static_cast<int>(untracked.size());
  const int np = static_cast<int>(spec.previewed_channels.size());
  Eigen::MatrixXd K(nx, nf + nu);
  for (int k = 0; k < nf; ++k) K.col(k) = continuous.state.col(untracked[static_cast<size_t>(k)]);
  K.rightCols(nu) = input_matrix;
  Eigen::MatrixXd Wd(nx, nd), Wp(nx, np), Ar = Eigen::MatrixXd::Zero(nx, nx);
  for (int c = 0; c < nd; ++c) Wd.col(c) = continuous.disturbance.col(d.channels[static_cast<size_t>(c)]);
  for (int c = 0; c < np; ++c) Wp.col(c) = continuous.disturbance.col(spec.previewed_channels[static_cast<size_t>(c)]);
  for (int i : tracked) Ar.col(i) = continuous.state.col(i);  // only the tracked part of δx_ref enters
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(K);
  cod.setThreshold(1e-10);
  const Eigen::MatrixXd pinv = cod.pseudoInverse().bottomRows(nu);
  d.target_disturbance = -pinv * Wd;
  d.target_preview = -pinv * Wp;
  d.target_reference = -pinv * Ar;
  d.target_constant = -pinv * continuous.affine;
  return d;
}

void AddOffsetFreeTerms(const OffsetFreeDesign& design, const ControllerSpec& spec, const DiscreteModel& discrete,
                        CondensedQp& qp) {
  const int nx = qp.num_states, nu = qp.num_inputs, np = qp.num_previewed, N = qp.horizon;
  const Eigen::MatrixXd lambda_d = DisturbancePrediction(discrete, design.disturbance_input, N);
  Eigen::MatrixXd Qbar = Eigen::MatrixXd::Zero(N * nx, N * nx);
  // ΓᵀQ̄ from the stored maps: Fx = ΓᵀQ̄Φ, so rebuild Q̄ from the spec's weights instead.
  for (int j = 0; j < N; ++j) Qbar.block(j * nx, j * nx, nx, nx) = (j == N - 1) ? qp.terminal_weight : spec.state_weight;
  const Eigen::MatrixXd GtQ = qp.prediction_input.transpose() * Qbar;
  // −Eᵀ (1_N ⊗ R): the input target's term, −L_b R per block (−R per step without blocking).
  Eigen::MatrixXd Fs = Eigen::MatrixXd::Zero(qp.num_decision_variables(), nu);
  for (int j = 0; j < N; ++j) Fs.middleRows(qp.BlockOf(j) * nu, nu) -= spec.input_weight;
  qp.disturbance_map = GtQ * lambda_d + Fs * design.target_disturbance;
  if (np > 0) qp.preview_map.middleCols((N - 1) * np, np) += Fs * design.target_preview;
  qp.reference_map += Fs * design.target_reference;
  qp.constant_term += Fs * design.target_constant;
}

}  // namespace holdfast::gen
