// Compiled with -fno-exceptions -fno-rtti -Werror (tests/runtime/CMakeLists.txt); never run.
// Instantiates the whole solver for both scalars, an odd size and the largest size, as firmware would.
#include "holdfast/runtime/box_qp.hpp"
#include "holdfast/runtime/estimated_step.hpp"
#include "holdfast/runtime/estimator.hpp"
#include "holdfast/runtime/rows_qp.hpp"
#include "holdfast/runtime/status.hpp"

namespace holdfast::runtime {

template <typename Scalar, int Nz>
SolveInfo InstantiateSolver(const Scalar* hessian, const Scalar* inverse_hessian,
                            const Eigen::Matrix<Scalar, Nz, 1>& linear,
                            const Eigen::Matrix<Scalar, Nz, 1>& lower,
                            const Eigen::Matrix<Scalar, Nz, 1>& upper,
                            BoxQpWorkspace<Scalar, Nz>& workspace,
                            Eigen::Matrix<Scalar, Nz, 1>& solution) noexcept {
  const auto data = MakeBoxQpData<Scalar, Nz>(hessian, inverse_hessian, Scalar(1e-3), Scalar(1), Scalar(2));
  const BoxQpSettings<Scalar> settings;
  const SolveInfo explicit_f = SolveBoxQp<Scalar, Nz>(data, linear, lower, upper, WarmStart<Scalar, Nz>(solution), settings, workspace,
                                                       solution, MinimiserSeed<Scalar, Nz>(linear));
  const SolveInfo from_minimiser =
      SolveBoxQpFromMinimiser<Scalar, Nz>(data, linear, lower, upper, WarmStart<Scalar, Nz>(solution), settings, workspace,
                                          solution);
  return explicit_f.newton_iterations > from_minimiser.newton_iterations ? explicit_f : from_minimiser;
}

template SolveInfo InstantiateSolver<double, 60>(const double*, const double*,
                                                 const Eigen::Matrix<double, 60, 1>&,
                                                 const Eigen::Matrix<double, 60, 1>&,
                                                 const Eigen::Matrix<double, 60, 1>&,
                                                 BoxQpWorkspace<double, 60>&,
                                                 Eigen::Matrix<double, 60, 1>&) noexcept;
template SolveInfo InstantiateSolver<float, 60>(const float*, const float*,
                                                const Eigen::Matrix<float, 60, 1>&,
                                                const Eigen::Matrix<float, 60, 1>&,
                                                const Eigen::Matrix<float, 60, 1>&,
                                                BoxQpWorkspace<float, 60>&,
                                                Eigen::Matrix<float, 60, 1>&) noexcept;
template SolveInfo InstantiateSolver<float, 7>(const float*, const float*,
                                               const Eigen::Matrix<float, 7, 1>&,
                                               const Eigen::Matrix<float, 7, 1>&,
                                               const Eigen::Matrix<float, 7, 1>&,
                                               BoxQpWorkspace<float, 7>&,
                                               Eigen::Matrix<float, 7, 1>&) noexcept;

// The generator's size limit: beyond Eigen's default stack-allocation limit for a fixed-size
// Nz×Nz matrix (≈ 126 double variables), which the workspace no longer has.
template SolveInfo InstantiateSolver<double, 240>(const double*, const double*,
                                                  const Eigen::Matrix<double, 240, 1>&,
                                                  const Eigen::Matrix<double, 240, 1>&,
                                                  const Eigen::Matrix<double, 240, 1>&,
                                                  BoxQpWorkspace<double, 240>&,
                                                  Eigen::Matrix<double, 240, 1>&) noexcept;

// The multi-rate estimator (estimator.hpp) for both scalars: 12 states and 18 (offset-free,
// six disturbance states), 8 inputs, 1 s of delay at 0.2 s.
template <typename Scalar, int Nx>
EstimatorInfo InstantiateEstimator(const EstimatorModel<Scalar, Nx, 8, 6>& model, const Reading<Scalar>* readings, int count,
                                   const Eigen::Matrix<Scalar, 8, 1>& input, const Eigen::Matrix<Scalar, 6, 1>& preview,
                                   EstimatorWorkspace<Scalar, Nx, 8, 6, 5>& workspace) noexcept {
  const EstimatorInfo update = EstimatorUpdate(model, readings, count, workspace);
  const EstimatorInfo predict = EstimatorPredict(model, input, preview, workspace);
  return update.fused > 0 ? update : predict;
}

template EstimatorInfo InstantiateEstimator<double, 12>(const EstimatorModel<double, 12, 8, 6>&, const Reading<double>*, int,
                                                        const Eigen::Matrix<double, 8, 1>&, const Eigen::Matrix<double, 6, 1>&,
                                                        EstimatorWorkspace<double, 12, 8, 6, 5>&) noexcept;
template EstimatorInfo InstantiateEstimator<float, 18>(const EstimatorModel<float, 18, 8, 6>&, const Reading<float>*, int,
                                                       const Eigen::Matrix<float, 8, 1>&, const Eigen::Matrix<float, 6, 1>&,
                                                       EstimatorWorkspace<float, 18, 8, 6, 5>&) noexcept;

// The controller step on sensor readings (plain and offset-free, whose estimator carries the
// disturbance states) and the run-time input bounds.
template <typename Scalar, int Nu, int Nd>
StepInfo InstantiateEstimatedStep(const MpcProblem<Scalar, 12, Nu, 6, 10, Nd>& problem,
                                  const EstimatorModel<Scalar, 12 + Nd, Nu, 6>& model, const Reading<Scalar>* readings, int count,
                                  const Eigen::Matrix<Scalar, 12, 1>& reference, const Eigen::Matrix<Scalar, 6, 10>& preview,
                                  EstimatorWorkspace<Scalar, 12 + Nd, Nu, 6, 5>& estimator,
                                  typename MpcProblem<Scalar, 12, Nu, 6, 10, Nd>::Workspace& workspace,
                                  Eigen::Matrix<Scalar, Nu, 1>& thrust) noexcept {
  EstimatorInfo info;
  if (MpcSetInputBounds(problem, workspace, thrust, thrust) != SolveStatus::kConverged) MpcClearInputBounds(workspace);
  const StepInfo on_time = EstimatedStep(problem, model, readings, count, reference, preview, estimator, workspace, thrust, &info);
  const StepInfo delayed = EstimatedStep<true>(problem, model, readings, count, reference, preview, estimator, workspace, thrust, &info);
  return on_time.status == SolveStatus::kConverged ? delayed : on_time;
}

template StepInfo InstantiateEstimatedStep<double, 8, 0>(const MpcProblem<double, 12, 8, 6, 10, 0>&, const EstimatorModel<double, 12, 8, 6>&,
                                                         const Reading<double>*, int, const Eigen::Matrix<double, 12, 1>&,
                                                         const Eigen::Matrix<double, 6, 10>&, EstimatorWorkspace<double, 12, 8, 6, 5>&,
                                                         MpcProblem<double, 12, 8, 6, 10, 0>::Workspace&, Eigen::Matrix<double, 8, 1>&) noexcept;
template StepInfo InstantiateEstimatedStep<float, 6, 3>(const MpcProblem<float, 12, 6, 6, 10, 3>&, const EstimatorModel<float, 15, 6, 6>&,
                                                        const Reading<float>*, int, const Eigen::Matrix<float, 12, 1>&,
                                                        const Eigen::Matrix<float, 6, 10>&, EstimatorWorkspace<float, 15, 6, 6, 5>&,
                                                        MpcProblem<float, 12, 6, 6, 10, 3>::Workspace&, Eigen::Matrix<float, 6, 1>&) noexcept;

// The general-row solver (rows_qp.hpp), both scalars, with and without rows, and a large size.
template <typename Scalar, int Nz, int Nc>
RowsQpInfo InstantiateRowsSolver(const RowsQpData<Scalar, Nz, Nc>& data, const Scalar* linear, const Scalar* lower,
                                 const Scalar* upper, const Scalar* row_lower, const Scalar* row_upper,
                                 RowsQpWorkspace<Scalar, Nz, Nc>& workspace, Scalar* solution) noexcept {
  const RowsQpSettings<Scalar> settings;
  return SolveRowsQp<Scalar, Nz, Nc>(data, linear, lower, upper, row_lower, row_upper, settings, workspace, solution);
}
template RowsQpInfo InstantiateRowsSolver<double, 60, 20>(const RowsQpData<double, 60, 20>&, const double*, const double*,
                                                          const double*, const double*, const double*,
                                                          RowsQpWorkspace<double, 60, 20>&, double*) noexcept;
template RowsQpInfo InstantiateRowsSolver<float, 60, 20>(const RowsQpData<float, 60, 20>&, const float*, const float*,
                                                         const float*, const float*, const float*,
                                                         RowsQpWorkspace<float, 60, 20>&, float*) noexcept;
template RowsQpInfo InstantiateRowsSolver<float, 7, 0>(const RowsQpData<float, 7, 0>&, const float*, const float*,
                                                       const float*, const float*, const float*,
                                                       RowsQpWorkspace<float, 7, 0>&, float*) noexcept;
template RowsQpInfo InstantiateRowsSolver<double, 200, 40>(const RowsQpData<double, 200, 40>&, const double*, const double*,
                                                           const double*, const double*, const double*,
                                                           RowsQpWorkspace<double, 200, 40>&, double*) noexcept;

}  // namespace holdfast::runtime
