#pragma once
/// @file
/// Onboard solver for the strictly convex QP with general inequality rows besides the box:
///
///   minimise ½UᵀHU + fᵀU   subject to   lb ≤ U ≤ ub,   row_lower ≤ G U ≤ row_upper
///
/// (U ∈ ℝ^Nz, G ∈ ℝ^{Nc×Nz}; a row bound may be ±infinity, i.e. absent; the box is finite, as
/// the actuators' are). The constrained controllers' step (mpc_step.hpp) calls it for their QP
/// in U and their soft QP over [U; s]; box-only controllers keep box_qp.hpp, which this file does
/// not touch.
///
/// Method: the dual active-set method of Goldfarb & Idnani (1983) in the metric of M = H⁻¹, the
/// form of the box solver's Phase 2 (detail/box_qp_active_set.hpp, docs/solver.md §4) extended to
/// rows. Every constraint is written nᵀU ≥ b (a lower box bound n = e_i, an upper one n = −e_i,
/// b = −ub_i; a row n = ±g_i). Every iterate is the exact optimum on its working set A (plus,
/// during its partial steps, the candidate with its multiplier so far) with multipliers u ≥ 0: U = U_unc + M N_A u, U_unc = −M f. With S = N_Aᵀ M N_A = RᵀR the solver keeps
/// R, T = R⁻¹ and P = M N_A R⁻¹. For a candidate n: r = Pᵀn (a row of P for a box bound), the
/// active multipliers' rate z = T r, the primal step s = M n − P r (M n a column of M, or of the
/// offline M Gᵀ for a row) and the Schur complement nᵀMn − ‖r‖², by which nᵀU rises per unit of
/// the new multiplier. It adds the violated constraint of largest dual gain (violation² / Schur
/// complement, the complements of every box variable and row kept up to date), or, when an
/// active multiplier reaches zero on the way, drops that one and goes on towards the same
/// constraint. The dual objective rises, so no working set repeats (in exact arithmetic). G P is
/// kept beside P, so Pᵀn of a row is a row of it and the rows' values follow the iterate through
/// G s = G M n − (G P) r (G M n from the offline M Gᵀ or G M Gᵀ): per iteration ≈ a²/2 +
/// a·(Nz + Nc) multiply-adds, as axpys; O(a·(Nz + Nc)) per drop; no Nc·Nz pass after the start.
///
/// Statuses: kConverged when no constraint is violated by more than settings.feasibility_tolerance
/// (relative: (b − nᵀU) / (‖n‖ + |b|)) when the active set finishes (kSolvedInaccurate when the clamped output violates a row by more); kInfeasible when a violated
/// constraint can be neither reached by a primal step nor by a dual one (the hard constraints have
/// no common point with the box); kMaxIterations at the iteration cap; kInvalidInput for
/// non-finite data or bounds, lb > ub or row_lower > row_upper. The output is finite and within
/// [lb, ub] for every status: the last iterate clamped to the box (on kInvalidInput the projection
/// of 0 onto the box). On kInfeasible or kMaxIterations the rows may be violated: a controller
/// falls back to its box-only solve (docs/solver.md §9).
///
/// The certificate (RowsQpInfo::optimality): a bound on ‖U − U*_δ‖₂ from the stationarity residual
/// and the complementarity at the returned point, U*_δ the optimum with each row relaxed by its
/// violation at U (at most RowsQpInfo::violation, ≈ 1e-15 relative in practice); computed in Scalar, an estimate that
/// leaves the rounding of the residual out, not yet the rigorous bound of box_qp.hpp. It is
/// reported, not yet used for the status: its complementarity term is a square root (a slack of
/// 1e-13 on an active row with a multiplier of 10⁴ gives 1e-4 where the actual error is 1e-11).
/// The tests check that it holds and the result against an independent interior-point solver.
///
/// Onboard rules: header-only, Eigen + standard library, no heap, no exceptions, no statics,
/// every loop bounded by Nz, Nc or the iteration cap. H, M, G and M Gᵀ are read in place (H for the
/// certificate and for the Schur complements of nearly dependent candidates).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include <Eigen/Core>

#include "holdfast/runtime/box_qp_types.hpp"
#include "holdfast/runtime/dense_cholesky.hpp"
#include "holdfast/runtime/detail/column_kernels.hpp"
#include "holdfast/runtime/status.hpp"

