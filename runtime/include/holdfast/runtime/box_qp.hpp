#pragma once
/// @file
/// Onboard solver for the strictly convex box-constrained QP of the condensed MPC:
///
///   minimise ½ UᵀHU + fᵀU   subject to   lb ≤ U ≤ ub      (U ∈ ℝ^Nz, H symmetric positive definite)
///
/// with H and M = H⁻¹ precomputed offline. Three phases (docs/solver.md):
///   1. U = −M f; if it is inside the box, certify it (usually two mat-vecs in total).
///   2. Dual active set (Goldfarb–Idnani) in the metric of M: from −M f (or from the warm start's
///      active set) add the most violated bound, drop bounds whose multiplier reaches zero. The
///      factor R of M_AA and P = M_{:,A} R⁻¹ are updated, never recomputed: O(a·Nz + a²) flops
///      per iteration. (A primal–dual active-set / semismooth Newton iteration was measured first
///      and cycles on these instances: docs/solver.md §3.)
///   3. Fallback with a bounded cost: accelerated projected gradient with adaptive restart, and
///      periodic active-set attempts from the face the gradient iterate has identified.
///
/// Every phase ends with the same certificate. With g = HU + f at a feasible U and v the
/// projected (minimum-norm) gradient, U is the exact minimiser of the problem with f − v, and
///   ‖U − U*‖₂ ≤ min( ‖v‖₂ / μ,  sqrt(vᵀMv / μ) ),   μ ≤ λ_min(H),
/// a bound in input units, rigorous up to the rounding of g. The solver stops when it is at
/// most settings.tolerance and reports it as SolveInfo::optimality.
///
/// Onboard rules: header-only, Eigen + standard library, no heap, no exceptions, no statics,
/// every loop bounded by Nz or a settings cap. The two Nz×Nz matrices are read through maps and
/// never copied; all vectors and the two Nz×Nz update matrices live in the caller's workspace.

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Core>

#include "holdfast/runtime/dense_cholesky.hpp"
#include "holdfast/runtime/status.hpp"

namespace holdfast::runtime {

/// The offline part of the QP: views over caller-owned (typically constexpr) arrays, not copies.
/// Both matrices are symmetric, so row- or column-major storage gives the same map.
template <typename Scalar, int Nz>
struct BoxQpData {
  using MatrixMap = Eigen::Map<const Eigen::Matrix<Scalar, Nz, Nz>>;
  MatrixMap hessian;          ///< H (Nz×Nz), symmetric positive definite
  MatrixMap inverse_hessian;  ///< M = H⁻¹ (Nz×Nz)
  /// μ: a lower bound on λ_min(H), > 0. The error bound is rigorous only if μ ≤ λ_min(H), so the
  /// generator should round the computed eigenvalue down (e.g. by a relative 1e-9).
  Scalar min_eigenvalue;
  Scalar max_eigenvalue;  ///< L: an upper bound on λ_max(H), ≥ μ
  Scalar gradient_step;   ///< 1/L, the fast-gradient step
  Scalar momentum;        ///< (√L − √μ)/(√L + √μ), the constant fast-gradient momentum, in [0, 1)
};

/// Builds BoxQpData from raw arrays of Nz·Nz values and the eigenvalue bounds (computes the step
/// and momentum). The arrays must outlive the returned view.
template <typename Scalar, int Nz>
[[nodiscard]] BoxQpData<Scalar, Nz> MakeBoxQpData(const Scalar* hessian,
                                                  const Scalar* inverse_hessian,
                                                  Scalar min_eigenvalue,
                                                  Scalar max_eigenvalue) noexcept {
  using std::sqrt;
  using MatrixMap = typename BoxQpData<Scalar, Nz>::MatrixMap;
  const Scalar sqrt_l = sqrt(max_eigenvalue);
  const Scalar sqrt_mu = sqrt(min_eigenvalue);
  return BoxQpData<Scalar, Nz>{MatrixMap(hessian), MatrixMap(inverse_hessian), min_eigenvalue,
                               max_eigenvalue, Scalar(1) / max_eigenvalue,
                               (sqrt_l - sqrt_mu) / (sqrt_l + sqrt_mu)};
}

/// Default termination tolerance on the error bound [input units]: 1e-6 in double. In float the
/// rounding of g alone keeps the computable bound at 0.1–0.2 N on the thesis instances although
/// the actual error is ≤ 4e-2 N (docs/solver.md §6), so the float default is 0.3.
template <typename Scalar>
constexpr Scalar DefaultBoxQpTolerance() noexcept {
  return sizeof(Scalar) >= sizeof(double) ? Scalar(1e-6) : Scalar(3e-1);
}

/// Solver settings. With the defaults the worst case is ≤ 786 Nz×Nz mat-vec equivalents
/// (formula and measurement: docs/solver.md §5).
template <typename Scalar>
struct BoxQpSettings {
  /// Stop when the certified bound on ‖U − U*‖₂ is at most this [input units]; > 0.
  Scalar tolerance = DefaultBoxQpTolerance<Scalar>();
  /// Cap on active-set (Newton) iterations over all phases, ≥ 0; 0 disables Phase 2 and the
  /// Newton attempts of Phase 3 (Phase 1 still runs). One iteration adds or drops one bound
  /// (also while starting from a warm start's set): ≤ 2·Nz² multiply-adds for an add, ≤ 9.5·Nz²
  /// for a drop, and there are never more drops than adds. The thesis recovery QPs need ≤ 61.
  int max_newton_iterations = 80;
  /// Cap on fast-gradient iterations (one Nz×Nz mat-vec each), ≥ 0.
  int max_gradient_iterations = 300;
  /// Fast-gradient iterations between two Newton attempts on the identified face, ≥ 1.
  int newton_attempt_period = 100;
  /// Active-set iterations per Newton attempt from a gradient iterate, ≥ 1.
  int newton_attempt_iterations = 30;
  /// Newton corrections U ← U − M v after Phase 1 when the bound misses the tolerance, ≥ 0.
  int max_refinements = 1;
  /// Inputs (f, lb, ub, warm start) with a magnitude above this are rejected as kInvalidInput;
  /// > 0. Bounds must therefore be finite: use a large finite value for "unbounded".
  Scalar input_limit = Scalar(1e10);
};

/// Caller-owned scratch memory, (3·Nz² + 21·Nz)·sizeof(Scalar) + 5·Nz bytes: 96 KB for Nz = 60 in
/// double, 48 KB in float (static memory on a microcontroller). One per concurrent solver;
/// nothing in it needs initialising and nothing persists between solves.
template <typename Scalar, int Nz>
struct BoxQpWorkspace {
  static_assert(Nz >= 1, "BoxQpWorkspace: Nz must be positive");
  using Vector = Eigen::Matrix<Scalar, Nz, 1>;

