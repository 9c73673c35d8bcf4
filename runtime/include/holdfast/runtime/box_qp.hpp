#pragma once
/// @file
/// Onboard solver for the strictly convex box-constrained QP of the condensed MPC:
///
///   minimise ½ UᵀHU + fᵀU   subject to   lb ≤ U ≤ ub      (U ∈ ℝ^Nz, H symmetric positive definite)
///
/// with H and M = H⁻¹ precomputed offline (docs/solver.md). Phases, in the order they run:
///   1. U = −M f; if it is inside the box, certify it (usually two mat-vecs in total), with at
///      most `max_refinements` Newton corrections U ← U − M v.
///   2. With settings.hot_start and a previous solve that ended in Phase 2b on the same M: the
///      dual active set from the longest leading part of that solve's working set whose
///      multipliers have the right sign (and that the warm start, if given, still predicts), its
///      factors carried in the workspace (one test of
///      ≈ a² multiply-adds, detail/box_qp_active_set.hpp); if no part qualifies, b. alone.
///      Otherwise:
///      a. Warm start: the face of the guess (its variables at or beyond a bound held there)
///         solved once (detail/box_qp_face.hpp); if it is optimal, done.
///      b. Dual active set (Goldfarb–Idnani) in the metric of M from U_unc
///         (detail/box_qp_active_set.hpp), at most `max_newton_iterations` adds and drops.
///      If that budget runs out, the face its point is on is solved once.
///   3. Fallback with a bounded cost: accelerated projected gradient with restarts, and every
///      `newton_attempt_period` iterations a solve of the face the iterate has identified
///      (detail/box_qp_fast_gradient.hpp).
///
/// Every phase ends with the same certificate (detail/box_qp_certificate.hpp): with g = HU + f
/// at a feasible U and v the projected gradient, U is the exact minimiser of the problem with
/// f − v, and ‖U − U*‖₂ ≤ min(‖v‖₂ / μ, sqrt(vᵀMv / μ)), μ ≤ λ_min(H); in double the bound also
/// covers the rounding of g and of itself, so it is rigorous for the stored H and f. The solver
/// stops when it is at most settings.tolerance and reports it as SolveInfo::optimality.
///
/// Onboard rules: header-only, Eigen + standard library, no heap, no exceptions, no statics,
/// every loop bounded by Nz or a settings cap. H and M are read through maps and never copied;
/// every vector and the three Nz×Nz update matrices live in the caller's workspace, which carries
/// nothing from one solve to the next except the working set a hot start may use.

#include <limits>
#include <type_traits>

#include <Eigen/Core>

#include "holdfast/runtime/box_qp_types.hpp"
#include "holdfast/runtime/detail/box_qp_active_set.hpp"
#include "holdfast/runtime/detail/box_qp_certificate.hpp"
#include "holdfast/runtime/detail/box_qp_face.hpp"
#include "holdfast/runtime/detail/box_qp_fast_gradient.hpp"
#include "holdfast/runtime/status.hpp"

