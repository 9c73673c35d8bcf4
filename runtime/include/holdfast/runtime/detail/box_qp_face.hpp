#pragma once
/// @file
/// One Newton step on a face of the box (box_qp.hpp): the equality-constrained QP with the
/// variables of workspace.side held at their bounds (U_A = b_A) and the others free, solved once
/// through the smaller of two one-shot Cholesky factorisations,
///
///   primal, when |F| ≤ |A|:   H_FF U_F = −(f + H_{:,A} b_A)_F,
///   dual, otherwise:          U = U_unc + M_{:,A} M_AA⁻¹ (b_A − U_unc,A),
///
/// i.e. a block of at most Nz/2: ≤ (Nz/2)³/3 multiply-adds for the factorisation, ≈ 2·Nz² for the
/// right-hand side and the solution, plus the certificate. If the point satisfies the KKT
/// conditions (free variables inside the box, multipliers of the right sign) and certifies, it
/// is the solution. Used three ways: the warm start's face (Phase 2a), the face Phase 2 was on
/// when its budget ran out, and the face a Phase 3 gradient iterate has identified (Moré–Toraldo).

#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "holdfast/runtime/box_qp_types.hpp"
#include "holdfast/runtime/dense_cholesky.hpp"
#include "holdfast/runtime/detail/box_qp_active_set.hpp"
#include "holdfast/runtime/detail/box_qp_certificate.hpp"
#include "holdfast/runtime/status.hpp"

