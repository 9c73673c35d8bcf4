#pragma once
/// @file
/// Phase 2 of the box-QP solver (box_qp.hpp): the dual active-set method of Goldfarb & Idnani,
/// specialised to box constraints and written in the metric of M = H⁻¹. Every iterate is the
/// exact optimum of the QP restricted to the bounds of the working set A,
///
///   U = U_unc + M_{:,A} w_A,   U_A = b_A,   w_A = M_AA⁻¹ (b_A − U_unc,A) = g_A,
///
/// with every multiplier of the right sign (the sign −side, box_qp_types.hpp). An iteration adds
/// the free bound with the largest dual gain violation²/s_j (s_j its Schur complement), or, when
/// an active multiplier reaches zero on the way, drops that bound (a partial step) and keeps
/// going towards the same bound. The dual objective increases, so no set repeats (in exact
/// arithmetic). The factor R of M_AA, T = R⁻¹ and P = M_{:,A} R⁻¹ are updated, never recomputed:
/// per iteration two gemvs (T r, P r), ≈ a²/2 + a·Nz multiply-adds, plus O(a·Nz) for a drop.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

#include <Eigen/Core>

#include "holdfast/runtime/box_qp_types.hpp"
#include "holdfast/runtime/dense_cholesky.hpp"
#include "holdfast/runtime/detail/column_kernels.hpp"
#include "holdfast/runtime/detail/box_qp_certificate.hpp"
#include "holdfast/runtime/status.hpp"

