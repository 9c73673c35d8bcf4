#pragma once
// Exact (long double) versions of what a generated controller's step computes from its emitted
// data, for tests that compare the step with the truth rather than with itself: the parameters
// z = [x − x_p; x_ref − x_p; vec(preview); d̂] exactly as the step rounds them, f = F z + f0 and
// the unconstrained minimiser −H⁻¹ f without the step's rounding. The QP they define is the one
// the step's certificates are about (mpc_step.hpp).
#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "support/reference_box_qp.hpp"

namespace holdfast::testing {

/// H of a generated problem (row-major in the arrays; symmetric) in double.
template <typename Problem>
Eigen::MatrixXd HessianOf(const Problem& p) {
  constexpr int nz = Problem::kNumDecisionVariables;
  Eigen::MatrixXd h(nz, nz);
  for (int i = 0; i < nz; ++i)
    for (int j = 0; j < nz; ++j) h(i, j) = static_cast<double>(p.hessian[i * nz + j]);
  return h;
}

/// z as the step forms it: x − x_p and x_ref − x_p rounded in the controller's scalar.
template <typename Problem, typename State, typename Preview>
Eigen::VectorXd ParametersOf(const Problem& p, const State& x, const State& reference, const Preview& preview,
                             const Eigen::VectorXd& disturbance_estimate = Eigen::VectorXd()) {
  using Scalar = typename Problem::Scalar;
  constexpr int nx = Problem::kNumStates;
  Eigen::VectorXd z(Problem::kNumParameters);
  for (int i = 0; i < nx; ++i) {
    z(i) = static_cast<double>(static_cast<Scalar>(x(i)) - p.operating_state[i]);
    z(nx + i) = static_cast<double>(static_cast<Scalar>(reference(i)) - p.operating_state[i]);
  }
  const typename Problem::PreviewMatrix w = preview;
  for (int k = 0; k < Problem::kNumPreviewed * Problem::kHorizon; ++k) z(2 * nx + k) = static_cast<double>(w.data()[k]);
  for (int k = 0; k < Problem::kNumEstimated; ++k) z(2 * nx + Problem::kNumPreviewed * Problem::kHorizon + k) = disturbance_estimate(k);
  return z;
}

/// f = Fx z_x + Fr z_r + Fw z_w + Fd z_d + f0 in long double from the emitted maps.
template <typename Problem>
LongVector ExactLinearTerm(const Problem& p, const Eigen::VectorXd& z) {
  constexpr int nz = Problem::kNumDecisionVariables, nx = Problem::kNumStates;
  constexpr int nw = Problem::kNumPreviewed * Problem::kHorizon, nd = Problem::kNumEstimated;
  LongVector f(nz);
  for (int i = 0; i < nz; ++i) {
    long double sum = static_cast<long double>(p.constant_term[i]);
    for (int j = 0; j < nx; ++j) {
      sum += static_cast<long double>(p.state_map[i * nx + j]) * z(j);
      sum += static_cast<long double>(p.reference_map[i * nx + j]) * z(nx + j);
    }
    for (int j = 0; j < nw; ++j) sum += static_cast<long double>(p.preview_map[i * nw + j]) * z(2 * nx + j);
    for (int j = 0; j < nd; ++j) sum += static_cast<long double>(p.disturbance_map[i * nd + j]) * z(2 * nx + nw + j);
    f(i) = sum;
  }
  return f;
}

template <typename Problem, typename State, typename Preview>
LongVector ExactLinearTerm(const Problem& p, const State& x, const State& reference, const Preview& preview) {
  return ExactLinearTerm(p, ParametersOf(p, x, reference, preview));
}

/// U_unc = −H⁻¹ f in long double.
template <typename Problem>
LongVector ExactMinimiser(const Problem& p, const LongVector& f) {
  const LongMatrix h = HessianOf(p).template cast<long double>();
  return -Eigen::LLT<LongMatrix>(h).solve(f);
}

}  // namespace holdfast::testing
