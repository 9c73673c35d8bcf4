#pragma once
/// @file
/// Onboard solver for the strictly convex QP with general inequality rows besides the box:
///
///   minimise ½UᵀHU + fᵀU   subject to   lb ≤ U ≤ ub,   row_lower ≤ G U ≤ row_upper
///
/// (U ∈ ℝ^Nz, G ∈ ℝ^{Nc×Nz}; a row bound may be ±infinity, i.e. absent; the box is finite, as
/// the actuators' are). This is the first piece of state and output constraints (issue 17): the
/// solver alone, not yet emitted into generated controllers; box-only controllers keep
/// box_qp.hpp, which this file does not touch.
///
/// Method: the dual active-set method of Goldfarb & Idnani (1983) in its product form, as in
/// Powell's ZQPCVX and Turlach's QuadProg. Every constraint is written nᵀU ≥ b (a lower box bound
/// n = e_i, an upper one n = −e_i, b = −ub_i; a row n = ±g_i). With H = L Lᵀ the solver keeps
/// J = L⁻ᵀ Q and an upper triangular R with Jᵀ N_A = [R; 0] for the active normals N_A; it starts
/// at the unconstrained minimiser −H⁻¹f = −J₀J₀ᵀf with no constraint active, and every iterate is
/// the exact optimum of the QP restricted to its active set with multipliers ≥ 0. An iteration
/// adds the most violated constraint (violation / ‖n‖), or, when an active multiplier reaches zero
/// on the way, drops that one and goes on towards the same constraint. The dual objective rises,
/// so no active set repeats (in exact arithmetic); J and R are updated by Givens rotations, never
/// refactorised: O(Nz²) per add or drop (plus Nc·Nz to evaluate the rows per added constraint).
///
/// Statuses: kConverged when no constraint is violated by more than settings.tolerance (in the
/// constraint's own units divided by ‖n‖, i.e. as a distance in U); kInfeasible when a violated
/// constraint can be neither reached by a primal step nor by a dual one (the hard constraints have
/// no common point with the box); kMaxIterations at the iteration cap; kInvalidInput for
/// non-finite data or bounds, lb > ub or row_lower > row_upper. The output is finite and within
/// [lb, ub] for every status: the last iterate clamped to the box (on kInvalidInput the projection
/// of 0 onto the box). On kInfeasible or kMaxIterations the rows may be violated: a controller
/// falls back to its box-only solve (docs/solver.md §9).
///
/// What this solver does not give yet (docs/solver.md §9): the certified error bound of
/// box_qp.hpp. RowsQpInfo reports the KKT residuals instead (the largest violation, the largest
/// multiplier); the tests check the result against an independent interior-point solver.
///
/// Onboard rules: header-only, Eigen + standard library, no heap, no exceptions, no statics,
/// every loop bounded by Nz, Nc or settings.max_iterations. H, L⁻ᵀ and G are read through maps.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include <Eigen/Core>

#include "holdfast/runtime/box_qp_types.hpp"
#include "holdfast/runtime/status.hpp"

namespace holdfast::runtime {

/// The offline part: views over caller-owned arrays (column-major Nz×Nz for H and L⁻ᵀ, row-major
/// Nc×Nz for G), not copies.
template <typename Scalar, int Nz, int Nc>
struct RowsQpData {
  const Scalar* hessian;         ///< H, symmetric positive definite
  const Scalar* inverse_factor;  ///< J₀ = L⁻ᵀ, upper triangular, H = L Lᵀ (column-major)
  const Scalar* rows;            ///< G (row-major, Nc×Nz); may be nullptr when Nc = 0
};

template <typename Scalar>
struct RowsQpSettings {
  int max_iterations = 200;  ///< adds plus drops
  /// Largest accepted violation of a constraint, as a distance in U (violation / ‖n‖).
  Scalar tolerance = sizeof(Scalar) >= sizeof(double) ? Scalar(1e-9) : Scalar(1e-4);
  Scalar input_limit = Scalar(1e12);  ///< |entries| of f, bounds and rows above this: kInvalidInput
};

struct RowsQpInfo {
  SolveStatus status{SolveStatus::kInvalidInput};
  int iterations{0};       ///< adds plus drops
  int active{0};           ///< active constraints at the end (box and rows)
  double violation{0.0};   ///< largest constraint violation at the returned point, as a distance in U
  double multiplier{0.0};  ///< largest multiplier of the active set
};

/// Caller-owned scratch for one solve at a time. Matrices are raw column-major arrays (so no
/// fixed-size Eigen object exceeds Nz elements, whatever Nz).
template <typename Scalar, int Nz, int Nc>
struct RowsQpWorkspace {
  static constexpr int kConstraints = 2 * Nz + 2 * Nc;
  alignas(64) Scalar j[Nz * Nz];  ///< J = L⁻ᵀ Q
  alignas(64) Scalar r[Nz * Nz];  ///< R (upper triangular, leading num_active columns)
  alignas(64) WorkVector<Scalar, Nz> x, d, z, dual_step, multipliers;
  alignas(64) Scalar row_value[Nc > 0 ? Nc : 1];
  alignas(64) Scalar row_norm[Nc > 0 ? Nc : 1];
  int active_index[Nz];
  std::uint8_t is_active[kConstraints];
  int num_active = 0;
};

namespace detail {

/// Constraint c of the nᵀU ≥ b form: c < Nz lower box, < 2Nz upper box, < 2Nz + Nc row lower,
/// else row upper.
template <typename Scalar, int Nz, int Nc>
struct RowsQpConstraints {
  const Scalar* lb;
  const Scalar* ub;
  const Scalar* row_lower;
  const Scalar* row_upper;
  const Scalar* g;  // G, row-major

