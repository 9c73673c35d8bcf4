#pragma once
/// @file
/// The box-QP solver's certificate and the checks every phase shares (box_qp.hpp):
///
///   at a feasible U with g = HU + f and v the projected gradient (below), U is the exact
///   minimiser of the QP with f − v, and  ‖U − U*‖₂ ≤ min(‖v‖₂ / μ, sqrt(vᵀMv / μ)),  μ ≤ λ_min(H).
///
/// In double the bound also covers the rounding of the computed g (and of the bound itself), so
/// it is rigorous for the stored H and f (docs/solver.md §2). With g = fl(fl(H p) + f), p = U:
/// fl(H p) = Hp + ε, ‖ε‖₂ ≤ γ‖|H|‖₂‖p‖₂ ≤ γ‖H‖∞‖p‖₂ (|H| is symmetric), γ = (Nz + 2)u/(1 − (Nz + 2)u),
/// and the addition scales each component by a positive factor within 1 ± u, which the
/// projection (positively homogeneous per component, 1-Lipschitz) turns into a relative u on v.
/// When the QP is given by its minimiser, g = fl(H fl(U − U_unc)) and p = U − U_unc. So v moves by
/// at most γ‖H‖∞‖p‖₂ + u‖v‖₂, and the bound by that over μ. In float the term is left out (it
/// would be 15–51 N on the thesis QPs against a 0.3 N tolerance): float bounds are estimates.
///
/// A certificate is final when it meets the tolerance, or when what is left of it above its
/// rounding part is no larger than that part: iterating on cannot shrink it by more than half
/// (the solver then reports kSolvedInaccurate if the bound exceeds the tolerance).

#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Core>

#include "holdfast/runtime/box_qp_types.hpp"

