#pragma once
/// @file
/// Phase 3 of the box-QP solver (box_qp.hpp), the fallback with a bounded cost: accelerated
/// projected gradient from the best certified point, constant step 1/L and momentum
/// (√L − √μ)/(√L + √μ), O'Donoghue–Candès gradient restart, one mat-vec per iteration (H y_k is
/// formed from H x_k and H x_{k−1} by linearity, so the gradient at every iterate — and with it
/// the cheap certificate — costs O(Nz)). Every `newton_attempt_period` iterations the face the
/// iterate sits on is solved once (box_qp_face.hpp, Moré–Toraldo: gradient projection identifies
/// the face, Newton finishes); a better point restarts the gradient method from it.

#include <Eigen/Core>

#include "holdfast/runtime/box_qp_types.hpp"
#include "holdfast/runtime/detail/box_qp_active_set.hpp"
#include "holdfast/runtime/detail/box_qp_certificate.hpp"
#include "holdfast/runtime/detail/box_qp_face.hpp"
#include "holdfast/runtime/status.hpp"

namespace holdfast::runtime::detail {

/// Phase 3 from workspace.best. `problem` is the QP's linear term as the caller has it (the face
/// solves use it); `f` is f itself (formed by the caller as fl(−H U_unc) in minimiser mode), and
/// `f_operand_norm` the norm of the product it was formed from (‖U_unc‖₂ then, else 0), for the
/// rounding term of the gradient steps' certificates.
template <typename Scalar, int Nz>
PhaseResult RunFastGradient(const BoxQpData<Scalar, Nz>& data, const RoundingAllowance<Scalar, Nz>& allowance,
                            const LinearTerm<Scalar, Nz>& problem, const ConstView<Scalar, Nz>& f,
                            Scalar f_operand_norm, const ConstView<Scalar, Nz>& lb,
                            const ConstView<Scalar, Nz>& ub, const BoxQpSettings<Scalar>& settings,
                            BoxQpWorkspace<Scalar, Nz>& w, SolveInfo& info) noexcept {
  const Scalar tol = settings.tolerance;
  const Scalar step = data.gradient_step;
  const Scalar momentum = data.momentum;
  const int period = settings.newton_attempt_period > 0 ? settings.newton_attempt_period : 1;
  w.iterate = w.best;
  w.hess_iterate.noalias() = data.hessian * w.iterate;
  w.extrapolated = w.iterate;
  w.hess_extrapolated = w.hess_iterate;
  for (int k = 0; k < settings.max_gradient_iterations; ++k) {
    w.gradient = w.hess_extrapolated + f;  // ∇q(y)
    w.previous = w.iterate;
    w.hess_previous = w.hess_iterate;
    w.iterate = (w.extrapolated - step * w.gradient).cwiseMax(lb).cwiseMin(ub);
    w.hess_iterate.noalias() = data.hessian * w.iterate;
    ++info.gradient_iterations;
    // Adaptive restart (O'Donoghue–Candès gradient test): drop the momentum when it points uphill.
    const bool restart = w.gradient.dot(w.iterate - w.previous) > Scalar(0);
    w.gradient = w.hess_iterate + f;  // ∇q(x), free thanks to the linearity of the gradient
    Certificate<Scalar> c;
    c.rounding = RoundingPart<Scalar, Nz>(allowance, kRigorousBound<Scalar> ? w.iterate.norm() + f_operand_norm : Scalar(0));
    c.bound = ProjectedGradient<Scalar, Nz>(w.iterate, w.gradient, lb, ub, w.residual) / data.min_eigenvalue *
                  allowance.relative +
              c.rounding;
    ConsiderBest<Scalar, Nz>(w.iterate, c, w);
    if (c.Final(tol)) return PhaseResult::kCertified;
    if (restart) {
      w.extrapolated = w.iterate;
      w.hess_extrapolated = w.hess_iterate;
    } else {
      w.extrapolated = w.iterate + momentum * (w.iterate - w.previous);
      w.hess_extrapolated = w.hess_iterate + momentum * (w.hess_iterate - w.hess_previous);
    }
    if ((k + 1) % period == 0) {
      // Moré–Toraldo: the gradient iterate identifies a face; one Newton step solves it.
      SidesFromPoint<Scalar, Nz>(w.iterate.data(), lb, ub, w.side);
      if (SolveFace<Scalar, Nz>(data, allowance, problem, lb, ub, tol, Nz, settings.newton_attempt_solves,
                                FaceMiss::kKeepProjection, w, info) == PhaseResult::kCertified) {
        return PhaseResult::kCertified;
      }
    }
  }
  return PhaseResult::kCapped;
}

}  // namespace holdfast::runtime::detail