  Vector unconstrained;      // −M f
  Vector linear;             // f = −H·U_unc, formed for Phase 3 when the QP is given by U_unc
  Vector face_solution;      // equality-QP solution on the current face
  Vector face_gradient;      // its gradient (multipliers on the active set)
  Vector residual;           // projected gradient v
  Vector scratch;            // M v, or H_{:,A} b_A + f
  Vector best;               // feasible point with the smallest certified bound
  Vector iterate;            // fast gradient: x_k
  Vector previous;           // x_{k−1}
  Vector extrapolated;       // y_k
  Vector hess_iterate;       // H x_k
  Vector hess_previous;      // H x_{k−1}
  Vector hess_extrapolated;  // H y_k
  Vector gradient;           // H y_k + f, then H x_k + f
  Vector multipliers;        // w_A = g_A, in active-set order
  Vector active_sign;        // per active position: +1 at lb, −1 at ub, 0 for a fixed variable
  Vector row;                // R⁻ᵀ M_{A,j}
  Vector direction;          // M_AA⁻¹ M_{A,j}
  Vector step;               // M_{:,j} − M_{:,A} M_AA⁻¹ M_{A,j}
  Vector violation_floor;    // bound violations treated as rounding (16 ε (1 + |bound|))
  Vector schur_diagonal;     // M_jj − ‖P_{j,:}‖²: the Schur complement of every candidate j
  Eigen::Matrix<Scalar, Nz, Nz> factor;       // R with RᵀR = M_AA (leading num_active block)
  Eigen::Matrix<Scalar, Nz, Nz> basis;        // P = M_{:,A} R⁻¹ (first num_active columns)
  Eigen::Matrix<Scalar, Nz, Nz> inverse_factor;  // T = R⁻¹ (upper triangular, leading block)
  std::array<int, Nz> active_index;           // A, in factor order
  std::array<std::int8_t, Nz> state;          // −1 at lb, +1 at ub, 0 free
  int num_active = 0;
  bool residual_product_valid = false;  // scratch holds M·residual
  Scalar best_bound = Scalar(0);
};

namespace detail {

template <typename Scalar, int Nz>
using VectorRef = Eigen::Ref<const Eigen::Matrix<Scalar, Nz, 1>>;

template <typename Scalar, int Nz>
bool WithinLimit(const VectorRef<Scalar, Nz>& x, Scalar limit) noexcept {
  bool ok = true;
  for (int i = 0; i < Nz; ++i) ok &= std::abs(x(i)) <= limit;  // false for NaN and ±Inf
  return ok;
}

/// |f|, |lb|, |ub| ≤ limit (so finite) and lb ≤ ub, in one branch-free pass.
template <typename Scalar, int Nz>
bool ProblemVectorsValid(const VectorRef<Scalar, Nz>& f, const VectorRef<Scalar, Nz>& lb,
                         const VectorRef<Scalar, Nz>& ub, Scalar limit) noexcept {
  bool ok = true;
  for (int i = 0; i < Nz; ++i) {
    ok &= (std::abs(f(i)) <= limit) & (std::abs(lb(i)) <= limit) & (std::abs(ub(i)) <= limit) &
          (lb(i) <= ub(i));
  }
  return ok;
}

/// Projected gradient v (see the file comment) into `v`; returns ‖v‖₂.
template <typename Scalar, int Nz>
Scalar ProjectedGradient(const Eigen::Matrix<Scalar, Nz, 1>& u, const Eigen::Matrix<Scalar, Nz, 1>& g,
                         const VectorRef<Scalar, Nz>& lb, const VectorRef<Scalar, Nz>& ub,
                         Eigen::Matrix<Scalar, Nz, 1>& v) noexcept {
  // Branch-free (vectorised) form of: fixed → 0; at lb → min(g, 0); at ub → max(g, 0); else g.
  const auto at_lower = u.array() <= lb.array();
  const auto at_upper = u.array() >= ub.array();
  const auto zero = Eigen::Array<Scalar, Nz, 1>::Zero();
  v.array() = at_lower.select(at_upper.select(zero, g.array().min(Scalar(0))),
                              at_upper.select(g.array().max(Scalar(0)), g.array()));
  return v.norm();
}

/// Error bound at the feasible `u` whose gradient `g` is already computed. Computes the tighter
/// sqrt(vᵀMv/μ) (one mat-vec, leaving M v in workspace.scratch) only if ‖v‖/μ misses the tolerance.
template <typename Scalar, int Nz>
Scalar BoundFromGradient(const BoxQpData<Scalar, Nz>& data, const Eigen::Matrix<Scalar, Nz, 1>& u,
                         const Eigen::Matrix<Scalar, Nz, 1>& g, const VectorRef<Scalar, Nz>& lb,
                         const VectorRef<Scalar, Nz>& ub, Scalar tolerance,
                         BoxQpWorkspace<Scalar, Nz>& w) noexcept {
  using std::sqrt;
  const Scalar cheap = ProjectedGradient<Scalar, Nz>(u, g, lb, ub, w.residual) / data.min_eigenvalue;
  w.residual_product_valid = false;
  if (cheap <= tolerance) return cheap;
  w.scratch.noalias() = data.inverse_hessian * w.residual;
  w.residual_product_valid = true;
  const Scalar energy = w.residual.dot(w.scratch);
  const Scalar tight = sqrt((energy > Scalar(0) ? energy : Scalar(0)) / data.min_eigenvalue);
  return tight < cheap ? tight : cheap;
}

/// The QP's linear term: f itself (SolveBoxQp), or, when `value` is nullptr, the f defined by the
/// unconstrained minimiser in workspace.unconstrained, f = −H·U_unc exactly
/// (SolveBoxQpFromMinimiser); then the gradient is H(U − U_unc) and f is never formed.
template <typename Scalar, int Nz>
struct LinearTerm {
  const VectorRef<Scalar, Nz>* value = nullptr;
};

/// g = HU + f into `g` (one mat-vec). Uses workspace.scratch when f is given by U_unc.
template <typename Scalar, int Nz>
void Gradient(const BoxQpData<Scalar, Nz>& data, const LinearTerm<Scalar, Nz>& f,
              const Eigen::Matrix<Scalar, Nz, 1>& u, Eigen::Matrix<Scalar, Nz, 1>& g,
              BoxQpWorkspace<Scalar, Nz>& w) noexcept {
  if (f.value != nullptr) {
    g.noalias() = data.hessian * u;
    g += *f.value;
  } else {
    w.scratch = u - w.unconstrained;
    g.noalias() = data.hessian * w.scratch;
  }
}

/// Computes g = HU + f into `g` (one mat-vec) and returns the error bound at `u`.
template <typename Scalar, int Nz>
Scalar Certify(const BoxQpData<Scalar, Nz>& data, const LinearTerm<Scalar, Nz>& f,
               const Eigen::Matrix<Scalar, Nz, 1>& u, const VectorRef<Scalar, Nz>& lb,
               const VectorRef<Scalar, Nz>& ub, Scalar tolerance, Eigen::Matrix<Scalar, Nz, 1>& g,
               BoxQpWorkspace<Scalar, Nz>& w) noexcept {
  Gradient<Scalar, Nz>(data, f, u, g, w);
  return BoundFromGradient<Scalar, Nz>(data, u, g, lb, ub, tolerance, w);
}

/// Keeps `u` as the best point if its bound is smaller (NaN never wins).
template <typename Scalar, int Nz>
void ConsiderBest(const Eigen::Matrix<Scalar, Nz, 1>& u, Scalar bound,
                  BoxQpWorkspace<Scalar, Nz>& w) noexcept {
  if (bound < w.best_bound) {
    w.best = u;
    w.best_bound = bound;
  }
}

/// Active set of a point: −1 at or below lb, +1 at or above ub, else 0 (fixed variables: −1).
template <typename Scalar, int Nz>
void StateFromPoint(const Eigen::Matrix<Scalar, Nz, 1>& u, const VectorRef<Scalar, Nz>& lb,
                    const VectorRef<Scalar, Nz>& ub, std::array<std::int8_t, Nz>& state) noexcept {
  for (int i = 0; i < Nz; ++i) {
    state[static_cast<std::size_t>(i)] = u(i) <= lb(i) ? std::int8_t{-1}
                                         : u(i) >= ub(i) ? std::int8_t{1}
                                                         : std::int8_t{0};
  }
}

enum class ActiveSetResult : std::uint8_t { kCertified, kNotCertified };

/// Removes active entry k (factor column, index, multiplier) and frees its variable. The Givens
/// rotations that restore R are applied to the columns of P and T as well; T then loses row k.
template <typename Scalar, int Nz>
void DropActive(int k, BoxQpWorkspace<Scalar, Nz>& w) noexcept {
  const int a = w.num_active;
  CholeskyDeleteInPlace(w.factor, a, k, [&](int p, Scalar c, Scalar s) {
    RotateColumns(w.basis, Nz, p, c, s);
    // Columns p, p+1 of T are zero below row p+1 at this point (T upper triangular, earlier
    // rotations only mixed neighbouring columns): rotating the zeros would change nothing.
    RotateColumns(w.inverse_factor, p + 2, p, c, s);
  });
  // The rotations keep the row norms of P; the dropped direction is now its last column.
  w.schur_diagonal += w.basis.col(a - 1).cwiseAbs2();
  // T_new = (T Gᵀ) without row k and without its last column (the rotated row k is zero in exact
  // arithmetic); the strictly lower triangle is reset to exact zeros.
  for (int col = 0; col + 1 < a; ++col) {
    for (int row = k; row + 1 < a; ++row) w.inverse_factor(row, col) = w.inverse_factor(row + 1, col);
    for (int row = col + 1; row + 1 < a; ++row) w.inverse_factor(row, col) = Scalar(0);
  }
  w.state[static_cast<std::size_t>(w.active_index[static_cast<std::size_t>(k)])] = 0;
  for (int p = k; p + 1 < a; ++p) {
    w.active_index[static_cast<std::size_t>(p)] = w.active_index[static_cast<std::size_t>(p + 1)];
    w.multipliers(p) = w.multipliers(p + 1);
    w.active_sign(p) = w.active_sign(p + 1);
  }
  --w.num_active;
}

/// For a candidate bound j: r = R⁻ᵀ M_{A,j} = P_{j,:}ᵀ into workspace.row (free, since
/// P = M_{:,A} R⁻¹), z = M_AA⁻¹ M_{A,j} = T r into workspace.direction, and the step
/// s = M_{:,j} − P r = M_{:,j} − M_{:,A} z into workspace.step: two gemvs, ≈ a²/2 + a·Nz flops, no
/// triangular solve. Returns the Schur complement M_jj − ‖r‖² (= s_j).
template <typename Scalar, int Nz>
Scalar PrepareColumn(const BoxQpData<Scalar, Nz>& data, int j, BoxQpWorkspace<Scalar, Nz>& w) noexcept {
  const int a = w.num_active;
  const Scalar* const basis = w.basis.data();
  const Scalar* const inverse_factor = w.inverse_factor.data();
  Scalar* const row = w.row.data();
  Scalar* const direction = w.direction.data();
  Scalar* const step = w.step.data();
  Scalar row_norm = Scalar(0);
  for (int k = 0; k < a; ++k) {
    row[k] = basis[static_cast<std::ptrdiff_t>(k) * Nz + j];
    row_norm += row[k] * row[k];
  }
  // z = T r over the leading a×a block (its strict lower triangle holds exact zeros), as axpys
  // of equal length a, four columns per pass; every sum runs k = 0, 1, 2, … whatever the SIMD
  // width, so scalar and vector builds agree bit for bit.
  for (int i = 0; i < a; ++i) direction[i] = Scalar(0);
  {
    int k = 0;
    for (; k + 4 <= a; k += 4) {
      const Scalar* const t0 = inverse_factor + static_cast<std::ptrdiff_t>(k) * Nz;
      const Scalar* const t1 = t0 + Nz;
      const Scalar* const t2 = t1 + Nz;
      const Scalar* const t3 = t2 + Nz;
      const Scalar r0 = row[k], r1 = row[k + 1], r2 = row[k + 2], r3 = row[k + 3];
      // Rows ≥ k + 4 of these columns are exact zeros (T is upper triangular): skipping them
      // changes no bit of the result and halves the work.
      for (int i = 0; i < k + 4; ++i) direction[i] = direction[i] + r0 * t0[i] + r1 * t1[i] + r2 * t2[i] + r3 * t3[i];
    }
    for (; k < a; ++k) {
      const Scalar* const tk = inverse_factor + static_cast<std::ptrdiff_t>(k) * Nz;
      const Scalar rk = row[k];
      for (int i = 0; i <= k; ++i) direction[i] += rk * tk[i];
    }
  }
  // s = M_{:,j} − P r: fixed-length (Nz) axpys, four columns per pass over s; the sums are still
  // taken left to right, k = 0, 1, 2, …
  const Scalar* const m_j = data.inverse_hessian.data() + static_cast<std::ptrdiff_t>(j) * Nz;
  for (int i = 0; i < Nz; ++i) step[i] = m_j[i];
  int k = 0;
  for (; k + 4 <= a; k += 4) {
    const Scalar* const p0 = basis + static_cast<std::ptrdiff_t>(k) * Nz;
    const Scalar* const p1 = p0 + Nz;
    const Scalar* const p2 = p1 + Nz;
    const Scalar* const p3 = p2 + Nz;
    const Scalar r0 = row[k], r1 = row[k + 1], r2 = row[k + 2], r3 = row[k + 3];
    for (int i = 0; i < Nz; ++i) step[i] = step[i] - r0 * p0[i] - r1 * p1[i] - r2 * p2[i] - r3 * p3[i];
  }
  for (; k < a; ++k) {
    const Scalar* const pk = basis + static_cast<std::ptrdiff_t>(k) * Nz;
    const Scalar rk = row[k];
    for (int i = 0; i < Nz; ++i) step[i] -= rk * pk[i];
  }
  return data.inverse_hessian(j, j) - row_norm;
}

/// Adds bound j (after PrepareColumn) to R, T = R⁻¹ and P = M_{:,A} R⁻¹:
/// R' = [R r; 0 d], T' = [T −z/d; 0 1/d], P' = [P s/d], d = sqrt(Schur complement), given
/// inverse_d = 1/d. `sign` is +1 for a lower bound, −1 for an upper one, 0 for a fixed variable
/// (its multiplier has no sign).
template <typename Scalar, int Nz>
void AppendActive(int j, Scalar schur, Scalar inverse_d, Scalar sign, BoxQpWorkspace<Scalar, Nz>& w) noexcept {
  const int a = w.num_active;
  w.active_sign(a) = sign;
  CholeskyAppendInPlace(w.factor, a, w.row, schur);
  w.inverse_factor.col(a).head(a) = w.direction.head(a) * -inverse_d;
  w.inverse_factor.row(a).head(a).setZero();
  w.inverse_factor(a, a) = inverse_d;
  Scalar* const column = w.basis.data() + static_cast<std::ptrdiff_t>(a) * Nz;
  for (int i = 0; i < Nz; ++i) {
    const Scalar value = w.step(i) * inverse_d;
    column[i] = value;
    w.schur_diagonal(i) -= value * value;
  }
  w.violation_floor(j) = std::numeric_limits<Scalar>::infinity();  // active: never a candidate
  w.active_index[static_cast<std::size_t>(a)] = j;
  ++w.num_active;
}

/// Dual active set (Goldfarb–Idnani) in the metric of M = H⁻¹, for box constraints.
/// Invariants: U = U_unc + M_{:,A} w_A with U_A = b_A, RᵀR = M_AA, and every multiplier has the
/// right sign (w_i ≥ 0 at lb, ≤ 0 at ub): U is the optimum of the QP restricted to the bounds in
/// A. Each iteration adds the most violated bound, or drops the first bound whose multiplier
/// reaches zero on the way; the dual objective increases, so a set never repeats (in exact
/// arithmetic). Starts from workspace.state (empty = from U_unc, else a warm start whose
/// dual-infeasible bounds are dropped first). Cost per iteration: two gemvs (T r and P r),
/// ≈ a²/2 + a·Nz multiply-adds (T is triangular), plus O(a·Nz) for a drop; never a refactorisation.
template <typename Scalar, int Nz>
ActiveSetResult RunDualActiveSet(const BoxQpData<Scalar, Nz>& data, const LinearTerm<Scalar, Nz>& f,
                                 const VectorRef<Scalar, Nz>& lb, const VectorRef<Scalar, Nz>& ub,
                                 const BoxQpSettings<Scalar>& settings, int max_iterations,
                                 BoxQpWorkspace<Scalar, Nz>& w, SolveInfo& info) noexcept {
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  const Scalar pivot_floor = Scalar(64) * eps;
  const auto side = [&](int i) -> std::int8_t { return w.state[static_cast<std::size_t>(i)]; };
  const auto bound_of = [&](int i) -> Scalar { return side(i) < 0 ? lb(i) : ub(i); };
  // The sign an active bound's multiplier must have: +1 at lb, −1 at ub, 0 for a fixed variable
  // (no sign); stored per active position (workspace.active_sign) when the bound is appended.
  const auto sign_at = [&](int i, std::int8_t at) -> Scalar {
    return !(lb(i) < ub(i)) ? Scalar(0) : at < 0 ? Scalar(1) : Scalar(-1);
  };
  int iterations = 0;
  const auto budget_left = [&]() {
    return iterations < max_iterations && info.newton_iterations < settings.max_newton_iterations;
  };
  if (!budget_left()) return ActiveSetResult::kNotCertified;

  // Factor M_AA for the starting set by successive appends. Each append (and each start-up drop
  // below) costs what an iteration costs and is counted as one, so the cap bounds the work.
  w.num_active = 0;
  w.schur_diagonal = data.inverse_hessian.diagonal();
  w.violation_floor = Scalar(16) * eps * (Scalar(1) + lb.array().abs().max(ub.array().abs())).matrix();
  const auto drop = [&](int p) {  // DropActive, and the freed variable becomes a candidate again
    const int i = w.active_index[static_cast<std::size_t>(p)];
    DropActive<Scalar, Nz>(p, w);
    w.violation_floor(i) = Scalar(16) * eps * (Scalar(1) + (std::abs(lb(i)) > std::abs(ub(i)) ? std::abs(lb(i)) : std::abs(ub(i))));
  };
  for (int i = 0; i < Nz; ++i) {
    if (side(i) == 0) continue;
    if (!budget_left()) {
      w.state[static_cast<std::size_t>(i)] = 0;
      continue;
    }
    ++iterations;
    ++info.newton_iterations;
    const Scalar schur = PrepareColumn<Scalar, Nz>(data, i, w);
    if (schur > pivot_floor * data.inverse_hessian(i, i)) {
      AppendActive<Scalar, Nz>(i, schur, Scalar(1) / std::sqrt(schur), sign_at(i, side(i)), w);
    } else {
      w.state[static_cast<std::size_t>(i)] = 0;
    }
  }
  if (w.num_active > 0) {
    // w_A = M_AA⁻¹ (b_A − U_unc,A); drop the most dual-infeasible bound until all signs are right.
    for (int guard = 0; guard < Nz && w.num_active > 0; ++guard) {
      for (int p = 0; p < w.num_active; ++p) {
        const int i = w.active_index[static_cast<std::size_t>(p)];
        w.multipliers(p) = bound_of(i) - w.unconstrained(i);
      }
      const int a = w.num_active;  // w_A = T Tᵀ (b_A − U_unc,A)
      w.row.head(a).noalias() = w.inverse_factor.topLeftCorner(a, a).transpose().lazyProduct(w.multipliers.head(a));  // lazyProduct: no heap fallback
      w.multipliers.head(a).noalias() = w.inverse_factor.topLeftCorner(a, a) * w.row.head(a);
      int worst = -1;
      Scalar worst_value = Scalar(0);
      for (int p = 0; p < w.num_active; ++p) {
        if (w.active_sign(p) == Scalar(0)) continue;  // fixed variable: its multiplier has no sign
        const Scalar lambda = w.active_sign(p) * w.multipliers(p);
        if (lambda < worst_value) {
          worst_value = lambda;
          worst = p;
        }
      }
      if (worst < 0 || !budget_left()) break;
      ++iterations;
      ++info.newton_iterations;
      drop(worst);
    }
  }
  w.face_solution = w.unconstrained;
  for (int p = 0; p < w.num_active; ++p) {
    w.face_solution += w.multipliers(p) * data.inverse_hessian.col(w.active_index[static_cast<std::size_t>(p)]);
  }
  for (int p = 0; p < w.num_active; ++p) {
    const int i = w.active_index[static_cast<std::size_t>(p)];
    w.face_solution(i) = bound_of(i);
  }

  int pending = -1;           // bound being added, possibly over several partial steps
  Scalar pending_weight = 0;  // its multiplier so far
  std::int8_t pending_side = 0;
  while (budget_left()) {
    if (pending < 0) {
      // The free bound whose full step raises the dual objective most, violation² / Schur
      // complement (a steepest-edge choice: far fewer drops than "most violated"). Violations
      // below the rounding floor count as satisfied; active bounds have an infinite floor, so
      // the scan is one branch-free (vectorised) pass, then a max and a search for its first
      // occurrence (a max is exact in any order: the choice does not depend on the SIMD width).
      const Scalar tiny = std::numeric_limits<Scalar>::min();
      const Scalar* const x = w.face_solution.data();
      Scalar* const score = w.scratch.data();
      for (int i = 0; i < Nz; ++i) {
        const Scalar below = lb(i) - x[i];
        const Scalar above = x[i] - ub(i);
        const Scalar violation = below > above ? below : above;
        const Scalar schur_i = w.schur_diagonal(i) > tiny ? w.schur_diagonal(i) : tiny;
        const Scalar gain = violation * violation / schur_i;
        score[i] = violation > w.violation_floor(i) ? gain : Scalar(0);
      }
      w.residual_product_valid = false;  // scratch no longer holds M v
      const Scalar best_score = w.scratch.maxCoeff();
      if (best_score > Scalar(0)) {
        int first = Nz;  // the smallest index of the maximum: a branch-free min-reduction
        for (int i = 0; i < Nz; ++i) {
          const int candidate = score[i] == best_score ? i : Nz;
          first = candidate < first ? candidate : first;
        }
        pending = first < Nz ? first : -1;
      }
      if (pending >= 0) {
        pending_side = lb(pending) - w.face_solution(pending) > w.face_solution(pending) - ub(pending)
                           ? std::int8_t{-1}
                           : std::int8_t{1};
      }
      if (pending < 0) break;  // primal feasible: optimal
      pending_weight = Scalar(0);
    }
    const int j = pending;
    const Scalar target = pending_side < 0 ? lb(j) : ub(j);
    const Scalar schur = PrepareColumn<Scalar, Nz>(data, j, w);
    if (!(schur > pivot_floor * data.inverse_hessian(j, j))) break;  // numerically dependent
    const Scalar inverse_d = Scalar(1) / std::sqrt(schur);            // early: off the critical path
    // A unit change of w_j moves U by s (workspace.step) and U_j by the Schur complement.
    const Scalar sigma = pending_side < 0 ? Scalar(1) : Scalar(-1);
    const Scalar full = (target - w.face_solution(j)) * sigma / schur;  // ≥ 0
    Scalar tau = full > Scalar(0) ? full : Scalar(0);
    int blocking = -1;
    // Usually no multiplier reaches 0 before the full step: test that first, in one branch-free
    // (vectorised) pass, and search for the blocking one only if there is one.
    int blocked = 0;
    {
      const Scalar* const sign = w.active_sign.data();
      const Scalar* const multiplier = w.multipliers.data();
      const Scalar* const direction = w.direction.data();
      for (int p = 0; p < w.num_active; ++p) {
        const Scalar lambda = sign[p] * multiplier[p];
        const Scalar rate = -sign[p] * direction[p] * sigma;  // dλ_p/dτ
        const Scalar lambda_plus = lambda > Scalar(0) ? lambda : Scalar(0);
        blocked |= static_cast<int>((rate < Scalar(0)) & (lambda_plus < tau * -rate));
      }
    }
    for (int p = 0; blocked != 0 && p < w.num_active; ++p) {
      const Scalar sign = w.active_sign(p);
      if (sign == Scalar(0)) continue;  // fixed variable
      const Scalar lambda = sign * w.multipliers(p);
      const Scalar rate = -sign * w.direction(p) * sigma;  // dλ_i/dτ
      // λ_i reaches 0 at λ_i / −rate; compare without dividing (divide only on a new minimum).
      const Scalar lambda_plus = lambda > Scalar(0) ? lambda : Scalar(0);
      if (rate < Scalar(0) && lambda_plus < tau * -rate) {
        tau = lambda_plus / -rate;
        blocking = p;
      }
    }
    ++iterations;
    ++info.newton_iterations;
    const Scalar delta = sigma * tau;
    w.face_solution += delta * w.step;
    w.multipliers.head(w.num_active) -= delta * w.direction.head(w.num_active);
    pending_weight += delta;
    if (blocking < 0) {
      w.multipliers(w.num_active) = pending_weight;
      AppendActive<Scalar, Nz>(j, schur, inverse_d, sign_at(j, pending_side), w);
      w.state[static_cast<std::size_t>(j)] = pending_side;
      w.face_solution(j) = target;
      pending = -1;
    } else {
      const int i = w.active_index[static_cast<std::size_t>(blocking)];
      w.face_solution(i) = bound_of(i);
      drop(blocking);
    }
  }
  // The steps move U_A by rounding errors only: put the active variables back on their bounds.
  for (int p = 0; p < w.num_active; ++p) {
    const int i = w.active_index[static_cast<std::size_t>(p)];
    w.face_solution(i) = bound_of(i);
  }
  // Certify the projection (free variables can sit a rounding error outside the box; after a cap
  // the projection is the best guess this phase has).
  w.face_solution = w.face_solution.cwiseMax(lb).cwiseMin(ub);
  if (!w.face_solution.allFinite()) return ActiveSetResult::kNotCertified;
  const Scalar bound =
      Certify<Scalar, Nz>(data, f, w.face_solution, lb, ub, settings.tolerance, w.face_gradient, w);
  ConsiderBest<Scalar, Nz>(w.face_solution, bound, w);
  return bound <= settings.tolerance ? ActiveSetResult::kCertified : ActiveSetResult::kNotCertified;
}

/// Phase 2a: the QP on the warm start's face (U_A = b_A, A from workspace.state), solved once
/// through the smaller of two factorisations: H_FF U_F = −(f + H_{:,A} b_A)_F when |F| ≤ |A|,
/// else U = U_unc + M_{:,A} M_AA⁻¹ (b_A − U_unc,A); attempted only when that block is at most
/// (Nz/3)×(Nz/3): ≤ (Nz/3)³/3 + 2·Nz² multiply-adds plus the certificate. If the point satisfies the KKT
/// conditions (free variables inside the box, multipliers of the right sign) and certifies, the
/// solve is done (returns true); otherwise the caller runs the dual active set from scratch.
/// Uses workspace.factor, row and active_index as scratch.
template <typename Scalar, int Nz>
bool TryWarmFace(const BoxQpData<Scalar, Nz>& data, const LinearTerm<Scalar, Nz>& f,
                 const VectorRef<Scalar, Nz>& lb, const VectorRef<Scalar, Nz>& ub, Scalar tol,
                 BoxQpWorkspace<Scalar, Nz>& w, SolveInfo& info) noexcept {
  const auto side = [&](int i) -> std::int8_t { return w.state[static_cast<std::size_t>(i)]; };
  const auto bound_of = [&](int i) -> Scalar { return side(i) < 0 ? lb(i) : ub(i); };
  int num_active = 0;
  for (int i = 0; i < Nz; ++i) num_active += side(i) != 0 ? 1 : 0;
  const int num_free = Nz - num_active;
  const bool primal = num_free <= num_active;
  const int size = primal ? num_free : num_active;
  // Only worth it while the block is small: a wrong guess then costs ≈ 3 mat-vecs. Mid-size
  // faces (a ≈ Nz/2) would cost as much as the dual active set itself.
  if (size > Nz / 3) return false;
  ++info.newton_iterations;
  int p = 0;
  if (primal) {
    if (f.value != nullptr) {
      w.scratch = *f.value;  // f + H_{:,A} b_A
      for (int i = 0; i < Nz; ++i) {
        if (side(i) != 0) w.scratch += bound_of(i) * data.hessian.col(i);
      }
    } else {  // = H (x − U_unc) with x_A = b_A, x_F = 0: one mat-vec
      for (int i = 0; i < Nz; ++i) w.face_gradient(i) = (side(i) != 0 ? bound_of(i) : Scalar(0)) - w.unconstrained(i);
      w.scratch.noalias() = data.hessian * w.face_gradient;
    }
    for (int i = 0; i < Nz; ++i) {
      if (side(i) == 0) w.active_index[static_cast<std::size_t>(p++)] = i;
    }
  } else {
    for (int i = 0; i < Nz; ++i) {
      if (side(i) != 0) w.active_index[static_cast<std::size_t>(p++)] = i;
    }
  }
  const Scalar* matrix = primal ? data.hessian.data() : data.inverse_hessian.data();
  for (int col = 0; col < size; ++col) {
    const int j = w.active_index[static_cast<std::size_t>(col)];
    w.row(col) = primal ? -w.scratch(j) : bound_of(j) - w.unconstrained(j);
    for (int r = col; r < size; ++r) {  // lower triangle, column col
      w.factor(r, col) = matrix[static_cast<std::ptrdiff_t>(j) * Nz + w.active_index[static_cast<std::size_t>(r)]];
    }
  }
  if (!CholeskyLowerInPlace(w.factor, size)) return false;
  CholeskyLowerSolveInPlace(w.factor, size, w.row);
  if (!w.row.head(size).allFinite()) return false;
  if (primal) {
    w.face_gradient = w.scratch;  // g = f + H_{:,A} b_A + H_{:,F} U_F, a complete computed gradient
    for (int i = 0; i < Nz; ++i) {
      if (side(i) != 0) w.face_solution(i) = bound_of(i);
    }
    for (int col = 0; col < size; ++col) {
      const int j = w.active_index[static_cast<std::size_t>(col)];
      w.face_solution(j) = w.row(col);
      w.face_gradient += w.row(col) * data.hessian.col(j);
    }
  } else {
    w.face_solution = w.unconstrained;
    for (int col = 0; col < size; ++col) {
      w.face_solution += w.row(col) * data.inverse_hessian.col(w.active_index[static_cast<std::size_t>(col)]);
    }
    w.face_gradient.setZero();  // g_F = 0 and g_A = M_AA⁻¹ (b_A − U_unc,A), for the sign test only
    for (int col = 0; col < size; ++col) {
      const int j = w.active_index[static_cast<std::size_t>(col)];
      w.face_solution(j) = bound_of(j);
      w.face_gradient(j) = w.row(col);
    }
  }
  bool kkt = true;
  for (int i = 0; i < Nz; ++i) {
    const Scalar g = w.face_gradient(i);
    const Scalar u = w.face_solution(i);
    const std::int8_t s = side(i);
    kkt &= s == 0 ? (u >= lb(i)) & (u <= ub(i)) : !(lb(i) < ub(i)) || (s < 0 ? g >= Scalar(0) : g <= Scalar(0));
  }
  if (!kkt) return false;
  const Scalar bound = primal ? BoundFromGradient<Scalar, Nz>(data, w.face_solution, w.face_gradient, lb, ub, tol, w)
                              : Certify<Scalar, Nz>(data, f, w.face_solution, lb, ub, tol, w.face_gradient, w);
  ConsiderBest<Scalar, Nz>(w.face_solution, bound, w);
  return bound <= tol;
}

template <typename Scalar, int Nz>
void SafeOutput(const VectorRef<Scalar, Nz>& lb, const VectorRef<Scalar, Nz>& ub, Scalar limit,
                Eigen::Matrix<Scalar, Nz, 1>& solution) noexcept {
  for (int i = 0; i < Nz; ++i) {
    const Scalar lo = lb(i);
    const Scalar hi = ub(i);
    const bool usable = std::abs(lo) <= limit && std::abs(hi) <= limit && lo <= hi;
    solution(i) = !usable ? Scalar(0) : lo > Scalar(0) ? lo : hi < Scalar(0) ? hi : Scalar(0);
  }
}

/// Phase 3: fast gradient from workspace.best with periodic Newton attempts.
template <typename Scalar, int Nz>
ActiveSetResult RunFastGradient(const BoxQpData<Scalar, Nz>& data, const VectorRef<Scalar, Nz>& f,
                                const VectorRef<Scalar, Nz>& lb, const VectorRef<Scalar, Nz>& ub,
                                const BoxQpSettings<Scalar>& settings, BoxQpWorkspace<Scalar, Nz>& w,
                                SolveInfo& info) noexcept {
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
    const Scalar bound = ProjectedGradient<Scalar, Nz>(w.iterate, w.gradient, lb, ub, w.residual) /
                         data.min_eigenvalue;
    ConsiderBest<Scalar, Nz>(w.iterate, bound, w);
    if (bound <= tol) return ActiveSetResult::kCertified;
    if (restart) {
      w.extrapolated = w.iterate;
      w.hess_extrapolated = w.hess_iterate;
    } else {
      w.extrapolated = w.iterate + momentum * (w.iterate - w.previous);
      w.hess_extrapolated = w.hess_iterate + momentum * (w.hess_iterate - w.hess_previous);
    }
    if ((k + 1) % period == 0 && info.newton_iterations < settings.max_newton_iterations) {
      // Moré–Toraldo: the gradient iterate identifies a face; Newton finishes on it.
      StateFromPoint<Scalar, Nz>(w.iterate, lb, ub, w.state);
      if (RunDualActiveSet<Scalar, Nz>(data, LinearTerm<Scalar, Nz>{&f}, lb, ub, settings,
                                       settings.newton_attempt_iterations, w, info) == ActiveSetResult::kCertified) {
        return ActiveSetResult::kCertified;
      }
      // If the attempt produced a better point than the gradient iterate, restart from it.
      if (w.best_bound < bound) {
        w.iterate = w.best;
        w.hess_iterate.noalias() = data.hessian * w.iterate;
        w.extrapolated = w.iterate;
        w.hess_extrapolated = w.hess_iterate;
      }
    }
  }
  return ActiveSetResult::kNotCertified;
}

/// SolveBoxQp and SolveBoxQpFromMinimiser: `linear` is f, or nullptr when the QP is given by its
/// unconstrained minimiser (then `unconstrained_minimiser` is that minimiser, not a seed).
template <typename Scalar, int Nz>
SolveInfo Solve(const BoxQpData<Scalar, Nz>& data, const VectorRef<Scalar, Nz>* linear,
                const Eigen::Matrix<Scalar, Nz, 1>* unconstrained_minimiser, const VectorRef<Scalar, Nz>& lower,
                const VectorRef<Scalar, Nz>& upper, const Eigen::Matrix<Scalar, Nz, 1>* warm_start,
                const BoxQpSettings<Scalar>& settings, BoxQpWorkspace<Scalar, Nz>& workspace,
                Eigen::Matrix<Scalar, Nz, 1>& solution) noexcept {
  const LinearTerm<Scalar, Nz> f{linear};
  SolveInfo info;
  info.optimality = std::numeric_limits<double>::infinity();
  BoxQpWorkspace<Scalar, Nz>& w = workspace;
  const Scalar limit = settings.input_limit;
  const Scalar tol = settings.tolerance;

  const bool valid =
      limit > Scalar(0) && tol > Scalar(0) && data.min_eigenvalue > Scalar(0) &&
      data.max_eigenvalue >= data.min_eigenvalue && data.gradient_step > Scalar(0) &&
      data.momentum >= Scalar(0) && data.momentum < Scalar(1) &&
      ProblemVectorsValid<Scalar, Nz>(
          linear != nullptr ? *linear : VectorRef<Scalar, Nz>(*unconstrained_minimiser), lower, upper, limit) &&
      (warm_start == nullptr || WithinLimit<Scalar, Nz>(*warm_start, limit));
  if (!valid) {
    SafeOutput<Scalar, Nz>(lower, upper, limit, solution);
    return info;
  }
  // The warm start is read before `solution` is written (they may alias).
  if (warm_start != nullptr) StateFromPoint<Scalar, Nz>(*warm_start, lower, upper, w.state);

  // Phase 1: the unconstrained minimiser, −M f, or the caller's value of it. Test finiteness and
  // box membership in one pass (NaN fails both comparisons).
  bool inside = true;
  bool finite = true;
  if (unconstrained_minimiser != nullptr) {
    for (int i = 0; i < Nz; ++i) {
      const Scalar ui = (*unconstrained_minimiser)(i);
      w.unconstrained(i) = ui;
      finite &= std::abs(ui) <= std::numeric_limits<Scalar>::max();
      inside &= (ui >= lower(i)) & (ui <= upper(i));
    }
  }
  if (linear != nullptr && (unconstrained_minimiser == nullptr || !finite)) {  // recompute
    w.unconstrained.noalias() = data.inverse_hessian * *linear;
    inside = true;
    finite = true;
    for (int i = 0; i < Nz; ++i) {
      const Scalar ui = -w.unconstrained(i);
      w.unconstrained(i) = ui;
      finite &= std::abs(ui) <= std::numeric_limits<Scalar>::max();
      inside &= (ui >= lower(i)) & (ui <= upper(i));
    }
  }
  if (!finite) {  // only possible with corrupt data (H, M)
    SafeOutput<Scalar, Nz>(lower, upper, limit, solution);
    return info;
  }
  w.best_bound = std::numeric_limits<Scalar>::infinity();
  ActiveSetResult result = ActiveSetResult::kNotCertified;
  if (inside) {
    w.face_solution = w.unconstrained;
    Scalar bound = Certify<Scalar, Nz>(data, f, w.face_solution, lower, upper, tol, w.face_gradient, w);
    ConsiderBest<Scalar, Nz>(w.face_solution, bound, w);
    // Newton correction U ← U − M v (M v is in scratch whenever the cheap bound failed).
    for (int r = 0; r < settings.max_refinements && bound > tol && w.residual_product_valid &&
                    info.newton_iterations < settings.max_newton_iterations;
         ++r) {
      w.face_solution -= w.scratch;
      if (!((w.face_solution.array() >= lower.array()).all() &&
            (w.face_solution.array() <= upper.array()).all())) {
        break;
      }
      ++info.newton_iterations;
      bound = Certify<Scalar, Nz>(data, f, w.face_solution, lower, upper, tol, w.face_gradient, w);
      ConsiderBest<Scalar, Nz>(w.face_solution, bound, w);
    }
    result = w.best_bound <= tol ? ActiveSetResult::kCertified : ActiveSetResult::kNotCertified;
  } else {
    // Phase 2a: if the warm start's face is the optimal one, one small factorisation proves it.
    const bool warm_face_optimal =
        warm_start != nullptr && settings.max_newton_iterations > 0 &&
        TryWarmFace<Scalar, Nz>(data, f, lower, upper, tol, w, info);
    if (warm_face_optimal) {
      result = ActiveSetResult::kCertified;
    } else {
      // Phase 2b: dual active set from U_unc (the empty set). Starting it from the warm start's
      // set instead was measured slower on every recovery instance (docs/solver.md §4).
      w.state.fill(0);
      result = RunDualActiveSet<Scalar, Nz>(data, f, lower, upper, settings, settings.max_newton_iterations, w,
                                            info);
    }
  }
  if (result != ActiveSetResult::kCertified && !(w.best_bound < std::numeric_limits<Scalar>::infinity())) {
    // Phase 2 did not run (Newton cap 0) or broke down: start Phase 3 from a certified projection.
    w.face_solution = (warm_start != nullptr ? *warm_start : w.unconstrained).cwiseMax(lower).cwiseMin(upper);
    const Scalar bound = Certify<Scalar, Nz>(data, f, w.face_solution, lower, upper, tol, w.face_gradient, w);
    ConsiderBest<Scalar, Nz>(w.face_solution, bound, w);
    if (w.best_bound <= tol) result = ActiveSetResult::kCertified;
  }
  if (result != ActiveSetResult::kCertified && w.best_bound < std::numeric_limits<Scalar>::infinity()) {
    if (linear != nullptr) {
      result = RunFastGradient<Scalar, Nz>(data, *linear, lower, upper, settings, w, info);
    } else {  // the fast gradient needs f itself: form f = −H U_unc once
      w.linear.noalias() = data.hessian * w.unconstrained;
      w.linear = -w.linear;
      result = RunFastGradient<Scalar, Nz>(data, VectorRef<Scalar, Nz>(w.linear), lower, upper, settings, w, info);
    }
  }
  if (!(w.best_bound < std::numeric_limits<Scalar>::infinity()) || !w.best.allFinite()) {
    SafeOutput<Scalar, Nz>(lower, upper, limit, solution);  // corrupt data: no finite iterate
    return info;
  }
  solution = w.best.cwiseMax(lower).cwiseMin(upper);
  info.optimality = static_cast<double>(w.best_bound);
  info.status = result == ActiveSetResult::kCertified ? SolveStatus::kConverged : SolveStatus::kMaxIterations;
  return info;
}

}  // namespace detail