namespace holdfast::runtime {

/// The offline part: views over caller-owned arrays (column-major, not copies).
template <typename Scalar, int Nz, int Nc>
struct RowsQpData {
  const Scalar* hessian;               ///< H (Nz×Nz), symmetric positive definite
  const Scalar* inverse_hessian;       ///< M = H⁻¹ (Nz×Nz)
  const Scalar* rows;                  ///< G (Nc×Nz, row-major: row i contiguous); nullptr when Nc = 0
  const Scalar* inverse_hessian_rows;  ///< M Gᵀ (Nz×Nc, column i = M g_i); nullptr when Nc = 0
  const Scalar* row_gram;              ///< G M Gᵀ (Nc×Nc, symmetric): the rows' Gram matrix in M; nullptr when Nc = 0
  Scalar min_eigenvalue;               ///< μ ≤ λ_min(H), > 0: the certificate's modulus
  /// The last `decoupled_tail` variables are decoupled (H_ij = 0 for i ≠ j when either is among
  /// them; slacks of soft rows): each starts on its lower bound with multiplier H_ii lb_i + f_i
  /// when that is ≥ 0, instead of being added later from its unconstrained value (−f_i / H_ii,
  /// far below 0 for a slack priced ρ: measured 100–360 iterations instead of 10–40).
  int decoupled_tail = 0;
};

template <typename Scalar>
struct RowsQpSettings {
  /// Adds plus drops plus skipped dependent candidates (each costs about an add, so the cap bounds
  /// the work); 0 (the default): derived from the size, 5·(Nz + Nc) + 20 (a second reading
  /// found random Nz = 60, Nc = 40 instances needing up to 348).
  int max_iterations = 0;
  /// Largest violation of a constraint the active set leaves, relative: (b − nᵀU) / (‖n‖ + |b|).
  Scalar feasibility_tolerance = sizeof(Scalar) >= sizeof(double) ? Scalar(1e-9) : Scalar(1e-4);
  Scalar input_limit = Scalar(1e12);  ///< |entries| of f, bounds and rows above this: kInvalidInput
  /// Optional (Nc entries, +infinity: none): the solve stops as soon as an active row's multiplier
  /// exceeds its limit (RowsQpInfo::limited, status kMaxIterations). A controller with soft rows
  /// passes their prices ρ: past ρ the row must give way, and the QP with slacks is solved instead
  /// (a hard solve that is infeasible otherwise runs on until the working set is full: measured 68
  /// iterations with multipliers up to 1e24 on a pitch moment beyond the thrust capacity).
  const Scalar* row_multiplier_limit = nullptr;
};

struct RowsQpInfo {
  SolveStatus status{SolveStatus::kInvalidInput};
  int iterations{0};       ///< adds plus drops plus skipped dependent candidates
  int active{0};           ///< active constraints at the end (box and rows)
  double violation{0.0};   ///< largest constraint violation at the returned point, as a distance in U
  double multiplier{0.0};  ///< largest multiplier of the active set
  bool limited{false};     ///< stopped by RowsQpSettings::row_multiplier_limit
  int limited_row{-1};     ///< the row whose multiplier passed its limit (when limited)
  /// No row violated at the returned point by more than √feasibility_tolerance times the box's
  /// size (1 + max |lb|, |ub|), as a distance: a solved-inaccurate result a controller may use
  /// (computed in Scalar, so a float caller needs no double arithmetic).
  bool nearly_feasible{false};
  /// Error bound ‖U − U*_δ‖₂ [input units], U*_δ the optimum with each row relaxed by its own
  /// violation at U, at most `violation` (U*_δ = U* when U violates no row): from the stationarity
  /// residual v = HU + f − N_A u and the complementarity Σ u_i s_i, ‖v‖/μ + sqrt(2 Σ u_i s_i / μ + ‖v‖²/μ²) (docs/solver.md §9a);
  /// computed in Scalar, so it leaves the rounding of v out (an estimate, not the rigorous bound of
  /// box_qp.hpp). +infinity when not computed (kInvalidInput, kInfeasible).
  double optimality{std::numeric_limits<double>::infinity()};
};

/// Caller-owned scratch for one solve at a time. Matrices are raw column-major arrays (so no
/// fixed-size Eigen object exceeds Nz elements, whatever Nz).
template <typename Scalar, int Nz, int Nc>
struct RowsQpWorkspace {
  static constexpr int kConstraints = 2 * Nz + 2 * Nc;
  alignas(64) Scalar basis[Nz * Nz];           ///< P = M N_A R⁻¹ (leading num_active columns)
  alignas(64) Scalar inverse_factor[Nz * Nz];  ///< T = R⁻¹ (upper triangular)
  alignas(64) Scalar factor[Nz * Nz];          ///< R (upper triangular), S = RᵀR
  alignas(64) WorkVector<Scalar, Nz> x, step, row, direction, multipliers, product;
  alignas(64) Scalar row_basis[(Nc > 0 ? Nc : 1) * Nz];  ///< G P (Nc × num_active, column-major, leading dimension Nc)
  alignas(64) Scalar row_step[Nc > 0 ? Nc : 1];            ///< G step: the rows' rate along the step
  alignas(64) Scalar row_value[Nc > 0 ? Nc : 1];
  alignas(64) Scalar row_norm[Nc > 0 ? Nc : 1];
  /// nᵀMn − ‖Pᵀn‖² of each box variable and row (the Schur complement it would enter with), kept
  /// up to date by every add and drop: the entering constraint's dual gain.
  Scalar schur_diagonal[Nz + Nc];
  int active_index[Nz];
  std::uint8_t is_active[kConstraints];
  int num_active;  ///< set by every solve (no initialiser: the type stays trivial, so a controller can overlay two)
};

/// sizeof(RowsQpWorkspace<Scalar, Nz, Nc>) for sizeof(Scalar) = scalar_bytes, on every target.
constexpr std::size_t RowsQpWorkspaceBytes(int nz, int nc, std::size_t scalar_bytes) noexcept {
  const auto padded = [](std::size_t bytes) { return (bytes + 63) / 64 * 64; };
  const auto n = static_cast<std::size_t>(nz);
  const auto c = static_cast<std::size_t>(nc > 0 ? nc : 1);
  // row_norm, schur_diagonal, the indices, the flags (then aligned to int) and the count follow row_value unpadded.
  const std::size_t tail = c * scalar_bytes + (n + static_cast<std::size_t>(nc)) * scalar_bytes + (4 * n + 2 * n + 2 * static_cast<std::size_t>(nc) + 3) / 4 * 4 + 4;
  return 3 * padded(n * n * scalar_bytes) + 6 * padded(n * scalar_bytes) + padded(c * n * scalar_bytes) + 2 * padded(c * scalar_bytes) +
         padded(tail);
}
static_assert(sizeof(RowsQpWorkspace<double, 60, 20>) == RowsQpWorkspaceBytes(60, 20, sizeof(double)));
static_assert(sizeof(RowsQpWorkspace<float, 7, 3>) == RowsQpWorkspaceBytes(7, 3, sizeof(float)));
static_assert(sizeof(RowsQpWorkspace<double, 5, 0>) == RowsQpWorkspaceBytes(5, 0, sizeof(double)));

namespace detail {

/// Constraint c of the nᵀU ≥ b form: c < Nz lower box, < 2Nz upper box, < 2Nz + Nc row lower,
/// else row upper.
template <typename Scalar, int Nz, int Nc>
struct RowsQpConstraints {
  const Scalar* lb;
  const Scalar* ub;
  const Scalar* row_lower;
  const Scalar* row_upper;
  const Scalar* g;   // G, row-major
  const Scalar* m;   // M, column-major
  const Scalar* mg;  // M Gᵀ, column-major