  static constexpr int Kind(int c) noexcept { return c < Nz ? 0 : c < 2 * Nz ? 1 : c < 2 * Nz + Nc ? 2 : 3; }
  static constexpr int Index(int c) noexcept { return c < Nz ? c : c < 2 * Nz ? c - Nz : c < 2 * Nz + Nc ? c - 2 * Nz : c - 2 * Nz - Nc; }
  /// b of constraint c (−infinity: absent).
  Scalar Bound(int c) const noexcept {
    const int i = Index(c);
    switch (Kind(c)) {
      case 0: return lb[i];
      case 1: return -ub[i];
      case 2: return row_lower[i];
      default: return -row_upper[i];
    }
  }
  /// nᵀv for a vector v (row values of G v given for rows: gv).
  Scalar Dot(int c, const Scalar* v, const Scalar* gv) const noexcept {
    const int i = Index(c);
    switch (Kind(c)) {
      case 0: return v[i];
      case 1: return -v[i];
      case 2: return gv[i];
      default: return -gv[i];
    }
  }
  Scalar RowDot(int i, const Scalar* v) const noexcept {
    Scalar s = Scalar(0);
    const Scalar* gi = g + static_cast<std::ptrdiff_t>(i) * Nz;
    for (int k = 0; k < Nz; ++k) s += gi[k] * v[k];
    return s;
  }
  /// d = Jᵀ n.
  void Project(int c, const Scalar* j, Scalar* d) const noexcept {
    const int i = Index(c);
    const int kind = Kind(c);
    if (kind < 2) {
      const Scalar sign = kind == 0 ? Scalar(1) : Scalar(-1);
      for (int col = 0; col < Nz; ++col) d[col] = sign * j[static_cast<std::ptrdiff_t>(col) * Nz + i];
    } else {
      const Scalar sign = kind == 2 ? Scalar(1) : Scalar(-1);
      const Scalar* gi = g + static_cast<std::ptrdiff_t>(i) * Nz;
      for (int col = 0; col < Nz; ++col) {
        const Scalar* jc = j + static_cast<std::ptrdiff_t>(col) * Nz;
        Scalar s = Scalar(0);
        for (int k = 0; k < Nz; ++k) s += jc[k] * gi[k];
        d[col] = sign * s;
      }
    }
  }
};

/// Rotates columns p, q of the column-major n×n array a: (a_p, a_q) ← (c a_p + s a_q, −s a_p + c a_q).
template <typename Scalar, int N>
void RotateColumnPair(Scalar* a, int p, int q, Scalar c, Scalar s) noexcept {
  Scalar* ap = a + static_cast<std::ptrdiff_t>(p) * N;
  Scalar* aq = a + static_cast<std::ptrdiff_t>(q) * N;
  for (int k = 0; k < N; ++k) {
    const Scalar x = ap[k], y = aq[k];
    ap[k] = c * x + s * y;
    aq[k] = -s * x + c * y;
  }
}

template <typename Scalar>
void Givens(Scalar a, Scalar b, Scalar& c, Scalar& s, Scalar& h) noexcept {
  h = std::hypot(a, b);
  if (h == Scalar(0)) {
    c = Scalar(1);
    s = Scalar(0);
  } else {
    c = a / h;
    s = b / h;
  }
}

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
  constexpr Scalar kInfinity = std::numeric_limits<Scalar>::infinity();
  constexpr int kConstraints = RowsQpWorkspace<Scalar, Nz, Nc>::kConstraints;
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  const Scalar limit = settings.input_limit;
  RowsQpInfo info;