/// Solves min ½UᵀHU + fᵀU s.t. lb ≤ U ≤ ub.
///
/// @param data        H, M = H⁻¹ and eigenvalue bounds (see BoxQpData).
/// @param linear      f (dim Nz).
/// @param lower       lb (dim Nz), finite, lower ≤ upper; lb_i = ub_i fixes U_i.
/// @param upper       ub (dim Nz).
/// @param warm_start  nullptr, or a guess of U* (dim Nz), e.g. the previous solution shifted by one
///                    stage. Only its active set (entries at or beyond a bound) is used, and only
///                    when −M f is not already feasible: if that face is optimal the solve ends
///                    after one small factorisation; otherwise it costs ≈ 3 mat-vecs extra.
/// @param settings    caps and tolerance (BoxQpSettings).
/// @param workspace   caller-owned scratch; one per concurrent solve.
/// @param solution    output U (dim Nz); may be the same object as *warm_start.
/// @param unconstrained_minimiser  nullptr, or the caller's value of −M f (dim Nz), e.g. a
///                    generated controller's K z + k0, which saves Phase 1's mat-vec. It only
///                    seeds the phases: every certificate is computed from f itself, so its
///                    rounding can cost iterations but never accuracy. A non-finite entry makes
///                    the solver compute −M f itself. Must not alias the workspace.
/// @return status, iteration counts and the certified error bound. The output is finite and
///         within [lb, ub] for every status: on kMaxIterations it is the feasible point with the
///         smallest bound seen (bound in SolveInfo::optimality); on kInvalidInput it is the
///         projection of 0 onto the box (components with unusable bounds are 0).
template <typename Scalar, int Nz>
[[nodiscard]] SolveInfo SolveBoxQp(const BoxQpData<Scalar, Nz>& data,
                                   const Eigen::Ref<const Eigen::Matrix<Scalar, Nz, 1>>& linear,
                                   const Eigen::Ref<const Eigen::Matrix<Scalar, Nz, 1>>& lower,
                                   const Eigen::Ref<const Eigen::Matrix<Scalar, Nz, 1>>& upper,
                                   const Eigen::Matrix<Scalar, Nz, 1>* warm_start,
                                   const BoxQpSettings<Scalar>& settings,
                                   BoxQpWorkspace<Scalar, Nz>& workspace,
                                   Eigen::Matrix<Scalar, Nz, 1>& solution,
                                   const Eigen::Matrix<Scalar, Nz, 1>* unconstrained_minimiser = nullptr) noexcept {
  return detail::Solve<Scalar, Nz>(data, &linear, unconstrained_minimiser, lower, upper, warm_start, settings,
                                  workspace, solution);
}