namespace holdfast::runtime::detail {

/// What a face solve does with a point that is not the solution.
enum class FaceMiss : std::uint8_t {
  kDiscard,         ///< return at once (the warm start: a wrong guess costs only the solve)
  kKeepProjection,  ///< certify its projection onto the box, keep it if it is the best point so
                    ///< far, correct the face and solve again (up to the given number of solves)
};

enum class FaceStepResult : std::uint8_t { kTooLarge, kBreakdown, kKkt, kNotKkt };

/// One solve of the face given by workspace.side (see the file comment), if its block is at most
/// `max_block` variables: the point into workspace.face_solution, its gradient (primal) or its
/// multipliers (dual) into workspace.face_gradient, and whether they satisfy the KKT conditions.
/// Uses workspace.factor (the one-shot factor), row, active_index and difference as scratch.
template <typename Scalar, int Nz>
FaceStepResult FaceStep(const BoxQpData<Scalar, Nz>& data, const LinearTerm<Scalar, Nz>& f,
                        const ConstView<Scalar, Nz>& lb, const ConstView<Scalar, Nz>& ub, int max_block,
                        BoxQpWorkspace<Scalar, Nz>& w, SolveInfo& info, bool& primal_form) noexcept {
  const auto bound_of = [&](int i) -> Scalar { return w.side[i] < 0 ? lb(i) : ub(i); };
  int num_active = 0;
  for (int i = 0; i < Nz; ++i) num_active += w.side[i] != kFree ? 1 : 0;
  const int num_free = Nz - num_active;
  const bool primal = num_free <= num_active;
  primal_form = primal;
  const int size = primal ? num_free : num_active;
  if (size > max_block) return FaceStepResult::kTooLarge;
  ++info.face_solves;

  auto& rhs = w.row;  // the block's right-hand side, then its solution
  if (primal) {
    // face_gradient = f + H_{:,A} b_A, the gradient at x with x_A = b_A, x_F = 0.
    if (f.given()) {
      w.face_gradient = f.view();
      for (int i = 0; i < Nz; ++i) {
        if (w.side[i] != kFree) w.face_gradient += bound_of(i) * data.hessian.col(i);
      }
    } else {  // = H (x − U_unc): one mat-vec
      for (int i = 0; i < Nz; ++i) w.difference(i) = (w.side[i] != kFree ? bound_of(i) : Scalar(0)) - w.unconstrained(i);
      w.face_gradient.noalias() = data.hessian * w.difference;
    }
  }
  int p = 0;
  for (int i = 0; i < Nz; ++i) {
    if ((w.side[i] == kFree) == primal) w.active_index[p++] = i;
  }
  const Scalar* const matrix = primal ? data.hessian.data() : data.inverse_hessian.data();
  auto factor = w.factor();
  for (int col = 0; col < size; ++col) {
    const int j = w.active_index[col];
    rhs(col) = primal ? -w.face_gradient(j) : bound_of(j) - w.unconstrained(j);
    for (int r = col; r < size; ++r) {  // lower triangle, column col
      factor(r, col) = matrix[static_cast<std::ptrdiff_t>(j) * Nz + w.active_index[r]];
    }
  }
  if (!CholeskyLowerInPlace(factor, size)) return FaceStepResult::kBreakdown;
  CholeskyLowerSolveInPlace(factor, size, rhs);
  if (!rhs.head(size).allFinite()) return FaceStepResult::kBreakdown;
  if (primal) {
    // face_gradient += H_{:,F} U_F: the complete gradient, for the sign test.
    for (int i = 0; i < Nz; ++i) {
      if (w.side[i] != kFree) w.face_solution(i) = bound_of(i);
    }
    for (int col = 0; col < size; ++col) {
      const int j = w.active_index[col];
      w.face_solution(j) = rhs(col);
      w.face_gradient += rhs(col) * data.hessian.col(j);
    }
  } else {
    w.face_solution = w.unconstrained;
    for (int col = 0; col < size; ++col) w.face_solution += rhs(col) * data.inverse_hessian.col(w.active_index[col]);
    w.face_gradient.setZero();  // g_F = 0 and g_A = M_AA⁻¹ (b_A − U_unc,A), for the sign test only
    for (int col = 0; col < size; ++col) {
      const int j = w.active_index[col];
      w.face_solution(j) = bound_of(j);
      w.face_gradient(j) = rhs(col);
    }
  }
  bool kkt = true;
  for (int i = 0; i < Nz; ++i) {
    const Scalar g = w.face_gradient(i);
    const Scalar u = w.face_solution(i);
    const std::int8_t s = w.side[i];
    kkt &= s == kFree ? static_cast<int>(u >= lb(i)) & static_cast<int>(u <= ub(i))  // int &: branch-free
                      : static_cast<int>(!(lb(i) < ub(i)) || (s < 0 ? g >= Scalar(0) : g <= Scalar(0)));
  }
  return kkt ? FaceStepResult::kKkt : FaceStepResult::kNotKkt;
}

/// Solves the face given by workspace.side, at most `max_solves` times: after a solve whose point
/// is not the solution (kKeepProjection), the projection is certified and the face corrected — a
/// variable at a bound stays held there only if its gradient has the right sign, the others are
/// free — as in a primal–dual active-set step. Bounded: each solve costs one face factorisation
/// and one certificate. Returns kCertified when a point is final (see Certificate::Final).
template <typename Scalar, int Nz>
PhaseResult SolveFace(const BoxQpData<Scalar, Nz>& data, const RoundingAllowance<Scalar, Nz>& allowance,
                      const LinearTerm<Scalar, Nz>& f, const ConstView<Scalar, Nz>& lb,
                      const ConstView<Scalar, Nz>& ub, Scalar tolerance, int max_block, int max_solves, FaceMiss miss,
                      BoxQpWorkspace<Scalar, Nz>& w, SolveInfo& info) noexcept {
  for (int solve = 0; solve < max_solves; ++solve) {
    bool primal = false;
    const FaceStepResult step = FaceStep<Scalar, Nz>(data, f, lb, ub, max_block, w, info, primal);
    if (step == FaceStepResult::kTooLarge || step == FaceStepResult::kBreakdown) return PhaseResult::kNotCertified;
    const bool kkt = step == FaceStepResult::kKkt;
    if (!kkt && miss == FaceMiss::kDiscard) return PhaseResult::kNotCertified;
    if (!kkt) w.face_solution = w.face_solution.cwiseMax(lb).cwiseMin(ub);
    // In float the accumulated primal gradient serves the (estimated) bound when the point is a
    // KKT point; otherwise, and always in double, a fresh g = HU + f does, so that the bound
    // covers its rounding (the accumulation's would grow with |f|).
    const bool reuse_gradient = !kRigorousBound<Scalar> && kkt && primal;
    const Certificate<Scalar> c =
        reuse_gradient
            ? BoundFromGradient<Scalar, Nz>(data, allowance, w.face_solution, w.face_gradient, lb, ub, Scalar(0), tolerance, w)
            : Certify<Scalar, Nz>(data, allowance, f, w.face_solution, lb, ub, tolerance, w.face_gradient, w);
    ConsiderBest<Scalar, Nz>(w.face_solution, c, w);
    if (c.Final(tolerance)) return PhaseResult::kCertified;  // a bound is a bound, KKT or not
    if (kkt) return PhaseResult::kNotCertified;              // the face's own optimum: nothing to correct
    // Correct the face from the projection and its gradient (in face_gradient after Certify).
    bool changed = false;
    for (int i = 0; i < Nz; ++i) {
      const Scalar u = w.face_solution(i);
      const Scalar g = w.face_gradient(i);
      const std::int8_t side = u <= lb(i) && (g >= Scalar(0) || !(lb(i) < ub(i))) ? std::int8_t{kAtLower}
                               : u >= ub(i) && g <= Scalar(0)                      ? std::int8_t{kAtUpper}
                                                                                   : std::int8_t{kFree};
      changed |= side != w.side[i];
      w.side[i] = side;
    }
    if (!changed) return PhaseResult::kNotCertified;
  }
  return PhaseResult::kNotCertified;
}

}  // namespace holdfast::runtime::detail
