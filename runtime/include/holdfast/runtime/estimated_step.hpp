#pragma once
/// @file
/// The controller step on sensor readings: the multi-rate estimator (estimator.hpp) and the MPC
/// step (mpc_step.hpp) of one generated controller as one call per sample,
///
///   1. EstimatorUpdate(): fuse the readings that arrived since the last call (each at its age);
///   2. MpcStep() on x_p + x̂[k|k];
///   3. EstimatorPredict() with the thrust just returned (minus trim) and the disturbance over
///      [k, k + 1], the mean of the preview's first two columns (point samples: a first-order
///      hold, as the offset-free observer's), so the next call starts from x̂[k+1|k].
///
/// Without a computation delay the thrust returned is applied at this sample; with one
/// (ComputationDelay, spec [estimator].computation_delay) it is applied at the next sample: the
/// plan starts from x̂[k+1|k], predicted through the thrust returned last time (which is what the
/// actuators apply meanwhile), and the filter's time update uses that applied thrust.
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

template <bool ComputationDelay = false, typename Scalar, int Nx, int Nu, int Np, int N, int Nd, int Nc, int Ns, int Nb, int MaxDelay, int MaxReadings>
[[nodiscard]] StepInfo EstimatedStep(const MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>& problem,
                                     const EstimatorModel<Scalar, Nx + Nd, Nu, Np>& model, const Reading<Scalar>* readings, int count,
                                     const typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>::StateVector& x_reference,
                                     const typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>::PreviewMatrix& preview,
                                     EstimatorWorkspace<Scalar, Nx + Nd, Nu, Np, MaxDelay, MaxReadings>& estimator,
                                     typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>::Workspace& workspace,
                                     typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>::InputVector& thrust,
                                     EstimatorInfo* estimator_info = nullptr) noexcept {
  using Problem = MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>;
  EstimatorInfo update = EstimatorUpdate(model, readings, count, estimator);
  const Eigen::Map<const typename Problem::StateVector> x_p(problem.operating_state);
  const Eigen::Map<const typename Problem::InputVector> trim(problem.trim_input);
  Eigen::Matrix<Scalar, Np == 0 ? 1 : Np, 1> w = Eigen::Matrix<Scalar, Np == 0 ? 1 : Np, 1>::Zero();
  // The disturbance over the coming interval [k, k + 1]: the preview holds point samples, so its
  // mean is that of the first two (first-order hold, as the offset-free observer's), not w[k]
  // held: a ramp held at its start would read as a model error the disturbance states chase.
  if constexpr (Np > 0 && N > 1) w = Scalar(0.5) * (preview.col(0) + preview.col(1));
  if constexpr (Np > 0 && N == 1) w = preview.col(0);
  // The step on the estimate the workspace holds (x̂, and d̂ for an offset-free controller).
  const auto step = [&](const typename Problem::PreviewMatrix& plan_preview) {
    const typename Problem::StateVector x_hat = x_p + estimator.estimate.template head<Nx>();
    if constexpr (Nd > 0) {
      const Eigen::Matrix<Scalar, Nd, 1> d_hat = estimator.estimate.template tail<Nd>();
      return MpcStepWithEstimate(problem, x_hat, d_hat, x_reference, plan_preview, workspace, thrust);
    } else {
      return MpcStep(problem, x_hat, x_reference, plan_preview, workspace, thrust);
    }
  };
  StepInfo info;
  EstimatorInfo predict;
  if constexpr (ComputationDelay) {
    // The thrust returned last time is applied during [k, k + 1) (the trim after a reset,
    // sanitised like a rate limit's F[k−1]): the filter's time update with it comes first, and
    // the plan starts at k + 1 from that prediction x̂[k+1|k], with the preview from k + 1 on
    // (its last column repeated).
    detail::SanitisePreviousThrust(problem, workspace);
    predict = EstimatorPredict(model, typename Problem::InputVector(workspace.previous_thrust - trim), w, estimator);
    typename Problem::PreviewMatrix plan_preview = preview;
    if constexpr (Np > 0 && N > 1) plan_preview.template leftCols<N - 1>() = preview.template rightCols<N - 1>();
    info = step(plan_preview);
  } else {
    info = step(preview);
    predict = EstimatorPredict(model, typename Problem::InputVector(thrust - trim), w, estimator);
  }
  if (estimator_info != nullptr) {
    update.restarted = update.restarted || predict.restarted;
    if (predict.status != SolveStatus::kConverged) update.status = predict.status;
    *estimator_info = update;
  }
  return info;
}

}  // namespace holdfast::runtime