  static constexpr bool IsBox(int c) noexcept { return c < 2 * Nz; }
  static constexpr Scalar Sign(int c) noexcept { return (c < Nz || (c >= 2 * Nz && c < 2 * Nz + Nc)) ? Scalar(1) : Scalar(-1); }
  static constexpr int Index(int c) noexcept { return c < Nz ? c : c < 2 * Nz ? c - Nz : c < 2 * Nz + Nc ? c - 2 * Nz : c - 2 * Nz - Nc; }
  /// The other side of the same variable or row.
  static constexpr int Twin(int c) noexcept { return c < Nz ? c + Nz : c < 2 * Nz ? c - Nz : c < 2 * Nz + Nc ? c + Nc : c - Nc; }
  /// b of constraint c (−infinity: absent).
  Scalar Bound(int c) const noexcept {
    const int i = Index(c);
    return c < Nz ? lb[i] : c < 2 * Nz ? -ub[i] : c < 2 * Nz + Nc ? row_lower[i] : -row_upper[i];
  }
  /// nᵀU, given U and the row values G U.
  Scalar Value(int c, const Scalar* u, const Scalar* gu) const noexcept { return Sign(c) * (IsBox(c) ? u[Index(c)] : gu[Index(c)]); }
  /// The column M n without its sign: M_{:,i} or (M Gᵀ)_{:,i}.
  const Scalar* MColumn(int c) const noexcept {
    return (IsBox(c) ? m : mg) + static_cast<std::ptrdiff_t>(Index(c)) * Nz;
  }
  /// g_iᵀ v.
  Scalar RowDot(int i, const Scalar* v) const noexcept {
    Scalar s = Scalar(0);
    const Scalar* gi = g + static_cast<std::ptrdiff_t>(i) * Nz;
    for (int k = 0; k < Nz; ++k) s += gi[k] * v[k];
    return s;
  }
};

}  // namespace detail

/// Solves min ½UᵀHU + fᵀU s.t. lb ≤ U ≤ ub, row_lower ≤ G U ≤ row_upper. Vectors are raw arrays
/// of Nz (f, lb, ub, solution) and Nc (row bounds) Scalars; `solution` may not alias the others.
template <typename Scalar, int Nz, int Nc>
[[nodiscard]] RowsQpInfo SolveRowsQp(const RowsQpData<Scalar, Nz, Nc>& data, const Scalar* linear, const Scalar* lower,
                                     const Scalar* upper, const Scalar* row_lower, const Scalar* row_upper,
                                     const RowsQpSettings<Scalar>& settings, RowsQpWorkspace<Scalar, Nz, Nc>& w,
                                     Scalar* solution) noexcept {
  static_assert(Nz > 0 && Nc >= 0, "SolveRowsQp: Nz > 0, Nc >= 0");
  using std::abs;
  using Constraints = detail::RowsQpConstraints<Scalar, Nz, Nc>;
  using MatrixMap = Eigen::Map<Eigen::Matrix<Scalar, Nz, Nz>>;
  constexpr Scalar kInfinity = std::numeric_limits<Scalar>::infinity();
  constexpr int kConstraints = RowsQpWorkspace<Scalar, Nz, Nc>::kConstraints;
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  const Scalar limit = settings.input_limit;
  RowsQpInfo info;

  // Validation (NaN fails every comparison written this way).
  const int max_iterations = settings.max_iterations > 0 ? settings.max_iterations : 5 * (Nz + Nc) + 20;
  bool valid = settings.max_iterations >= 0 && settings.feasibility_tolerance > Scalar(0) && settings.feasibility_tolerance < kInfinity &&
               limit > Scalar(0) && data.min_eigenvalue > Scalar(0) && data.hessian != nullptr &&
               data.inverse_hessian != nullptr && (Nc == 0 || (data.rows != nullptr && data.inverse_hessian_rows != nullptr && data.row_gram != nullptr));
  for (int i = 0; valid && i < Nz; ++i) {
    valid = abs(linear[i]) <= limit && abs(lower[i]) <= limit && abs(upper[i]) <= limit && lower[i] <= upper[i];
  }
  for (int i = 0; valid && i < Nc; ++i) {
    const bool lower_ok = row_lower[i] == -kInfinity || abs(row_lower[i]) <= limit;
    const bool upper_ok = row_upper[i] == kInfinity || abs(row_upper[i]) <= limit;
    valid = lower_ok && upper_ok && row_lower[i] <= row_upper[i];
    Scalar norm2 = Scalar(0);
    for (int k = 0; valid && k < Nz; ++k) {
      const Scalar gik = data.rows[static_cast<std::ptrdiff_t>(i) * Nz + k];
      valid = abs(gik) <= limit;
      norm2 += gik * gik;
    }
    if (valid) {
      valid = norm2 > Scalar(0);  // a zero row constrains nothing or is infeasible: refuse it
      w.row_norm[i] = std::sqrt(norm2);
    }
  }
  // H, M and M Gᵀ are trusted offline data, as in box_qp.hpp (not scanned per solve: 2·Nz² compares
  // would cost more than the common case's solve); corrupt entries surface as a non-finite iterate,
  // which ends in the safe output below. M's diagonal must be positive.
  for (int k = 0; valid && k < Nz; ++k) valid = data.inverse_hessian[static_cast<std::ptrdiff_t>(k) * Nz + k] > Scalar(0);
  valid = valid && data.decoupled_tail >= 0 && data.decoupled_tail <= Nz;
  const auto safe_output = [&]() {
    for (int i = 0; i < Nz; ++i) {
      // Any finite ordered bounds are usable here (also beyond input_limit): the output stays in them.
      const bool usable = abs(lower[i]) <= std::numeric_limits<Scalar>::max() && abs(upper[i]) <= std::numeric_limits<Scalar>::max() &&
                          lower[i] <= upper[i];
      solution[i] = usable ? (Scalar(0) < lower[i] ? lower[i] : Scalar(0) > upper[i] ? upper[i] : Scalar(0)) : Scalar(0);
    }
  };
  if (!valid) {
    safe_output();
    info.violation = std::numeric_limits<double>::infinity();
    return info;
  }

  const Constraints cons{lower, upper, row_lower, row_upper, data.rows, data.inverse_hessian, data.inverse_hessian_rows};
  MatrixMap basis(w.basis), inverse_factor(w.inverse_factor), factor(w.factor);
  Eigen::Map<Eigen::Matrix<Scalar, (Nc > 0 ? Nc : 1), Nz>> row_basis(w.row_basis);
  for (int c = 0; c < kConstraints; ++c) w.is_active[c] = 0;
  w.num_active = 0;
  // U_unc = −M f.
  const Eigen::Map<const Eigen::Matrix<Scalar, Nz, Nz>> m(data.inverse_hessian);
  const Eigen::Map<const Eigen::Matrix<Scalar, Nz, 1>> f(linear);
  w.x.noalias() = m * f;
  w.x = -w.x;

  const auto norm_of = [&](int c) -> Scalar { return Constraints::IsBox(c) ? Scalar(1) : w.row_norm[Constraints::Index(c)]; };
  // The Schur complements on the empty working set: nᵀMn (M_ii, g_iᵀ M g_i).
  for (int i = 0; i < Nz; ++i) w.schur_diagonal[i] = data.inverse_hessian[static_cast<std::ptrdiff_t>(i) * (Nz + 1)];
  for (int i = 0; i < Nc; ++i) w.schur_diagonal[Nz + i] = data.row_gram[static_cast<std::ptrdiff_t>(i) * (Nc + 1)];
  // A violation b − nᵀU relative to the bound's size: the rounding of nᵀU grows with |U| (a second
  // reading: an absolute tolerance made accurate solves at |U| ~ 1e5 kSolvedInaccurate).
  const auto relative = [&](int c, Scalar gap) -> Scalar { return gap / (norm_of(c) + abs(cons.Bound(c))); };
  const auto update_rows = [&]() {
    for (int i = 0; i < Nc; ++i) w.row_value[i] = cons.RowDot(i, w.x.data());
  };
  // The entering constraint, or −1 when none is violated by more than the tolerance. Violated
  // means relatively (relative()); among the violated, the one whose full step raises the dual
  // objective most, violation² / Schur complement on the current working set (steepest edge, as
  // the box solver's Phase 2). On the 15 stored constrained instances in U (n = 60) that takes
  // 302 iterations in all, at most 33 (median 23), where the farthest in the metric of H
  // (violation²/nᵀMn, the Schur complement on the empty set) took 392, at most 51 (median 21),
  // and the farthest in U (violation/‖n‖) a median of 48, measured: the depth ceiling's rows at
  // neighbouring steps, nearly parallel, are no longer added and dropped in turn.
  // One pass per kind, one division per violated candidate only.
  const Scalar tolerance = settings.feasibility_tolerance;
  const Scalar tiny = std::numeric_limits<Scalar>::min();
  const auto most_violated = [&]() -> int {
    int chosen = -1;
    Scalar best = Scalar(0);
    const auto consider = [&](int c, Scalar gap, Scalar b, Scalar norm, Scalar schur) {
      // Skip a constraint whose other side is active: with lower ≤ upper both can only be met
      // together, and an equality's far side shows the drift of the active one (rounding), which
      // would read as infeasible (found by a second reading: lb = ub at |U| ~ 1e5).
      if (gap <= tolerance * (norm + abs(b)) || w.is_active[c] != 0 || w.is_active[Constraints::Twin(c)] != 0) return;
      // A complement at or below 0 (rounding of a dependent candidate) ranks first: prepare()
      // recomputes it and decides.
      const Scalar gain = gap * gap / (schur > tiny ? schur : tiny);
      if (gain > best) {
        best = gain;
        chosen = c;
      }
    };
    for (int i = 0; i < Nz; ++i) {
      consider(i, lower[i] - w.x(i), lower[i], Scalar(1), w.schur_diagonal[i]);
      consider(Nz + i, w.x(i) - upper[i], upper[i], Scalar(1), w.schur_diagonal[i]);
    }
    for (int i = 0; i < Nc; ++i) {
      if (row_lower[i] != -kInfinity) consider(2 * Nz + i, row_lower[i] - w.row_value[i], row_lower[i], w.row_norm[i], w.schur_diagonal[Nz + i]);
      if (row_upper[i] != kInfinity) consider(2 * Nz + Nc + i, w.row_value[i] - row_upper[i], row_upper[i], w.row_norm[i], w.schur_diagonal[Nz + i]);
    }
    return chosen;
  };
  // For candidate c: row = Pᵀn (a row of P for a box bound, of G P for a row: no dot products),
  // direction = T row (the active multipliers' rate, negated), step = M n − P row and row_step =
  // G step = G M n − (G P) row (G M n a row of M Gᵀ or a column of G M Gᵀ, offline), so the row
  // values follow the iterate in Nc·a instead of Nc·Nz multiply-adds. The products are the box
  // solver's kernels (detail/column_kernels.hpp), sums taken k = 0, 1, 2, …. Returns the Schur complement
  // nᵀMn − ‖row‖² (= nᵀ step) and nᵀMn in `nmn`.
  const auto prepare = [&](int c, Scalar& nmn) -> Scalar {
    const int a = w.num_active;
    const Scalar sign = Constraints::Sign(c);
    const int index = Constraints::Index(c);
    const bool box = Constraints::IsBox(c);
    Scalar* const row = w.row.data();
    Scalar* const direction = w.direction.data();
    Scalar* const step = w.step.data();
    Scalar row_norm2 = Scalar(0);
    {
      const Scalar* const source = box ? w.basis + index : w.row_basis + index;
      const std::ptrdiff_t stride = box ? Nz : (Nc > 0 ? Nc : 1);
      for (int k = 0; k < a; ++k) {
        const Scalar rk = sign * source[static_cast<std::ptrdiff_t>(k) * stride];
        row[k] = rk;
        row_norm2 += rk * rk;
      }
    }
    detail::UpperTriangularTimes(w.inverse_factor, Nz, row, a, direction);
    const Scalar* const mn = cons.MColumn(c);
    for (int i = 0; i < Nz; ++i) step[i] = sign * mn[i];
    detail::SubtractColumnsTimes(w.basis, Nz, Nz, row, a, step);
    if constexpr (Nc > 0) {
      if (box) {
        for (int i = 0; i < Nc; ++i) w.row_step[i] = sign * data.inverse_hessian_rows[static_cast<std::ptrdiff_t>(i) * Nz + index];
      } else {
        const Scalar* const gram = data.row_gram + static_cast<std::ptrdiff_t>(index) * Nc;
        for (int i = 0; i < Nc; ++i) w.row_step[i] = sign * gram[i];
      }
      detail::SubtractColumnsTimes(w.row_basis, Nc, Nc, row, a, w.row_step);
    }
    nmn = box ? mn[index] : data.row_gram[static_cast<std::ptrdiff_t>(index) * (Nc + 1)];  // n = ±e_i or ±g_i: the signs cancel
    return nmn - row_norm2;
  };
  // Adds candidate c (after prepare) with the Schur complement `schur` > 0.
  const auto append = [&](int c, Scalar schur, Scalar multiplier) {
    const int a = w.num_active;
    const Scalar d = std::sqrt(schur);
    const Scalar inverse_d = Scalar(1) / d;
    CholeskyAppendInPlace(factor, a, w.row, schur);
    for (int i = 0; i < a; ++i) inverse_factor(i, a) = -w.direction(i) * inverse_d;
    for (int k = 0; k < a; ++k) inverse_factor(a, k) = Scalar(0);
    inverse_factor(a, a) = inverse_d;
    for (int i = 0; i < Nz; ++i) {
      const Scalar v = w.step(i) * inverse_d;
      basis(i, a) = v;
      w.schur_diagonal[i] -= v * v;
    }
    for (int i = 0; i < Nc; ++i) {
      const Scalar v = w.row_step[i] * inverse_d;
      w.row_basis[static_cast<std::ptrdiff_t>(a) * Nc + i] = v;
      w.schur_diagonal[Nz + i] -= v * v;
    }
    w.multipliers(a) = multiplier;
    w.active_index[a] = c;
    w.is_active[c] = 1;
    ++w.num_active;
  };
  // Removes active entry k: Givens on R, the same on the columns of P and T; T loses row k.
  const auto drop = [&](int k) {
    const int a = w.num_active;
    CholeskyDeleteInPlace(factor, a, k, [&](int p, Scalar c, Scalar s) {
      RotateColumns(basis, Nz, p, c, s);
      RotateColumns(inverse_factor, p + 2, p, c, s);
      if constexpr (Nc > 0) RotateColumns(row_basis, Nc, p, c, s);
    });
    // The rotations keep the row norms of P and G P; the dropped direction is now their last column.
    for (int i = 0; i < Nz; ++i) w.schur_diagonal[i] += basis(i, a - 1) * basis(i, a - 1);
    for (int i = 0; i < Nc; ++i) w.schur_diagonal[Nz + i] += row_basis(i, a - 1) * row_basis(i, a - 1);
    for (int col = 0; col + 1 < a; ++col) {
      for (int row = k; row + 1 < a; ++row) inverse_factor(row, col) = inverse_factor(row + 1, col);
      for (int row = col + 1; row + 1 < a; ++row) inverse_factor(row, col) = Scalar(0);
    }
    w.is_active[w.active_index[k]] = 0;
    for (int p = k; p + 1 < a; ++p) {
      w.active_index[p] = w.active_index[p + 1];
      w.multipliers(p) = w.multipliers(p + 1);
    }
    --w.num_active;
  };

  SolveStatus status = SolveStatus::kMaxIterations;
  int iterations = 0;
  // Decoupled variables (slacks) start on their lower bound: for n = e_i decoupled from the active
  // ones, Pᵀn = 0, the step is M_ii e_i and the Schur complement M_ii, so the optimum on the working
  // set moves x_i from −f_i/H_ii to lb_i with multiplier H_ii lb_i + f_i.
  for (int i = Nz - data.decoupled_tail; i < Nz && iterations < max_iterations; ++i) {
    const Scalar slope = data.hessian[static_cast<std::ptrdiff_t>(i) * Nz + i] * lower[i] + linear[i];
    if (!(slope >= Scalar(0))) continue;
    Scalar scale;
    const Scalar schur = prepare(i, scale);
    w.x += slope * w.step;
    w.x(i) = lower[i];  // exact, not −f_i/H_ii + slope·M_ii rounded
    append(i, schur, slope);
    ++iterations;
  }
  update_rows();
  for (;;) {
    const int p = most_violated();
    if (p < 0) {
      status = SolveStatus::kConverged;
      break;
    }
    if (iterations >= max_iterations) break;
    Scalar pending = Scalar(0);  // the multiplier of p so far
    bool added = false;
    bool infeasible = false;
    bool skipped = false;
    while (!added && iterations < max_iterations) {
      const int a = w.num_active;
      Scalar scale;  // nᵀMn
      Scalar schur = prepare(p, scale);
      const Scalar violation = cons.Bound(p) - cons.Value(p, w.x.data(), w.row_value);  // > 0 while pending
      // Dependence. schur = nᵀMn − ‖r‖² = nᵀMn·sin²θ (θ the M-angle between n and the active
      // normals) cancels: its rounding is about ε·nᵀMn, relative ε/sin²θ, and the step's length
      // t = violation/schur leaves that fraction of the violation. Where it could exceed 1/50 of
      // the feasibility tolerance, recompute it as sᵀHs (one mat-vec), whose relative rounding is
      // about ε/sinθ: below sin²θ ≈ 1e-5 in double, 0.06 in float. (The fixed cut at sin²θ = 1e-3
      // did that mat-vec on most iterations of the depth-ceiling instances, whose rows at
      // neighbouring steps are nearly parallel: 2.6× the solve time, measured.) n counts as in the
      // span of the active normals (no primal step) below sinθ = 10²ε (2e-14 in double, 1e-5 in
      // float). A near-parallel but independent row — a state bound at two neighbouring prediction
      // steps — is then still added (found by a second reading: the cancelled form alone cut at
      // sinθ ≈ 5e-7, and in float at 1e-2).
      if (schur * settings.feasibility_tolerance < Scalar(50) * eps * scale) {
        const Eigen::Map<const Eigen::Matrix<Scalar, Nz, Nz>> h(data.hessian);
        w.product.noalias() = h * w.step;  // one mat-vec (H is symmetric: H s, not row by row)
        schur = w.step.dot(w.product);
      }
      // A full working set (Nz independent normals) leaves no primal direction either: the guard
      // keeps the factor within its Nz columns whatever the rounding.
      const bool primal = a < Nz && schur > Scalar(1e4) * eps * eps * scale;
      // Multiplier rates below ε of the largest are rounding (an exactly dependent n gives ±1e-17),
      // not a reason for a dual step that would be 10¹⁰ long.
      Scalar largest_rate = Scalar(0);
      for (int k = 0; k < a; ++k) largest_rate = abs(w.direction(k)) > largest_rate ? abs(w.direction(k)) : largest_rate;
      const Scalar rate_floor = Scalar(1000) * eps * largest_rate;
      Scalar t1 = kInfinity;
      int blocking = -1;
      for (int k = 0; k < a; ++k) {
        if (w.direction(k) > rate_floor) {
          const Scalar t = w.multipliers(k) / w.direction(k);
          if (t < t1) {
            t1 = t;
            blocking = k;
          }
        }
      }
      const Scalar t2 = primal ? (violation > Scalar(0) ? violation : Scalar(0)) / schur : kInfinity;
      if (t1 == kInfinity && t2 == kInfinity) {
        // No primal and no dual step. Before any partial step and with a violation at the
        // rounding level (10³ tolerances), the candidate is a numerically dependent constraint that
        // holds: skip it for the rest of the solve, as the box solver does (a second reading's
        // float case: two fixed variables and an equality row through the same vertex). Otherwise
        // the rows have no point in common with the box.
        if (pending == Scalar(0) && relative(p, violation) <= Scalar(1000) * settings.feasibility_tolerance) {
          w.is_active[p] = 2;
          skipped = true;
          ++iterations;  // it cost a prepare and a recheck: counted, so the cap bounds the work
          break;
        }
        infeasible = true;
        break;
      }
      ++iterations;
      const Scalar t = t1 < t2 ? t1 : t2;
      if (primal) {
        w.x += t * w.step;
        for (int i = 0; i < Nc; ++i) w.row_value[i] += t * w.row_step[i];
      }
      for (int k = 0; k < a; ++k) w.multipliers(k) -= t * w.direction(k);
      pending += t;
      if (settings.row_multiplier_limit != nullptr) {
        int over = !Constraints::IsBox(p) && pending > settings.row_multiplier_limit[Constraints::Index(p)] ? Constraints::Index(p) : -1;
        for (int k = 0; k < a && over < 0; ++k) {
          const int c = w.active_index[k];
          over = !Constraints::IsBox(c) && w.multipliers(k) > settings.row_multiplier_limit[Constraints::Index(c)] ? Constraints::Index(c) : -1;
        }
        if (over >= 0) {
          info.limited = true;
          info.limited_row = over;
          break;
        }
      }
      if (t2 <= t1) {
        append(p, schur, pending);
        added = true;
      } else if (blocking >= 0) {
        drop(blocking);
      } else {
        break;  // t non-finite (overflow): end; the finite check below gives the safe output
      }
    }
    if (infeasible) {
      status = SolveStatus::kInfeasible;
      break;
    }
    if (info.limited) break;  // status stays kMaxIterations
    if (skipped) continue;
    if (!added) break;  // the cap, inside a step
  }

  // Output: the iterate clamped to the box (it is within it up to rounding when converged).
  bool finite = true;
  for (int i = 0; i < Nz; ++i) finite &= abs(w.x(i)) <= std::numeric_limits<Scalar>::max();
  if (!finite) {
    safe_output();
    info.status = SolveStatus::kInvalidInput;  // only with corrupt data
    info.iterations = iterations;
    info.violation = std::numeric_limits<double>::infinity();
    return info;
  }
  for (int i = 0; i < Nz; ++i) {
    const Scalar v = w.x(i);
    solution[i] = v < lower[i] ? lower[i] : v > upper[i] ? upper[i] : v;
  }
  // Residuals at the returned point.
  for (int i = 0; i < Nc; ++i) w.row_value[i] = cons.RowDot(i, solution);
  Scalar violation = Scalar(0), relative_violation = Scalar(0);
  for (int c = 2 * Nz; c < kConstraints; ++c) {
    const Scalar b = cons.Bound(c);
    if (b == -kInfinity) continue;
    const Scalar gap = b - cons.Value(c, solution, w.row_value);
    const Scalar v = gap / norm_of(c);
    const Scalar r = relative(c, gap);
    violation = v > violation ? v : violation;
    relative_violation = r > relative_violation ? r : relative_violation;
  }
  Scalar largest = Scalar(0);
  for (int k = 0; k < w.num_active; ++k) largest = w.multipliers(k) > largest ? w.multipliers(k) : largest;
  // The certificate: v = H U + f − Σ u_k n_k (into step), and Σ u_k s_k with s_k the slack of the
  // active constraint k at U in the problem whose rows are each relaxed by their own violation at
  // U (so s_k = max(nᵀU − b, 0); U is feasible for that problem).
  // In Scalar (a float controller on a single-precision FPU does no double arithmetic: the
  // Cortex-M4 symbol check), widened once at the end.
  Scalar bound = kInfinity;
  if (status != SolveStatus::kInfeasible) {
    const Eigen::Map<const Eigen::Matrix<Scalar, Nz, Nz>> h(data.hessian);
    const Eigen::Map<const Eigen::Matrix<Scalar, Nz, 1>> u(solution);
    w.step.noalias() = h * u;
    w.step += f;
    Scalar complementarity = Scalar(0);
    for (int k = 0; k < w.num_active; ++k) {
      const int c = w.active_index[k];
      const Scalar uk = w.multipliers(k) > Scalar(0) ? w.multipliers(k) : Scalar(0);
      const Scalar sign = Constraints::Sign(c);
      if (Constraints::IsBox(c)) {
        w.step(Constraints::Index(c)) -= uk * sign;
      } else {
        const Scalar* gi = data.rows + static_cast<std::ptrdiff_t>(Constraints::Index(c)) * Nz;
        for (int i = 0; i < Nz; ++i) w.step(i) -= uk * sign * gi[i];
      }
      const Scalar slack = cons.Value(c, solution, w.row_value) - cons.Bound(c);
      complementarity += uk * (slack > Scalar(0) ? slack : Scalar(0));
    }
    const Scalar mu = data.min_eigenvalue;
    const Scalar residual = w.step.norm() / mu;
    bound = residual + std::sqrt(Scalar(2) * complementarity / mu + residual * residual);
    if (!(bound < kInfinity)) bound = kInfinity;
  }
  info.optimality = static_cast<double>(bound);
  // Nearly feasible: no row violated by more than √tolerance of the box's size, as a distance.
  Scalar box_size = Scalar(1);
  for (int i = 0; i < Nz; ++i) {
    box_size = abs(lower[i]) > box_size ? abs(lower[i]) : box_size;
    box_size = abs(upper[i]) > box_size ? abs(upper[i]) : box_size;
  }
  info.nearly_feasible = violation <= std::sqrt(settings.feasibility_tolerance) * box_size;
  info.status = status == SolveStatus::kConverged && relative_violation > settings.feasibility_tolerance ? SolveStatus::kSolvedInaccurate : status;
  info.iterations = iterations;
  info.active = w.num_active;
  info.violation = static_cast<double>(violation);
  info.multiplier = static_cast<double>(largest);
  return info;
}

}  // namespace holdfast::runtime