namespace holdfast::runtime::detail {

/// A read-only view of Nz contiguous values (f, lb, ub, a warm start, a minimiser): a pointer,
/// never a copy.
template <typename Scalar, int Nz>
using ConstView = Eigen::Map<const Eigen::Matrix<Scalar, Nz, 1>>;

/// Whether the certificate includes the rounding of g (double and wider: see the file comment).
template <typename Scalar>
constexpr bool kRigorousBound = std::numeric_limits<Scalar>::digits >= 53;

/// The QP's linear term: f itself (SolveBoxQp), or, when `values` is nullptr, the f defined by
/// the unconstrained minimiser in workspace.unconstrained, f = −H·U_unc exactly
/// (SolveBoxQpFromMinimiser); then the gradient is H(U − U_unc) and f is never formed.
template <typename Scalar, int Nz>
struct LinearTerm {
  const Scalar* values = nullptr;
  [[nodiscard]] bool given() const noexcept { return values != nullptr; }
  [[nodiscard]] ConstView<Scalar, Nz> view() const noexcept { return ConstView<Scalar, Nz>(values); }
};

/// |x_i| ≤ limit for every i (false for NaN and ±Inf).
template <typename Scalar, int Nz>
bool WithinLimit(const Scalar* x, Scalar limit) noexcept {
  bool ok = true;
  for (int i = 0; i < Nz; ++i) ok &= std::abs(x[i]) <= limit;
  return ok;
}

/// |f|, |lb|, |ub| ≤ limit (so finite) and lb ≤ ub, in one branch-free pass.
template <typename Scalar, int Nz>
bool ProblemVectorsValid(const Scalar* f, const Scalar* lb, const Scalar* ub, Scalar limit) noexcept {
  bool ok = true;
  for (int i = 0; i < Nz; ++i) {
    // int operands (branch-free; bool & bool draws clang's -Wbitwise-instead-of-logical).
    ok &= static_cast<int>(std::abs(f[i]) <= limit) & static_cast<int>(std::abs(lb[i]) <= limit) &
          static_cast<int>(std::abs(ub[i]) <= limit) & static_cast<int>(lb[i] <= ub[i]);
  }
  return ok;
}

/// The documented output for invalid input: the projection of 0 onto the box, 0 in components
/// whose bounds are themselves unusable (non-finite, beyond the limit, or crossed).
template <typename Scalar, int Nz>
void SafeOutput(const ConstView<Scalar, Nz>& lb, const ConstView<Scalar, Nz>& ub, Scalar limit,
                Scalar* solution) noexcept {
  for (int i = 0; i < Nz; ++i) {
    const Scalar lo = lb(i);
    const Scalar hi = ub(i);
    const bool usable = std::abs(lo) <= limit && std::abs(hi) <= limit && lo <= hi;
    solution[i] = !usable ? Scalar(0) : lo > Scalar(0) ? lo : hi < Scalar(0) ? hi : Scalar(0);
  }
}

/// Projected (minimum-norm) gradient v of a feasible `u` into `v`; returns ‖v‖₂:
/// fixed → 0; at lb → min(g, 0); at ub → max(g, 0); else g (branch-free, vectorised).
template <typename Scalar, int Nz>
Scalar ProjectedGradient(const WorkVector<Scalar, Nz>& u, const WorkVector<Scalar, Nz>& g,
                         const ConstView<Scalar, Nz>& lb, const ConstView<Scalar, Nz>& ub,
                         WorkVector<Scalar, Nz>& v) noexcept {
  const auto at_lower = u.array() <= lb.array();
  const auto at_upper = u.array() >= ub.array();
  const auto zero = Eigen::Array<Scalar, Nz, 1>::Zero();
  v.array() = at_lower.select(at_upper.select(zero, g.array().min(Scalar(0))),
                              at_upper.select(g.array().max(Scalar(0)), g.array()));
  return v.norm();
}

/// The certificate's two rounding allowances in double (none in float): `relative`, a factor for
/// the rounding of the addition of f (a relative u on v), of ‖v‖, vᵀMv and the divisions, and
/// `per_unit`, the bound's growth per unit of ‖H‖∞‖p‖₂ (see the file comment), so that
///   bound ≤ min(cheap, tight)·relative + per_unit·‖H‖∞‖p‖₂.
/// An error bound and its rounding part (0 in float).
template <typename Scalar>
struct Certificate {
  Scalar bound = std::numeric_limits<Scalar>::infinity();
  Scalar rounding = Scalar(0);
  /// Whether the point is as good as this arithmetic can certify (see the file comment).
  [[nodiscard]] bool Final(Scalar tolerance) const noexcept { return bound <= tolerance || bound - rounding <= rounding; }
};

template <typename Scalar, int Nz>
struct RoundingAllowance {
  Scalar relative = Scalar(1);
  Scalar per_unit = Scalar(0);
  Scalar hessian_norm = Scalar(0);
};

template <typename Scalar, int Nz>
RoundingAllowance<Scalar, Nz> MakeRoundingAllowance(const BoxQpData<Scalar, Nz>& data) noexcept {
  RoundingAllowance<Scalar, Nz> r;
  if constexpr (kRigorousBound<Scalar>) {
    using std::sqrt;
    const Scalar u = std::numeric_limits<Scalar>::epsilon() / 2;
    const Scalar gamma = Scalar(Nz + 2) * u / (Scalar(1) - Scalar(Nz + 2) * u);
    const Scalar gamma_2n = Scalar(2 * Nz + 4) * u / (Scalar(1) - Scalar(2 * Nz + 4) * u);
    // vᵀMv carries γ_2n·|v|ᵀ|M||v| ≤ γ_2n·√Nz·‖M‖₂‖v‖² and vᵀMv ≥ ‖v‖²/L: a relative γ_2n√Nz L/μ.
    const Scalar condition = data.max_eigenvalue / data.min_eigenvalue;
    r.relative = Scalar(1) + gamma_2n * (Scalar(4) + sqrt(Scalar(Nz)) * condition) + Scalar(2) * u;
    r.per_unit = gamma * (Scalar(1) + Scalar(4) * u) / data.min_eigenvalue;
    r.hessian_norm = data.hessian_norm;
  }
  return r;
}

/// The rounding part of a bound whose gradient came from a mat-vec with an operand of 2-norm
/// `operand_norm` (see the file comment); 0 in float.
template <typename Scalar, int Nz>
Scalar RoundingPart(const RoundingAllowance<Scalar, Nz>& allowance, Scalar operand_norm) noexcept {
  if constexpr (kRigorousBound<Scalar>) {
    return allowance.per_unit * allowance.hessian_norm * operand_norm;
  } else {
    return Scalar(0) * operand_norm;
  }
}

/// Error bound at the feasible `u` whose gradient `g` was computed as fl(H p) + f or fl(H p)
/// (`operand_norm` = ‖p‖₂, plus the norm of any other product folded into g). Computes the
/// tighter sqrt(vᵀMv/μ) (one mat-vec, leaving M v in workspace.residual_product) only if the
/// cheap form misses the tolerance.
template <typename Scalar, int Nz>
Certificate<Scalar> BoundFromGradient(const BoxQpData<Scalar, Nz>& data, const RoundingAllowance<Scalar, Nz>& allowance,
                         const WorkVector<Scalar, Nz>& u, const WorkVector<Scalar, Nz>& g,
                         const ConstView<Scalar, Nz>& lb, const ConstView<Scalar, Nz>& ub, Scalar operand_norm,
                         Scalar tolerance, BoxQpWorkspace<Scalar, Nz>& w) noexcept {
  using std::sqrt;
  const Scalar residual_norm = ProjectedGradient<Scalar, Nz>(u, g, lb, ub, w.residual);
  Certificate<Scalar> c;
  c.rounding = RoundingPart<Scalar, Nz>(allowance, operand_norm);
  w.residual_product_valid = false;
  c.bound = residual_norm / data.min_eigenvalue * allowance.relative + c.rounding;
  if (c.Final(tolerance)) return c;
  w.residual_product.noalias() = data.inverse_hessian * w.residual;
  w.residual_product_valid = true;
  const Scalar energy = w.residual.dot(w.residual_product);
  const Scalar tight =
      sqrt((energy > Scalar(0) ? energy : Scalar(0)) / data.min_eigenvalue) * allowance.relative + c.rounding;
  if (tight < c.bound) c.bound = tight;  // NaN compares false: then the cheap form, itself NaN
  return c;
}

/// g = HU + f into `g` (one mat-vec); returns the norm of the mat-vec's operand (U, or U − U_unc
/// into workspace.difference when the QP is given by U_unc) for the rounding term.
template <typename Scalar, int Nz>
Scalar Gradient(const BoxQpData<Scalar, Nz>& data, const LinearTerm<Scalar, Nz>& f, const WorkVector<Scalar, Nz>& u,
                WorkVector<Scalar, Nz>& g, BoxQpWorkspace<Scalar, Nz>& w) noexcept {
  if (f.given()) {
    g.noalias() = data.hessian * u;
    g += f.view();
    return kRigorousBound<Scalar> ? u.norm() : Scalar(0);
  }
  w.difference = u - w.unconstrained;
  g.noalias() = data.hessian * w.difference;
  return kRigorousBound<Scalar> ? w.difference.norm() : Scalar(0);
}

/// Computes g = HU + f into `g` (one mat-vec) and returns the error bound at `u`.
template <typename Scalar, int Nz>
Certificate<Scalar> Certify(const BoxQpData<Scalar, Nz>& data, const RoundingAllowance<Scalar, Nz>& allowance,
               const LinearTerm<Scalar, Nz>& f, const WorkVector<Scalar, Nz>& u, const ConstView<Scalar, Nz>& lb,
               const ConstView<Scalar, Nz>& ub, Scalar tolerance, WorkVector<Scalar, Nz>& g,
               BoxQpWorkspace<Scalar, Nz>& w) noexcept {
  const Scalar operand_norm = Gradient<Scalar, Nz>(data, f, u, g, w);
  return BoundFromGradient<Scalar, Nz>(data, allowance, u, g, lb, ub, operand_norm, tolerance, w);
}

/// Keeps `u` as the best point if its bound is smaller (NaN never wins).
template <typename Scalar, int Nz>
void ConsiderBest(const WorkVector<Scalar, Nz>& u, const Certificate<Scalar>& c, BoxQpWorkspace<Scalar, Nz>& w) noexcept {
  if (c.bound < w.best_bound) {
    w.best = u;
    w.best_bound = c.bound;
  }
}

/// The side of every variable at a point: kAtLower at or below lb, kAtUpper at or above ub, else
/// kFree (a fixed variable, lb = ub, is kAtLower).
template <typename Scalar, int Nz>
void SidesFromPoint(const Scalar* u, const ConstView<Scalar, Nz>& lb, const ConstView<Scalar, Nz>& ub,
                    std::int8_t* side) noexcept {
  for (int i = 0; i < Nz; ++i) {
    side[i] = u[i] <= lb(i) ? std::int8_t{kAtLower} : u[i] >= ub(i) ? std::int8_t{kAtUpper} : std::int8_t{kFree};
  }
}

/// The sign a bound's multiplier (= gradient) must have: +1 at lb, −1 at ub (−side), and 0 for
/// a fixed variable, whose multiplier has no sign condition.
template <typename Scalar>
Scalar MultiplierSign(std::int8_t side, Scalar lower, Scalar upper) noexcept {
  return !(lower < upper) ? Scalar(0) : side < 0 ? Scalar(1) : Scalar(-1);
}

}  // namespace holdfast::runtime::detail
