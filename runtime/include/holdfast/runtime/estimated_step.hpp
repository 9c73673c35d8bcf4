#pragma once
/// @file
/// The controller step on sensor readings: the multi-rate estimator (estimator.hpp) and the MPC
/// step (mpc_step.hpp) of one generated controller as one call per sample,
///
///   1. EstimatorUpdate(): fuse the readings that arrived since the last call (each at its age);
///   2. MpcStep() on x_p + x̂[k|k];
///   3. EstimatorPredict() with the thrust just returned (minus trim) and the preview's first
///      column, so the next call starts from x̂[k+1|k].
///
/// The thrust returned is the one applied at this sample (no computation delay is modelled).
/// Readings are relative to the operating point x_p (problem().operating_state), as the
/// estimator's. For an offset-free controller (Nd > 0) the estimator's state is augmented with
/// the Nd disturbance states, [δx; d], and the step takes x̂ and d̂ from it (MpcStepWithEstimate:
/// its built-in steady-state observer does not run).
///
/// Contract: that of MpcStep() for `thrust` (always finite and within the absolute bounds) and
/// that of the estimator for its workspace (no heap, no exceptions, bounded work). StepInfo's
/// status is the step's; the estimator's own report goes to `*estimator_info` when given (a
/// rejected reading does not stop the step).

#include "holdfast/runtime/estimator.hpp"
#include "holdfast/runtime/mpc_step.hpp"

namespace holdfast::runtime {

template <typename Scalar, int Nx, int Nu, int Np, int N, int Nd, int MaxDelay, int MaxReadings>
[[nodiscard]] StepInfo EstimatedStep(const MpcProblem<Scalar, Nx, Nu, Np, N, Nd>& problem,
                                     const EstimatorModel<Scalar, Nx + Nd, Nu, Np>& model, const Reading<Scalar>* readings, int count,
                                     const typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd>::StateVector& x_reference,
                                     const typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd>::PreviewMatrix& preview,
                                     EstimatorWorkspace<Scalar, Nx + Nd, Nu, Np, MaxDelay, MaxReadings>& estimator,
                                     typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd>::Workspace& workspace,
                                     typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd>::InputVector& thrust,
                                     EstimatorInfo* estimator_info = nullptr) noexcept {
  using Problem = MpcProblem<Scalar, Nx, Nu, Np, N, Nd>;
  EstimatorInfo update = EstimatorUpdate(model, readings, count, estimator);
  const Eigen::Map<const typename Problem::StateVector> x_p(problem.operating_state);
  const typename Problem::StateVector x_hat = x_p + estimator.estimate.template head<Nx>();
  StepInfo info;
  if constexpr (Nd > 0) {
    const Eigen::Matrix<Scalar, Nd, 1> d_hat = estimator.estimate.template tail<Nd>();
    info = MpcStepWithEstimate(problem, x_hat, d_hat, x_reference, preview, workspace, thrust);
  } else {
    info = MpcStep(problem, x_hat, x_reference, preview, workspace, thrust);
  }
  const Eigen::Map<const typename Problem::InputVector> trim(problem.trim_input);
  const typename Problem::InputVector applied = thrust - trim;
  Eigen::Matrix<Scalar, Np == 0 ? 1 : Np, 1> w = Eigen::Matrix<Scalar, Np == 0 ? 1 : Np, 1>::Zero();
  if constexpr (Np > 0) w = preview.col(0);
  const EstimatorInfo predict = EstimatorPredict(model, applied, w, estimator);
  if (estimator_info != nullptr) {
    update.restarted = update.restarted || predict.restarted;
    if (predict.status != SolveStatus::kConverged) update.status = predict.status;
    *estimator_info = update;
  }
  return info;
}

}  // namespace holdfast::runtime