namespace holdfast::runtime::detail {

enum class PhaseResult : std::uint8_t {
  kCertified,     ///< the phase's point is final: it meets the tolerance, or its rounding dominates
  kNotCertified,  ///< it ended (optimal in its arithmetic, or a breakdown) above the tolerance
  kCapped,        ///< its iteration budget ran out
};

template <typename Scalar, int Nz>
Scalar PrepareColumn(const BoxQpData<Scalar, Nz>& data, int j, BoxQpWorkspace<Scalar, Nz>& w) noexcept;
template <typename Scalar, int Nz>
void AppendActive(int j, Scalar schur, Scalar inverse_d, Scalar sign, BoxQpWorkspace<Scalar, Nz>& w) noexcept;
template <typename Scalar, int Nz>
void DropActive(int k, BoxQpWorkspace<Scalar, Nz>& w) noexcept;

/// Phase 2's start from the empty working set: U = U_unc (workspace.unconstrained), every bound
/// a candidate.
template <typename Scalar, int Nz>
void StartFromEmptySet(const BoxQpData<Scalar, Nz>& data, const ConstView<Scalar, Nz>& lb,
                       const ConstView<Scalar, Nz>& ub, BoxQpWorkspace<Scalar, Nz>& w) noexcept {
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  for (int i = 0; i < Nz; ++i) w.side[i] = kFree;
  w.num_active = 0;
  w.schur_diagonal = data.inverse_hessian.diagonal();
  w.violation_floor = Scalar(16) * eps * (Scalar(1) + lb.array().abs().max(ub.array().abs())).matrix();
  w.face_solution = w.unconstrained;
}

/// Phase 2's hot start: the working set the previous solve's Phase 2 ended with, whose factors
/// R, T = R⁻¹ and P = M_{:,A} R⁻¹ are still in the workspace and still exact, since they depend
/// on H and the set only, not on f or the bounds. Any leading part A_q (the first q bounds in
/// factor order) comes with its factors for free — the leading q×q blocks of R and T and the
/// first q columns of P — and this QP's point on it is
///
///   y = Tᵀ r,  r = b_A − U_unc,A   (y_q, the first q entries, belongs to A_q alone),
///   w^(q) = T_qq y_q = M_{A_q A_q}⁻¹ r_q,   U = U_unc + P_q y_q.
///
/// The start is the longest prefix whose multipliers all have the right sign: a dual-feasible
/// start, from which the dual active set continues as from the empty set (the dual objective
/// still rises monotonically). Since w^(q+1) = w^(q) + T_{:q} y_q, every prefix is tested in one
/// pass of ≈ a² multiply-adds; no factor is updated (dropping bounds from the middle with
/// Givens rotations was measured dearer than re-adding them: ≈ 2.6 µs for the first of 54). With
/// a guess of the solution (the warm start: in a controller, the last plan shifted by one
/// stage), the prefix also ends at the first bound the guess does not hold at the same side: the
/// plan no longer predicts it, and a bound kept that the iteration must drop again costs
/// rotations over the whole factor. On the recorded recoveries that cut kept the worst sample at
/// cold's cost (docs/solver.md §4a).
/// Returns false — the caller then starts cold, having spent less than a mat-vec — when no
/// prefix qualifies, or when U_A misses b_A by more than √ε (the stored factors no longer
/// match M_AA: data changed in place or corrupted).
template <typename Scalar, int Nz>
bool StartFromPreviousSet(const BoxQpData<Scalar, Nz>& data, const ConstView<Scalar, Nz>& lb,
                          const ConstView<Scalar, Nz>& ub, const Scalar* guess, BoxQpWorkspace<Scalar, Nz>& w) noexcept {
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  const int a0 = w.num_active;
  if (a0 < 1 || a0 > Nz) return false;
  const auto bound_of = [&](int i) -> Scalar { return w.side[i] < 0 ? lb(i) : ub(i); };
  for (int p = 0; p < a0; ++p) {
    const int i = w.active_index[p];
    if (i < 0 || i >= Nz || w.side[i] == kFree) return false;  // not a set Phase 2 left: refuse
    w.multiplier_sign(p) = MultiplierSign(w.side[i], lb(i), ub(i));
  }
  Scalar* const residual = w.row.data();
  Scalar* const transformed = w.direction.data();  // y = Tᵀ r
  Scalar* const multiplier = w.multipliers.data();  // w^(q), grown one column at a time
  const Scalar* const t = w.inverse_factor_storage;
  for (int p = 0; p < a0; ++p) {
    const int i = w.active_index[p];
    residual[p] = bound_of(i) - w.unconstrained(i);
  }
  int predicted = a0;  // the prefix the guess still predicts
  for (int p = 0; guess != nullptr && p < a0; ++p) {
    const int i = w.active_index[p];
    if (!(w.side[i] < 0 ? guess[i] <= lb(i) : guess[i] >= ub(i))) {
      predicted = p;
      break;
    }
  }
  int kept = 0;
  for (int q = 0; q < predicted; ++q) {
    const Scalar* const tq = t + static_cast<std::ptrdiff_t>(q) * Nz;  // column q of T (rows 0..q)
    Scalar sum = Scalar(0);
    for (int m = 0; m <= q; ++m) sum += tq[m] * residual[m];
    transformed[q] = sum;
    multiplier[q] = Scalar(0);
    bool feasible = true;
    for (int m = 0; m <= q; ++m) {
      multiplier[m] += tq[m] * sum;
      feasible &= !(w.multiplier_sign(m) * multiplier[m] < Scalar(0));
    }
    if (feasible) kept = q + 1;
  }
  if (kept == 0) return false;
  // The multipliers of the kept prefix (the pass above left those of the whole set).
  UpperTriangularTimes(t, Nz, transformed, kept, multiplier);
  for (int p = kept; p < a0; ++p) w.side[w.active_index[p]] = kFree;
  w.num_active = kept;
  for (int k = 0; k < kept; ++k) residual[k] = -transformed[k];
  w.face_solution = w.unconstrained;  // U = U_unc − P_q (−y_q)
  SubtractColumnsTimes(w.basis_storage, Nz, Nz, residual, kept, w.face_solution.data());
  const Scalar drift_tolerance = std::sqrt(eps);
  for (int p = 0; p < kept; ++p) {
    const int i = w.active_index[p];
    const Scalar b = bound_of(i);
    const Scalar scale = Scalar(1) + std::abs(b) + std::abs(w.unconstrained(i));
    if (!(std::abs(w.face_solution(i) - b) <= drift_tolerance * scale)) return false;  // false for NaN
    w.face_solution(i) = b;
  }
  // The Schur complement of every candidate, M_jj − ‖P_{j,:}‖², fresh (not carried over samples),
  // and the candidates' rounding floors (active bounds are never candidates).
  w.schur_diagonal = data.inverse_hessian.diagonal();
  for (int k = 0; k < kept; ++k) {
    const Scalar* const column = w.basis_storage + static_cast<std::ptrdiff_t>(k) * Nz;
    for (int i = 0; i < Nz; ++i) w.schur_diagonal(i) -= column[i] * column[i];
  }
  w.violation_floor = Scalar(16) * eps * (Scalar(1) + lb.array().abs().max(ub.array().abs())).matrix();
  for (int p = 0; p < kept; ++p) w.violation_floor(w.active_index[p]) = std::numeric_limits<Scalar>::infinity();
  return true;
}

/// Phase 2 from the start StartFromEmptySet or StartFromPreviousSet left in the workspace, with
/// at most `max_iterations` adds and drops. Ends with the point's active variables put back on
/// their bounds, the projection onto the box in workspace.face_solution and its certificate (also
/// after a cap or a breakdown: Phase 3 then starts from a known bound).
template <typename Scalar, int Nz>
PhaseResult RunDualActiveSet(const BoxQpData<Scalar, Nz>& data, const RoundingAllowance<Scalar, Nz>& allowance,
                             const LinearTerm<Scalar, Nz>& f, const ConstView<Scalar, Nz>& lb,
                             const ConstView<Scalar, Nz>& ub, Scalar tolerance, int max_iterations,
                             BoxQpWorkspace<Scalar, Nz>& w, SolveInfo& info) noexcept {
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  const Scalar pivot_floor = Scalar(64) * eps;  // a Schur complement below pivot_floor·M_jj: dependent
  const auto bound_of = [&](int i) -> Scalar { return w.side[i] < 0 ? lb(i) : ub(i); };
  const auto rounding_floor = [&](int i) -> Scalar {
    return Scalar(16) * eps * (Scalar(1) + (std::abs(lb(i)) > std::abs(ub(i)) ? std::abs(lb(i)) : std::abs(ub(i))));
  };

  int iterations = 0;
  bool capped = false;
  int pending = -1;           // the bound being added, possibly over several partial steps
  Scalar pending_weight = 0;  // its multiplier so far
  std::int8_t pending_side = kFree;
  for (;;) {
    if (iterations >= max_iterations) {
      capped = true;
      break;
    }
    if (pending < 0) {
      // The free bound whose full step raises the dual objective most, violation² / Schur
      // complement (a steepest-edge choice: far fewer drops than "most violated"). Violations
      // below the rounding floor count as satisfied; active (and skipped) bounds have an
      // infinite floor, so the scan is one branch-free (vectorised) pass, then a max and a search
      // for its first occurrence (a max is exact in any order: the choice does not depend on the
      // SIMD width).
      const Scalar tiny = std::numeric_limits<Scalar>::min();
      const Scalar* const x = w.face_solution.data();
      Scalar* const score = w.score.data();
      for (int i = 0; i < Nz; ++i) {
        const Scalar below = lb(i) - x[i];
        const Scalar above = x[i] - ub(i);
        const Scalar violation = below > above ? below : above;
        const Scalar schur_i = w.schur_diagonal(i) > tiny ? w.schur_diagonal(i) : tiny;
        const Scalar gain = violation * violation / schur_i;
        score[i] = violation > w.violation_floor(i) ? gain : Scalar(0);
      }
      const Scalar best_score = w.score.maxCoeff();
      if (!(best_score > Scalar(0))) break;  // primal feasible: optimal
      int first = Nz;  // the smallest index of the maximum: a branch-free min-reduction
      for (int i = 0; i < Nz; ++i) {
        const int candidate = score[i] == best_score ? i : Nz;
        first = candidate < first ? candidate : first;
      }
      if (first >= Nz) break;
      pending = first;
      pending_side = lb(pending) - x[pending] > x[pending] - ub(pending) ? std::int8_t{kAtLower} : std::int8_t{kAtUpper};
      pending_weight = Scalar(0);
    }
    const int j = pending;
    const Scalar target = pending_side < 0 ? lb(j) : ub(j);
    const Scalar schur = PrepareColumn<Scalar, Nz>(data, j, w);
    if (!(schur > pivot_floor * data.inverse_hessian(j, j))) {
      // Numerically dependent on the working set. Before any partial step towards it, skip this
      // candidate for the rest of the phase (the final certificate says whether that mattered);
      // after partial steps, U already carries part of its multiplier: end the phase.
      if (pending_weight != Scalar(0)) break;
      w.violation_floor(j) = std::numeric_limits<Scalar>::infinity();
      pending = -1;
      continue;  // no iteration spent: the skip costs one PrepareColumn, and it happens once per bound
    }
    const Scalar inverse_d = Scalar(1) / std::sqrt(schur);  // early: off the critical path
    // A unit change of w_j moves U by s (workspace.step) and U_j by the Schur complement; w_j
    // moves in the direction of its required sign.
    const Scalar sign_j = pending_side < 0 ? Scalar(1) : Scalar(-1);
    const Scalar full = (target - w.face_solution(j)) * sign_j / schur;  // ≥ 0
    Scalar tau = full > Scalar(0) ? full : Scalar(0);
    int blocking = -1;
    // Usually no multiplier reaches 0 before the full step: test that first, in one branch-free
    // (vectorised) pass, and search for the blocking one only if there is one.
    int blocked = 0;
    {
      const Scalar* const sign = w.multiplier_sign.data();
      const Scalar* const multiplier = w.multipliers.data();
      const Scalar* const direction = w.direction.data();
      for (int p = 0; p < w.num_active; ++p) {
        const Scalar lambda = sign[p] * multiplier[p];
        const Scalar rate = -sign[p] * direction[p] * sign_j;  // dλ_p/dτ
        const Scalar lambda_plus = lambda > Scalar(0) ? lambda : Scalar(0);
        blocked |= static_cast<int>((rate < Scalar(0)) & (lambda_plus < tau * -rate));
      }
    }
    for (int p = 0; blocked != 0 && p < w.num_active; ++p) {
      const Scalar sign = w.multiplier_sign(p);
      if (sign == Scalar(0)) continue;  // fixed variable: no sign condition
      const Scalar lambda = sign * w.multipliers(p);
      const Scalar rate = -sign * w.direction(p) * sign_j;
      // λ_p reaches 0 at λ_p / −rate; compare without dividing (divide only on a new minimum).
      const Scalar lambda_plus = lambda > Scalar(0) ? lambda : Scalar(0);
      if (rate < Scalar(0) && lambda_plus < tau * -rate) {
        tau = lambda_plus / -rate;
        blocking = p;
      }
    }
    ++iterations;
    ++info.newton_iterations;
    const Scalar delta = sign_j * tau;
    w.face_solution += delta * w.step;
    w.multipliers.head(w.num_active) -= delta * w.direction.head(w.num_active);
    pending_weight += delta;
    if (blocking < 0) {
      w.multipliers(w.num_active) = pending_weight;
      AppendActive<Scalar, Nz>(j, schur, inverse_d, MultiplierSign(pending_side, lb(j), ub(j)), w);
      w.side[j] = pending_side;
      w.face_solution(j) = target;
      pending = -1;
    } else {
      const int i = w.active_index[blocking];
      w.face_solution(i) = bound_of(i);
      DropActive<Scalar, Nz>(blocking, w);
      w.violation_floor(i) = rounding_floor(i);  // free again: a candidate
    }
  }
  // The steps move U_A by rounding errors only: put the active variables back on their bounds.
  for (int p = 0; p < w.num_active; ++p) {
    const int i = w.active_index[p];
    w.face_solution(i) = bound_of(i);
  }
  // Certify the projection (free variables can sit a rounding error outside the box; after a cap
  // the projection is the best guess this phase has).
  w.face_solution = w.face_solution.cwiseMax(lb).cwiseMin(ub);
  if (!w.face_solution.allFinite()) return PhaseResult::kNotCertified;
  const Certificate<Scalar> c =
      Certify<Scalar, Nz>(data, allowance, f, w.face_solution, lb, ub, tolerance, w.face_gradient, w);
  ConsiderBest<Scalar, Nz>(w.face_solution, c, w);
  if (c.Final(tolerance)) return PhaseResult::kCertified;
  return capped ? PhaseResult::kCapped : PhaseResult::kNotCertified;
}

/// For a candidate bound j: r = R⁻ᵀ M_{A,j} = P_{j,:}ᵀ into workspace.row (free, since
/// P = M_{:,A} R⁻¹), z = M_AA⁻¹ M_{A,j} = T r into workspace.direction, and the step
/// s = M_{:,j} − P r = M_{:,j} − M_{:,A} z into workspace.step: two gemvs, ≈ a²/2 + a·Nz flops, no
/// triangular solve. Returns the Schur complement M_jj − ‖r‖² (= s_j).
template <typename Scalar, int Nz>
Scalar PrepareColumn(const BoxQpData<Scalar, Nz>& data, int j, BoxQpWorkspace<Scalar, Nz>& w) noexcept {
  const int a = w.num_active;
  const Scalar* const basis = w.basis_storage;
  const Scalar* const inverse_factor = w.inverse_factor_storage;
  Scalar* const row = w.row.data();
  Scalar* const direction = w.direction.data();
  Scalar* const step = w.step.data();
  Scalar row_norm = Scalar(0);
  for (int k = 0; k < a; ++k) {
    row[k] = basis[static_cast<std::ptrdiff_t>(k) * Nz + j];
    row_norm += row[k] * row[k];
  }
  // z = T r, then s = M_{:,j} − P r (column_kernels.hpp: axpys, sums left to right).
  UpperTriangularTimes(inverse_factor, Nz, row, a, direction);
  const Scalar* const m_j = data.inverse_hessian.data() + static_cast<std::ptrdiff_t>(j) * Nz;
  for (int i = 0; i < Nz; ++i) step[i] = m_j[i];
  SubtractColumnsTimes(basis, Nz, Nz, row, a, step);
  return data.inverse_hessian(j, j) - row_norm;
}

/// Adds bound j (after PrepareColumn) to R, T = R⁻¹ and P = M_{:,A} R⁻¹:
/// R' = [R r; 0 d], T' = [T −z/d; 0 1/d], P' = [P s/d], d = sqrt(Schur complement), given
/// inverse_d = 1/d. `sign` is the multiplier's required sign (MultiplierSign).
template <typename Scalar, int Nz>
void AppendActive(int j, Scalar schur, Scalar inverse_d, Scalar sign, BoxQpWorkspace<Scalar, Nz>& w) noexcept {
  const int a = w.num_active;
  w.multiplier_sign(a) = sign;
  CholeskyAppendInPlace(w.factor_rows(), a, w.row, schur);
  auto inverse_factor = w.inverse_factor();
  inverse_factor.col(a).head(a) = w.direction.head(a) * -inverse_d;
  inverse_factor.row(a).head(a).setZero();
  inverse_factor(a, a) = inverse_d;
  Scalar* const column = w.basis_storage + static_cast<std::ptrdiff_t>(a) * Nz;
  for (int i = 0; i < Nz; ++i) {
    const Scalar value = w.step(i) * inverse_d;
    column[i] = value;
    w.schur_diagonal(i) -= value * value;
  }
  w.violation_floor(j) = std::numeric_limits<Scalar>::infinity();  // active: never a candidate
  w.active_index[a] = j;
  ++w.num_active;
}

/// Removes active entry k (factor column, index, multiplier) and frees its variable, with the
/// Givens rotations that restore R applied to the columns of P and T as well; T then loses row
/// k. R is stored row-major (BoxQpWorkspace::factor_rows): a rotation of rows p, p+1 then runs
/// over two contiguous rows, and taking column k out is one move per row; with T's rows moved
/// per column, that made a drop ≈ 2.5× faster than the column-major version (same arithmetic,
/// bit for bit). Uses no other scratch.
template <typename Scalar, int Nz>
void DropActive(int k, BoxQpWorkspace<Scalar, Nz>& w) noexcept {
  using std::sqrt;
  const int a = w.num_active;
  Scalar* const r = w.factor_storage;  // row-major: R(i, j) at i·Nz + j
  Scalar* const basis = w.basis_storage;
  Scalar* const inverse_factor = w.inverse_factor_storage;
  const auto at = [](int i) { return static_cast<std::ptrdiff_t>(i) * Nz; };
  // Column k out of R: every row's entries right of it move one to the left. Row i holds
  // nonzeros from column i on, so it moves from max(k, i − 1) (R is Hessenberg from column k on).
  for (int i = 0; i < a; ++i) {
    const int start = k > i - 1 ? k : i - 1;
    if (start + 1 < a) {
      std::memmove(r + at(i) + start, r + at(i) + start + 1, sizeof(Scalar) * static_cast<std::size_t>(a - 1 - start));
    }
  }
  for (int p = k; p + 1 < a; ++p) {  // rotate rows (p, p+1) to clear R(p+1, p)
    Scalar* const row_p = r + at(p);
    Scalar* const row_q = row_p + Nz;
    const Scalar x0 = row_p[p];
    const Scalar y0 = row_q[p];
    const Scalar norm = sqrt(x0 * x0 + y0 * y0);
    const Scalar c = x0 / norm;
    const Scalar s = y0 / norm;
    row_p[p] = norm;
    row_q[p] = Scalar(0);
    for (int col = p + 1; col + 1 < a; ++col) {
      const Scalar x = row_p[col];
      const Scalar y = row_q[col];
      row_p[col] = c * x + s * y;
      row_q[col] = c * y - s * x;
    }
    // B ← B G_pᵀ on columns p, p+1 of P (all rows) and of T (rows 0..p+1: below, both columns
    // are zero, T being upper triangular and the earlier rotations mixing neighbours only).
    RotateColumnPair(basis + at(p), Nz, Nz, c, s);
    RotateColumnPair(inverse_factor + at(p), Nz, p + 2, c, s);
  }
  // The rotations keep the row norms of P; the dropped direction is now its last column.
  for (int i = 0; i < Nz; ++i) w.schur_diagonal(i) += basis[at(a - 1) + i] * basis[at(a - 1) + i];
  // T_new = (T Gᵀ) without row k and its last column. Column col (≥ k) now has nonzeros in rows
  // 0..col+1: rows k+1..col+1 move up one and row col+1 becomes an exact zero; columns left of k
  // were not rotated and keep their (upper-triangular) entries.
  for (int col = k; col + 1 < a; ++col) {
    Scalar* const t_col = inverse_factor + at(col);
    std::memmove(t_col + k, t_col + k + 1, sizeof(Scalar) * static_cast<std::size_t>(col + 1 - k));
    if (col + 1 < a - 1) t_col[col + 1] = Scalar(0);
  }
  w.side[w.active_index[k]] = kFree;
  for (int p = k; p + 1 < a; ++p) {
    w.active_index[p] = w.active_index[p + 1];
    w.multipliers(p) = w.multipliers(p + 1);
    w.multiplier_sign(p) = w.multiplier_sign(p + 1);
  }
  --w.num_active;
}

}  // namespace holdfast::runtime::detail