/// Solves the same QP with the linear term given through its unconstrained minimiser: the QP
/// with f = −H·minimiser, taken as exact (f itself is never formed). For a caller that already
/// has the minimiser, like a generated controller's K z + k0 (mpc_step.hpp), this saves forming
/// f and the mat-vec −M f; every certificate uses the gradient H(U − minimiser) instead of
/// HU + f. (Only Phase 3, the fast gradient, forms f = fl(−H·minimiser) once; its certificates
/// are then rigorous up to that product's rounding as well, of the size of g's own rounding.)
/// A caller whose minimiser only approximates −M f of its real f (to within δ in the 2-norm)
/// adds √(L/μ)·δ to the returned bound: the box QP's solution moves by at most that
/// when f changes by H·(its minimiser's change) (docs/solver.md §3a).
///
/// @param minimiser  the unconstrained minimiser (dim Nz), |entries| ≤ settings.input_limit
///                   (else kInvalidInput); may not alias the workspace.
/// The other parameters, the result and the output are those of SolveBoxQp.
template <typename Scalar, int Nz>
[[nodiscard]] SolveInfo SolveBoxQpFromMinimiser(const BoxQpData<Scalar, Nz>& data,
                                                const Eigen::Matrix<Scalar, Nz, 1>& minimiser,
                                                const Eigen::Ref<const Eigen::Matrix<Scalar, Nz, 1>>& lower,
                                                const Eigen::Ref<const Eigen::Matrix<Scalar, Nz, 1>>& upper,
                                                const Eigen::Matrix<Scalar, Nz, 1>* warm_start,
                                                const BoxQpSettings<Scalar>& settings,
                                                BoxQpWorkspace<Scalar, Nz>& workspace,
                                                Eigen::Matrix<Scalar, Nz, 1>& solution) noexcept {
  return detail::Solve<Scalar, Nz>(data, nullptr, &minimiser, lower, upper, warm_start, settings, workspace,
                                  solution);
}

}  // namespace holdfast::runtime