namespace holdfast::runtime {

namespace detail {
template <typename T>
struct NonDeduced {
  using type = T;
};
template <typename Scalar, int Nz>
SolveInfo Solve(const BoxQpData<Scalar, Nz>& data, LinearTerm<Scalar, Nz> f, const Scalar* minimiser,
                const Scalar* lower, const Scalar* upper, const Scalar* warm_start, const BoxQpSettings<Scalar>& settings,
                BoxQpWorkspace<Scalar, Nz>& workspace, Scalar* solution) noexcept;
}  // namespace detail

/// Solves min ½UᵀHU + fᵀU s.t. lb ≤ U ≤ ub.
///
/// @param data        H, M = H⁻¹, the eigenvalue bounds and ‖H‖∞ (see BoxQpData).
/// @param linear      f (dim Nz). Vectors are any contiguous Eigen vector of Nz Scalars (a Matrix,
///                    a Map, a contiguous block); they are read in place, never copied.
/// @param lower       lb (dim Nz), finite, lower ≤ upper; lb_i = ub_i fixes U_i.
/// @param upper       ub (dim Nz).
/// @param warm_start  WarmStart(guess) or nullptr: a guess of U* (dim Nz), e.g. the previous
///                    solution shifted by one stage. Only its active set (entries at or beyond a
///                    bound) is used, and only when −M f is not already feasible: if that face is
///                    optimal the solve ends after one small factorisation; otherwise it costs
///                    ≈ 3 mat-vecs extra. With settings.hot_start and a carried working set,
///                    the face is not tried: the guess only cuts the carried set at the first
///                    bound it does not hold (detail/box_qp_active_set.hpp). Non-finite or above
///                    input_limit: kInvalidInput.
/// @param settings    caps and tolerance (BoxQpSettings).
/// @param workspace   caller-owned scratch; one per concurrent solve.
/// @param solution    output U (dim Nz); may be the same vector as the warm start.
/// @param seed        MinimiserSeed(value) or nothing: the caller's value of −M f (dim Nz), e.g.
///                    a generated controller's K z + k0, which saves Phase 1's mat-vec. It only
///                    seeds the phases: every certificate is computed from f itself, so its
///                    rounding can cost iterations but never accuracy. A non-finite entry makes
///                    the solver compute −M f itself. Must not alias the workspace.
/// @return status, iteration counts and the certified error bound. The output is finite and
///         within [lb, ub] for every status: on kMaxIterations it is the feasible point with the
///         smallest bound seen (bound in SolveInfo::optimality); on kInvalidInput it is the
///         projection of 0 onto the box (components with unusable bounds are 0).
template <typename Scalar, int Nz, typename Linear, typename Lower, typename Upper, typename Solution>
[[nodiscard]] SolveInfo SolveBoxQp(const BoxQpData<Scalar, Nz>& data, const Eigen::MatrixBase<Linear>& linear,
                                   const Eigen::MatrixBase<Lower>& lower, const Eigen::MatrixBase<Upper>& upper,
                                   typename detail::NonDeduced<WarmStart<Scalar, Nz>>::type warm_start,
                                   const BoxQpSettings<Scalar>& settings, BoxQpWorkspace<Scalar, Nz>& workspace,
                                   Eigen::MatrixBase<Solution>& solution,
                                   typename detail::NonDeduced<MinimiserSeed<Scalar, Nz>>::type seed = {}) noexcept {
  static_assert(detail::kIsContiguousVector<Linear, Scalar, Nz> && detail::kIsContiguousVector<Lower, Scalar, Nz> &&
                    detail::kIsContiguousVector<Upper, Scalar, Nz> && detail::kIsContiguousVector<Solution, Scalar, Nz>,
                "SolveBoxQp: f, lb, ub and the solution must be contiguous vectors of Nz Scalars (a Matrix, a Map or a "
                "contiguous block), not expressions: evaluate an expression into a vector first");
  return detail::Solve<Scalar, Nz>(data, detail::LinearTerm<Scalar, Nz>{linear.derived().data()}, seed.values(),
                                   lower.derived().data(), upper.derived().data(), warm_start.values(), settings,
                                   workspace, solution.derived().data());
}

/// Solves the same QP with the linear term given through its unconstrained minimiser: the QP
/// with f = −H·minimiser, taken as exact (f itself is never formed). For a caller that already
/// has the minimiser, like a generated controller's K z + k0 (mpc_step.hpp), this saves forming
/// f and the mat-vec −M f; every certificate uses the gradient H(U − minimiser) instead of
/// HU + f. (Only Phase 3's gradient steps use f = fl(−H·minimiser), formed once; their
/// certificates include that product's rounding in double.) A caller whose minimiser only
/// approximates −M f of its real f (to within δ in the 2-norm) adds √(L/μ)·δ to the returned
/// bound: the box QP's solution moves by at most that when f changes by H·(its minimiser's
/// change) (docs/solver.md §3a).
///
/// @param minimiser  the unconstrained minimiser (dim Nz), |entries| ≤ settings.input_limit
///                   (else kInvalidInput); may not alias the workspace.
/// The other parameters, the result and the output are those of SolveBoxQp.
template <typename Scalar, int Nz, typename Minimiser, typename Lower, typename Upper, typename Solution>
[[nodiscard]] SolveInfo SolveBoxQpFromMinimiser(const BoxQpData<Scalar, Nz>& data,
                                                const Eigen::MatrixBase<Minimiser>& minimiser,
                                                const Eigen::MatrixBase<Lower>& lower,
                                                const Eigen::MatrixBase<Upper>& upper,
                                                typename detail::NonDeduced<WarmStart<Scalar, Nz>>::type warm_start,
                                                const BoxQpSettings<Scalar>& settings,
                                                BoxQpWorkspace<Scalar, Nz>& workspace,
                                                Eigen::MatrixBase<Solution>& solution) noexcept {
  static_assert(detail::kIsContiguousVector<Minimiser, Scalar, Nz> && detail::kIsContiguousVector<Lower, Scalar, Nz> &&
                    detail::kIsContiguousVector<Upper, Scalar, Nz> && detail::kIsContiguousVector<Solution, Scalar, Nz>,
                "SolveBoxQpFromMinimiser: the minimiser, lb, ub and the solution must be contiguous vectors of Nz "
                "Scalars (a Matrix, a Map or a contiguous block), not expressions");
  return detail::Solve<Scalar, Nz>(data, detail::LinearTerm<Scalar, Nz>{}, minimiser.derived().data(),
                                   lower.derived().data(), upper.derived().data(), warm_start.values(), settings,
                                   workspace, solution.derived().data());
}

namespace detail {

/// Both entry points: `f` is the linear term, or absent when the QP is given by its unconstrained
/// minimiser (then `minimiser` is that minimiser, not a seed).
template <typename Scalar, int Nz>
SolveInfo Solve(const BoxQpData<Scalar, Nz>& data, LinearTerm<Scalar, Nz> f, const Scalar* minimiser,
                const Scalar* lower, const Scalar* upper, const Scalar* warm_start, const BoxQpSettings<Scalar>& settings,
                BoxQpWorkspace<Scalar, Nz>& w, Scalar* solution) noexcept {
  constexpr Scalar kInfinity = std::numeric_limits<Scalar>::infinity();
  SolveInfo info;
  info.optimality = std::numeric_limits<double>::infinity();
  const ConstView<Scalar, Nz> lb(lower);
  const ConstView<Scalar, Nz> ub(upper);
  const Scalar limit = settings.input_limit;
  const Scalar tol = settings.tolerance;

  const bool valid = limit > Scalar(0) && tol > Scalar(0) && data.min_eigenvalue > Scalar(0) &&
                     data.max_eigenvalue >= data.min_eigenvalue && data.gradient_step > Scalar(0) &&
                     data.momentum >= Scalar(0) && data.momentum < Scalar(1) && data.hessian_norm >= Scalar(0) &&
                     data.hessian_norm <= limit &&
                     ProblemVectorsValid<Scalar, Nz>(f.given() ? f.values : minimiser, lower, upper, limit) &&
                     (warm_start == nullptr || WithinLimit<Scalar, Nz>(warm_start, limit));
  if (!valid) {
    SafeOutput<Scalar, Nz>(lb, ub, limit, solution);
    return info;
  }
  const RoundingAllowance<Scalar, Nz> allowance = MakeRoundingAllowance<Scalar, Nz>(data);
  // The previous solve's working set is usable when that solve ended in Phase 2 on this M (its
  // factors depend on M and the set only); the key is M's address (box_qp_types.hpp).
  const bool hot = settings.hot_start && w.hot_set_valid && w.hot_set_key == data.inverse_hessian.data();

  // Phase 1: the unconstrained minimiser, −M f, or the caller's value of it. Test finiteness and
  // box membership in one pass (NaN fails both comparisons).
  bool inside = true;
  bool finite = true;
  if (minimiser != nullptr) {
    for (int i = 0; i < Nz; ++i) {
      const Scalar ui = minimiser[i];
      w.unconstrained(i) = ui;
      finite &= std::abs(ui) <= std::numeric_limits<Scalar>::max();
      inside &= static_cast<int>(ui >= lb(i)) & static_cast<int>(ui <= ub(i));  // int &: branch-free
    }
  }
  if (f.given() && (minimiser == nullptr || !finite)) {  // recompute
    w.unconstrained.noalias() = data.inverse_hessian * f.view();
    inside = true;
    finite = true;
    for (int i = 0; i < Nz; ++i) {
      const Scalar ui = -w.unconstrained(i);
      w.unconstrained(i) = ui;
      finite &= std::abs(ui) <= std::numeric_limits<Scalar>::max();
      inside &= static_cast<int>(ui >= lb(i)) & static_cast<int>(ui <= ub(i));  // int &: branch-free
    }
  }
  if (!finite) {  // only possible with corrupt data (H, M)
    SafeOutput<Scalar, Nz>(lb, ub, limit, solution);
    return info;
  }
  w.best_bound = kInfinity;
  PhaseResult result = PhaseResult::kNotCertified;
  if (inside) {
    info.phase = SolvePhase::kUnconstrained;
    w.face_solution = w.unconstrained;
    Certificate<Scalar> c = Certify<Scalar, Nz>(data, allowance, f, w.face_solution, lb, ub, tol, w.face_gradient, w);
    ConsiderBest<Scalar, Nz>(w.face_solution, c, w);
    // Newton correction U ← U − M v (M v is in residual_product whenever the cheap bound failed).
    for (int r = 0; r < settings.max_refinements && !c.Final(tol) && w.residual_product_valid; ++r) {
      w.face_solution -= w.residual_product;
      if (!((w.face_solution.array() >= lb.array()).all() && (w.face_solution.array() <= ub.array()).all())) break;
      ++info.face_solves;
      c = Certify<Scalar, Nz>(data, allowance, f, w.face_solution, lb, ub, tol, w.face_gradient, w);
      ConsiderBest<Scalar, Nz>(w.face_solution, c, w);
    }
    result = w.best_bound <= tol || c.Final(tol) ? PhaseResult::kCertified : PhaseResult::kNotCertified;
  } else {
    // Hot start: Phase 2b from the longest dual-feasible prefix of the previous solve's working
    // set that the warm start (if any) still predicts, its factors carried in the workspace
    // (detail/box_qp_active_set.hpp): one test of ≈ a² multiply-adds; refused, the solve goes on
    // cold. The warm start is read before `solution` is written (they may alias).
    const bool hot_started =
        hot && settings.max_newton_iterations > 0 && StartFromPreviousSet<Scalar, Nz>(data, lb, ub, warm_start, w);
    w.hot_set_valid = false;  // every phase from here on overwrites the factors
    if (hot_started) {
      info.phase = SolvePhase::kDualActiveSet;
      info.hot_start_accepted = true;
      result = RunDualActiveSet<Scalar, Nz>(data, allowance, f, lb, ub, tol, settings.max_newton_iterations, w, info);
      // A breakdown from the carried factors (not a cap): once more from the empty set.
      if (result == PhaseResult::kNotCertified && settings.max_newton_iterations > info.newton_iterations) {
        StartFromEmptySet<Scalar, Nz>(data, lb, ub, w);
        result = RunDualActiveSet<Scalar, Nz>(data, allowance, f, lb, ub, tol,
                                              settings.max_newton_iterations - info.newton_iterations, w, info);
      }
    } else {
      // Phase 2a: if the warm start's face is the optimal one, one small factorisation proves it.
      // Only while the block is small (≤ Nz/3): a wrong guess then costs ≈ 3 mat-vecs, where a
      // mid-size face would cost as much as the dual active set itself. The warm start is read
      // before `solution` is written (they may alias).
      // Not after a refused hot start: the set has changed too much for the guess's face too.
      if (warm_start != nullptr && !hot) {
        info.phase = SolvePhase::kWarmFace;
        SidesFromPoint<Scalar, Nz>(warm_start, lb, ub, w.side);
        result = SolveFace<Scalar, Nz>(data, allowance, f, lb, ub, tol, Nz / 3, 1, FaceMiss::kDiscard, w, info);
        info.warm_face_accepted = result == PhaseResult::kCertified;
      }
      if (result != PhaseResult::kCertified && settings.max_newton_iterations > 0) {
        // Phase 2b: dual active set from U_unc (the empty set). Starting it from the warm start's
        // set instead was measured slower on every recovery instance (docs/solver.md §4): that
        // set has to be built by adds, where the hot start's factors are already there.
        info.phase = SolvePhase::kDualActiveSet;
        StartFromEmptySet<Scalar, Nz>(data, lb, ub, w);
        result = RunDualActiveSet<Scalar, Nz>(data, allowance, f, lb, ub, tol, settings.max_newton_iterations, w, info);
      }
    }
    if (info.phase == SolvePhase::kDualActiveSet && result == PhaseResult::kCertified) {
      // The factors, active_index and side now describe the final working set: the next solve's
      // hot start (nothing below runs on this path).
      w.hot_set_valid = true;
      w.hot_set_key = data.inverse_hessian.data();
    }
    if (result == PhaseResult::kCapped) {
      info.phase = SolvePhase::kFaceAfterCap;
      // Out of budget: the face the last point is on is usually the optimal one or close.
      SidesFromPoint<Scalar, Nz>(w.face_solution.data(), lb, ub, w.side);
      result = SolveFace<Scalar, Nz>(data, allowance, f, lb, ub, tol, Nz, settings.newton_attempt_solves,
                                     FaceMiss::kKeepProjection, w, info);
    }
  }
  if (result != PhaseResult::kCertified && !(w.best_bound < kInfinity)) {
    // Phase 2 did not run (Newton cap 0) or broke down: start Phase 3 from a certified projection.
    info.phase = SolvePhase::kProjection;
    if (warm_start != nullptr) {
      w.face_solution = ConstView<Scalar, Nz>(warm_start).cwiseMax(lb).cwiseMin(ub);
    } else {
      w.face_solution = w.unconstrained.cwiseMax(lb).cwiseMin(ub);
    }
    const Certificate<Scalar> c = Certify<Scalar, Nz>(data, allowance, f, w.face_solution, lb, ub, tol, w.face_gradient, w);
    ConsiderBest<Scalar, Nz>(w.face_solution, c, w);
    if (c.Final(tol)) result = PhaseResult::kCertified;
  }
  if (result != PhaseResult::kCertified && w.best_bound < kInfinity) {
    info.phase = SolvePhase::kFastGradient;
    if (f.given()) {
      result = RunFastGradient<Scalar, Nz>(data, allowance, f, f.view(), Scalar(0), lb, ub, settings, w, info);
    } else {  // the gradient steps need f itself: form f = −H U_unc once
      w.linear.noalias() = data.hessian * w.unconstrained;
      w.linear = -w.linear;
      const Scalar operand_norm = kRigorousBound<Scalar> ? w.unconstrained.norm() : Scalar(0);
      result = RunFastGradient<Scalar, Nz>(data, allowance, f, ConstView<Scalar, Nz>(w.linear.data()), operand_norm,
                                           lb, ub, settings, w, info);
    }
  }
  if (!(w.best_bound < kInfinity) || !w.best.allFinite()) {
    SafeOutput<Scalar, Nz>(lb, ub, limit, solution);  // corrupt data: no finite iterate
    return info;
  }
  Eigen::Map<Eigen::Matrix<Scalar, Nz, 1>> output(solution);
  output = w.best.cwiseMax(lb).cwiseMin(ub);
  info.optimality = static_cast<double>(w.best_bound);
  // Final: converged when the best bound meets the tolerance; else the rounding of this data
  // dominated the bound (kSolvedInaccurate) or a cap ended the search (kMaxIterations).
  info.status = w.best_bound <= tol                  ? SolveStatus::kConverged
                : result == PhaseResult::kCertified ? SolveStatus::kSolvedInaccurate
                                                     : SolveStatus::kMaxIterations;
  return info;
}

}  // namespace detail
}  // namespace holdfast::runtime