  // Validation (NaN fails every comparison written this way).
  bool valid = settings.max_iterations >= 0 && settings.tolerance > Scalar(0) && limit > Scalar(0) &&
               data.hessian != nullptr && data.inverse_factor != nullptr && (Nc == 0 || data.rows != nullptr);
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
  for (int k = 0; valid && k < Nz * Nz; ++k) valid = abs(data.hessian[k]) <= limit && abs(data.inverse_factor[k]) <= limit;
  const auto safe_output = [&]() {
    for (int i = 0; i < Nz; ++i) {
      const bool usable = abs(lower[i]) <= limit && abs(upper[i]) <= limit && lower[i] <= upper[i];
      solution[i] = usable ? (Scalar(0) < lower[i] ? lower[i] : Scalar(0) > upper[i] ? upper[i] : Scalar(0)) : Scalar(0);
    }
  };
  if (!valid) {
    safe_output();
    info.violation = std::numeric_limits<double>::infinity();
    return info;
  }

  const detail::RowsQpConstraints<Scalar, Nz, Nc> cons{lower, upper, row_lower, row_upper, data.rows};
  Scalar* const J = w.j;
  Scalar* const R = w.r;
  for (int k = 0; k < Nz * Nz; ++k) J[k] = data.inverse_factor[k];
  for (int c = 0; c < kConstraints; ++c) w.is_active[c] = 0;
  w.num_active = 0;
  // x = −J₀ J₀ᵀ f (H⁻¹ = L⁻ᵀ L⁻¹).
  for (int col = 0; col < Nz; ++col) {
    Scalar s = Scalar(0);
    const Scalar* jc = J + static_cast<std::ptrdiff_t>(col) * Nz;
    for (int k = 0; k < Nz; ++k) s += jc[k] * linear[k];
    w.d(col) = s;
  }
  for (int k = 0; k < Nz; ++k) w.x(k) = Scalar(0);
  for (int col = 0; col < Nz; ++col) {
    const Scalar* jc = J + static_cast<std::ptrdiff_t>(col) * Nz;
    const Scalar dc = w.d(col);
    for (int k = 0; k < Nz; ++k) w.x(k) -= jc[k] * dc;
  }

  const auto norm_of = [&](int c) -> Scalar { return detail::RowsQpConstraints<Scalar, Nz, Nc>::Kind(c) < 2 ? Scalar(1) : w.row_norm[detail::RowsQpConstraints<Scalar, Nz, Nc>::Index(c)]; };
  const auto update_rows = [&]() {
    for (int i = 0; i < Nc; ++i) w.row_value[i] = cons.RowDot(i, w.x.data());
  };
  // The most violated inactive constraint (distance in U), or −1.
  const auto most_violated = [&](Scalar& worst) -> int {
    int chosen = -1;
    worst = Scalar(0);
    for (int c = 0; c < kConstraints; ++c) {
      const Scalar b = cons.Bound(c);
      if (w.is_active[c] != 0 || b == -kInfinity) continue;
      const Scalar violation = (b - cons.Dot(c, w.x.data(), w.row_value)) / norm_of(c);
      if (violation > worst) {
        worst = violation;
        chosen = c;
      }
    }
    return chosen;
  };
  // Removes active entry l: R's column l out, Givens back to triangular, the same rotations on J.
  const auto drop = [&](int l) {
    const int q = w.num_active;
    for (int col = l; col + 1 < q; ++col) {
      for (int row = 0; row < Nz; ++row) R[static_cast<std::ptrdiff_t>(col) * Nz + row] = R[static_cast<std::ptrdiff_t>(col + 1) * Nz + row];
    }
    for (int k = l; k + 1 < q; ++k) {
      Scalar c, s, h;
      detail::Givens(R[static_cast<std::ptrdiff_t>(k) * Nz + k], R[static_cast<std::ptrdiff_t>(k) * Nz + k + 1], c, s, h);
      for (int col = k; col + 1 < q; ++col) {
        Scalar* rc = R + static_cast<std::ptrdiff_t>(col) * Nz;
        const Scalar a = rc[k], b = rc[k + 1];
        rc[k] = c * a + s * b;
        rc[k + 1] = -s * a + c * b;
      }
      R[static_cast<std::ptrdiff_t>(k) * Nz + k + 1] = Scalar(0);
      detail::RotateColumnPair<Scalar, Nz>(J, k, k + 1, c, s);
    }
    w.is_active[w.active_index[l]] = 0;
    for (int p = l; p + 1 < q; ++p) {
      w.active_index[p] = w.active_index[p + 1];
      w.multipliers(p) = w.multipliers(p + 1);
    }
    --w.num_active;
  };

  update_rows();
  SolveStatus status = SolveStatus::kMaxIterations;
  int iterations = 0;
  for (;;) {
    Scalar worst;
    const int p = most_violated(worst);
    if (p < 0 || worst <= settings.tolerance) {
      status = SolveStatus::kConverged;
      break;
    }
    if (iterations >= settings.max_iterations) break;
    Scalar pending = Scalar(0);  // the multiplier of p so far
    Scalar slack = cons.Dot(p, w.x.data(), w.row_value) - cons.Bound(p);  // < 0
    bool added = false;
    bool infeasible = false;
    while (!added && iterations < settings.max_iterations) {
      const int q = w.num_active;
      cons.Project(p, J, w.d.data());
      // z = J[:, q:] d[q:], the primal step; dual_step = R⁻¹ d[:q].
      for (int k = 0; k < Nz; ++k) w.z(k) = Scalar(0);
      for (int col = q; col < Nz; ++col) {
        const Scalar* jc = J + static_cast<std::ptrdiff_t>(col) * Nz;
        const Scalar dc = w.d(col);
        for (int k = 0; k < Nz; ++k) w.z(k) += jc[k] * dc;
      }
      for (int i = q - 1; i >= 0; --i) {
        Scalar s = w.d(i);
        for (int k = i + 1; k < q; ++k) s -= R[static_cast<std::ptrdiff_t>(k) * Nz + i] * w.dual_step(k);
        w.dual_step(i) = s / R[static_cast<std::ptrdiff_t>(i) * Nz + i];
      }
      // Partial (dual) step length: the first active multiplier to reach 0.
      Scalar t1 = kInfinity;
      int blocking = -1;
      for (int k = 0; k < q; ++k) {
        if (w.dual_step(k) > Scalar(0)) {
          const Scalar t = w.multipliers(k) / w.dual_step(k);
          if (t < t1) {
            t1 = t;
            blocking = k;
          }
        }
      }
      // Full (primal) step length: to the constraint, if z moves towards it. nᵀz = ‖d[q:]‖² (z is
      // J₂J₂ᵀn); below a relative 10³ε of nᵀH⁻¹n = ‖d‖², n lies in the span of the active normals.
      Scalar nz = Scalar(0), total = Scalar(0);
      for (int k = 0; k < Nz; ++k) {
        const Scalar dk2 = w.d(k) * w.d(k);
        total += dk2;
        if (k >= q) nz += dk2;
      }
      const Scalar t2 = nz > Scalar(1000) * eps * total ? -slack / nz : kInfinity;
      if (t1 == kInfinity && t2 == kInfinity) {
        infeasible = true;
        break;
      }
      ++iterations;
      if (t2 == kInfinity) {
        // Dual step only: the active constraint `blocking` leaves; p is still pending.
        for (int k = 0; k < q; ++k) w.multipliers(k) -= t1 * w.dual_step(k);
        pending += t1;
        drop(blocking);
        continue;
      }
      const Scalar t = t1 < t2 ? t1 : t2;
      w.x += t * w.z;
      for (int k = 0; k < q; ++k) w.multipliers(k) -= t * w.dual_step(k);
      pending += t;
      slack += t * nz;
      if (t2 <= t1) {
        // Add p: rotate d[q:] onto its first entry (and J's columns alike); R gains column q.
        for (int k = Nz - 1; k > q; --k) {
          Scalar c, s, h;
          detail::Givens(w.d(k - 1), w.d(k), c, s, h);
          w.d(k - 1) = h;
          w.d(k) = Scalar(0);
          detail::RotateColumnPair<Scalar, Nz>(J, k - 1, k, c, s);
        }
        Scalar* rq = R + static_cast<std::ptrdiff_t>(q) * Nz;
        for (int k = 0; k < Nz; ++k) rq[k] = k <= q ? w.d(k) : Scalar(0);
        w.multipliers(q) = pending;
        w.active_index[q] = p;
        w.is_active[p] = 1;
        ++w.num_active;
        added = true;
      } else {
        drop(blocking);
      }
      update_rows();
      slack = cons.Dot(p, w.x.data(), w.row_value) - cons.Bound(p);
    }
    if (infeasible) {
      status = SolveStatus::kInfeasible;
      break;
    }
    if (!added) break;  // cap reached inside the step
    update_rows();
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
  Scalar violation = Scalar(0);
  for (int c = 2 * Nz; c < kConstraints; ++c) {
    const Scalar b = cons.Bound(c);
    if (b == -kInfinity) continue;
    const Scalar v = (b - cons.Dot(c, solution, w.row_value)) / norm_of(c);
    violation = v > violation ? v : violation;
  }
  Scalar largest = Scalar(0);
  for (int k = 0; k < w.num_active; ++k) largest = w.multipliers(k) > largest ? w.multipliers(k) : largest;
  info.status = status == SolveStatus::kConverged && violation > settings.tolerance ? SolveStatus::kSolvedInaccurate : status;
  info.iterations = iterations;
  info.active = w.num_active;
  info.violation = static_cast<double>(violation);
  info.multiplier = static_cast<double>(largest);
  return info;
}

}  // namespace holdfast::runtime
