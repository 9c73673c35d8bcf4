#pragma once
/// @file
/// The controller step that every generated controller exposes (generated/<name>/<name>.hpp).
///
///   f  = Fx (x − x_p) + Fr (x_ref − x_p) + Fw vec(preview) + f0
///   U* = argmin ½ UᵀHU + fᵀU  s.t.  lb ≤ U ≤ ub        (box_qp.hpp)
///   thrust = F_trim + U*_0
///
/// computed as: Ũ = K z + k0 (the unconstrained minimiser −H⁻¹f through one precomputed map,
/// with an a-priori error bound); if Ũ is inside the box by more than that bound, U* = Ũ;
/// otherwise (double controllers) SolveBoxQpFromMinimiser on the QP whose minimiser is Ũ, with
/// √(L/μ) times Ũ's error added to the reported bound, or — when that term would exceed half the
/// tolerance, and always in float — f formed and SolveBoxQp (docs/solver.md §3a).
///
/// Contract, for an onboard integrator:
/// - No heap, no exceptions, bounded work (the solver's iteration caps); all memory is the
///   caller's Workspace (one per controller instance, nothing hidden in statics).
/// - `thrust` is always finite and within the absolute input bounds [input_lower, input_upper].
/// - kInvalidInput when a state, reference or preview entry is non-finite or larger in
///   magnitude than kSignalLimit, or when the solver rejects the data: then `thrust` is the
///   trim thrust F_trim (the equilibrium at the operating point) clamped to the bounds and, with a
///   rate limit, to within the rate limit of the previous thrust; the warm start is forgotten.
/// - Rate limits (when the spec gives [inputs].rate_limit Δ): the returned thrust satisfies
///   |F[k] − F[k−1]| ≤ Δ exactly, because stage 0 of the QP is boxed by F[k−1] ± Δ; stage j of
///   the plan is boxed by the reachable set F[k−1] ± (j+1)Δ (docs/solver.md, "Rate limits").
///   F[k−1] is the thrust this step returned last time (the trim after MpcReset()); a caller
///   whose actuators did something else writes it into Workspace::previous_thrust.
/// - kMaxIterations: the solver hit a cap; `thrust` comes from the best feasible iterate and
///   StepInfo::optimality bounds its distance to the optimum. Safe to apply.
/// - Warm start: the previous solution shifted by one stage (last stage repeated) seeds the
///   solver's active set; MpcReset() forgets it.
/// - Offset-free controllers (Nd > 0) first run the generated steady-state Kalman filter,
///     x⁻ = A x̂ + B δu_prev + W_p w_prev + W_d d̂ + e,  ε = (x_measured − x_p) − x⁻,
///     x̂ = x⁻ + L_x ε,  d̂ = d̂ + L_d ε,
///   where δu_prev is the thrust this step returned last time (minus trim) and w_prev the first
///   column of last time's preview, then solve with x̂ and f += Fd d̂. The first step after
///   MpcReset() starts from x̂ = x_measured − x_p, d̂ = 0.

#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "holdfast/runtime/box_qp.hpp"
#include "holdfast/runtime/status.hpp"

namespace holdfast::runtime {

/// Result of one controller step (the solver's counters and certified accuracy).
using StepInfo = SolveInfo;

/// Largest accepted magnitude of any state, reference or preview entry (model units). Beyond
/// it the linear prediction is meaningless and float arithmetic could overflow.
inline constexpr double kSignalLimit = 1e6;

/// The constant data of a generated controller: views over its constexpr arrays (row-major,
/// except the unconstrained map K, which is column-major).
template <typename Scalar_, int Nx, int Nu, int Np, int N, int Nd = 0>
struct MpcProblem {
  using Scalar = Scalar_;
  static constexpr int kNumStates = Nx;
  static constexpr int kNumInputs = Nu;
  static constexpr int kNumPreviewed = Np;
  static constexpr int kHorizon = N;
  static constexpr int kNumEstimated = Nd;  ///< offset-free disturbance states (0: plain MPC)
  static constexpr int kNumDecisionVariables = Nu * N;
  using StateVector = Eigen::Matrix<Scalar, Nx, 1>;
  using InputVector = Eigen::Matrix<Scalar, Nu, 1>;
  using PreviewMatrix = Eigen::Matrix<Scalar, Np, N>;  ///< column j: previewed disturbance at step j
  using DecisionVector = Eigen::Matrix<Scalar, Nu * N, 1>;

  /// Caller-owned memory of one controller instance.
  struct Workspace {
    BoxQpWorkspace<Scalar, Nu * N> solver;
    DecisionVector linear;         ///< f of the last step that formed it (see MpcStep)
    DecisionVector solution;       ///< U* of the last step
    DecisionVector warm_start;     ///< shifted previous solution
    DecisionVector lower, upper;   ///< the bounds of the last step's QP (deviation from trim)
    Eigen::Matrix<Scalar, 2 * Nx + Np * N + Nd, 1> parameters;  ///< z of the unconstrained map
    DecisionVector unconstrained;  ///< K z + k0 of the last step
    bool has_solution = false;     ///< whether `solution` may seed the next step
    InputVector previous_thrust = InputVector::Zero();  ///< F[k−1], absolute (rate limits)
    bool has_previous_thrust = false;                   ///< false: F[k−1] = F_trim
    // Offset-free state (unused when Nd = 0).
    StateVector state_estimate = StateVector::Zero();                                    ///< x̂ − x_p
    Eigen::Matrix<Scalar, Nd, 1> disturbance_estimate = Eigen::Matrix<Scalar, Nd, 1>::Zero();  ///< d̂
    InputVector previous_input = InputVector::Zero();                                   ///< δu of the last step
    Eigen::Matrix<Scalar, Np, 1> previous_preview = Eigen::Matrix<Scalar, Np, 1>::Zero();  ///< w of the last step
    bool has_estimate = false;
  };

  const Scalar* operating_state = nullptr;   ///< x_p (Nx)
  const Scalar* trim_input = nullptr;        ///< F_trim (Nu)
  const Scalar* input_lower = nullptr;       ///< absolute bounds (Nu)
  const Scalar* input_upper = nullptr;
  const Scalar* deviation_lower = nullptr;   ///< lb = tile(lower − F_trim) (Nu·N)
  const Scalar* deviation_upper = nullptr;   ///< ub (Nu·N)
  const Scalar* rate_limit = nullptr;        ///< Δ per sample (Nu), nullptr: no rate limit
  const Scalar* hessian = nullptr;           ///< H (Nu·N × Nu·N)
  const Scalar* hessian_inverse = nullptr;   ///< H⁻¹
  const Scalar* state_map = nullptr;         ///< Fx (Nu·N × Nx)
  const Scalar* reference_map = nullptr;     ///< Fr (Nu·N × Nx)
  const Scalar* preview_map = nullptr;       ///< Fw (Nu·N × Np·N), nullptr when Np = 0
  const Scalar* constant_term = nullptr;     ///< f0 (Nu·N)
  // The unconstrained minimiser as one map (generator/include/holdfast/gen/unconstrained.hpp).
  const Scalar* unconstrained_map = nullptr;          ///< K (Nu·N × (2 Nx + Np·N + Nd)), column-major
  const Scalar* unconstrained_constant = nullptr;     ///< k0 (Nu·N)
  const Scalar* unconstrained_column_error = nullptr; ///< c_j (2 Nx + Np·N + Nd)
  Scalar unconstrained_constant_error = Scalar(0);    ///< c_0
  // Offset-free data (nullptr when Nd = 0).
  const Scalar* disturbance_map = nullptr;   ///< Fd (Nu·N × Nd)
  const Scalar* observer_state = nullptr;    ///< A (Nx × Nx)
  const Scalar* observer_input = nullptr;    ///< B (Nx × Nu)
  const Scalar* observer_preview = nullptr;  ///< W_p (Nx × Np)
  const Scalar* observer_disturbance = nullptr;  ///< W_d (Nx × Nd)
  const Scalar* observer_affine = nullptr;   ///< e (Nx)
  const Scalar* observer_state_gain = nullptr;   ///< L_x (Nx × Nx)
  const Scalar* observer_disturbance_gain = nullptr;  ///< L_d (Nd × Nx)
  Scalar eigenvalue_min = Scalar(0);         ///< lower bound on λ_min(H)
  Scalar eigenvalue_max = Scalar(0);         ///< upper bound on λ_max(H)
  int max_newton_iterations = 0;
  int max_gradient_iterations = 0;
  Scalar tolerance = Scalar(0);              ///< bound on ‖U − U*‖₂ [input units]
};

namespace detail {

template <typename Derived>
bool WithinSignalLimit(const Eigen::MatrixBase<Derived>& v) noexcept {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const double value = static_cast<double>(v.coeff(i));
    // Written so that NaN fails the test.
    if (!(value >= -kSignalLimit && value <= kSignalLimit)) return false;
  }
  return true;
}

template <typename Scalar>
Scalar Clamp(Scalar value, Scalar low, Scalar high) noexcept {
  return value < low ? low : (value > high ? high : value);
}

/// Bounds of the thrust at stage `stage` (0-based) relative to the previous thrust.
template <typename Problem>
void StageBounds(const Problem& p, const typename Problem::Workspace& w, int i, int stage,
                 typename Problem::Scalar& low, typename Problem::Scalar& high) noexcept {
  using Scalar = typename Problem::Scalar;
  low = p.input_lower[i];
  high = p.input_upper[i];
  if (p.rate_limit != nullptr) {
    const Scalar previous = w.has_previous_thrust ? w.previous_thrust(i) : p.trim_input[i];
    const Scalar reach = Scalar(stage + 1) * p.rate_limit[i];
    if (previous - reach > low) low = previous - reach;
    if (previous + reach < high) high = previous + reach;
  }
}

/// The thrust from w.solution and the memory the next step needs.
template <typename Problem>
void FinishStep(const Problem& p, typename Problem::Workspace& w, const typename Problem::PreviewMatrix& preview,
                typename Problem::InputVector& thrust) noexcept {
  using Scalar = typename Problem::Scalar;
  w.has_solution = true;
  for (int i = 0; i < Problem::kNumInputs; ++i) {
    // Clamp: F_trim + lb can round one ulp past the absolute (or rate) bound.
    Scalar low, high;
    StageBounds(p, w, i, 0, low, high);
    thrust(i) = Clamp(p.trim_input[i] + w.solution(i), low, high);
  }
  w.previous_thrust = thrust;
  w.has_previous_thrust = true;
  if constexpr (Problem::kNumEstimated > 0) {
    for (int i = 0; i < Problem::kNumInputs; ++i) w.previous_input(i) = thrust(i) - p.trim_input[i];
    if constexpr (Problem::kNumPreviewed > 0) w.previous_preview = preview.col(0);
  }
}

template <typename Scalar>
Scalar SqrtOf(Scalar value) noexcept {
  using std::sqrt;
  return sqrt(value);
}

template <typename Problem>
void SafeThrust(const Problem& p, typename Problem::Workspace& w, typename Problem::InputVector& thrust) noexcept {
  for (int i = 0; i < Problem::kNumInputs; ++i) {
    typename Problem::Scalar low, high;
    StageBounds(p, w, i, 0, low, high);
    thrust(i) = Clamp(p.trim_input[i], low, high);
  }
  w.previous_thrust = thrust;
  w.has_previous_thrust = true;
  w.has_solution = false;
  w.has_estimate = false;
}

}  // namespace detail

/// Forgets the warm start.
template <typename Workspace>
void MpcReset(Workspace& workspace) noexcept {
  workspace.has_solution = false;
  workspace.has_estimate = false;
  workspace.has_previous_thrust = false;
}

/// One controller sample (see the file comment for the contract).
template <typename Scalar, int Nx, int Nu, int Np, int N, int Nd>
[[nodiscard]] StepInfo MpcStep(const MpcProblem<Scalar, Nx, Nu, Np, N, Nd>& p,
                               const typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd>::StateVector& x_measured,
                               const typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd>::StateVector& x_reference,
                               const typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd>::PreviewMatrix& preview,
                               typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd>::Workspace& w,
                               typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd>::InputVector& thrust) noexcept {
  using Problem = MpcProblem<Scalar, Nx, Nu, Np, N, Nd>;
  constexpr int Nz = Problem::kNumDecisionVariables;
  constexpr int kRowMajor = Eigen::RowMajor;
  using StateVectorMap = Eigen::Map<const Eigen::Matrix<Scalar, Nx, 1>>;
  using DecisionMap = Eigen::Map<const Eigen::Matrix<Scalar, Nz, 1>>;
  using DecisionVector = typename Problem::DecisionVector;

  if (!detail::WithinSignalLimit(x_measured) || !detail::WithinSignalLimit(x_reference) ||
      !detail::WithinSignalLimit(preview)) {
    detail::SafeThrust(p, w, thrust);
    StepInfo info;
    info.status = SolveStatus::kInvalidInput;
    info.optimality = std::numeric_limits<double>::infinity();
    return info;
  }

  const StateVectorMap x_p(p.operating_state);
  typename Problem::StateVector deviation = x_measured - x_p;
  if constexpr (Nd > 0) {
    using SquareMap = Eigen::Map<const Eigen::Matrix<Scalar, Nx, Nx, Nx == 1 ? Eigen::ColMajor : kRowMajor>>;
    using InputMap = Eigen::Map<const Eigen::Matrix<Scalar, Nx, Nu, Nu == 1 ? Eigen::ColMajor : kRowMajor>>;
    using EstimateMap = Eigen::Map<const Eigen::Matrix<Scalar, Nx, Nd, Nd == 1 ? Eigen::ColMajor : kRowMajor>>;
    using GainMap = Eigen::Map<const Eigen::Matrix<Scalar, Nd, Nx, kRowMajor>>;
    if (w.has_estimate) {
      typename Problem::StateVector prior = SquareMap(p.observer_state) * w.state_estimate;
      prior.noalias() += InputMap(p.observer_input) * w.previous_input;
      if constexpr (Np > 0) {
        using PreviewInputMap = Eigen::Map<const Eigen::Matrix<Scalar, Nx, Np, Np == 1 ? Eigen::ColMajor : kRowMajor>>;
        // The preview holds point samples; over the interval that just ended the disturbance went
        // from last step's first sample to this step's, so the observer uses their mean (first-
        // order hold) and d̂ is left with only what the preview really missed.
        const Eigen::Matrix<Scalar, Np, 1> interval_mean = Scalar(0.5) * (w.previous_preview + preview.col(0));
        prior.noalias() += PreviewInputMap(p.observer_preview) * interval_mean;
      }
      prior.noalias() += EstimateMap(p.observer_disturbance) * w.disturbance_estimate;
      prior += StateVectorMap(p.observer_affine);
      const typename Problem::StateVector innovation = deviation - prior;
      w.state_estimate = prior;
      w.state_estimate.noalias() += SquareMap(p.observer_state_gain) * innovation;
      w.disturbance_estimate.noalias() += GainMap(p.observer_disturbance_gain) * innovation;
    } else {
      w.state_estimate = deviation;
      w.disturbance_estimate.setZero();
      w.has_estimate = true;
    }
    deviation = w.state_estimate;
  }
  w.lower = DecisionMap(p.deviation_lower);
  w.upper = DecisionMap(p.deviation_upper);
  if (p.rate_limit != nullptr) {
    for (int j = 0; j < N; ++j) {
      for (int i = 0; i < Nu; ++i) {
        Scalar low, high;
        detail::StageBounds(p, w, i, j, low, high);
        // Both intervals contain F[k−1] (it was returned within the bounds), so low ≤ high.
        w.lower(j * Nu + i) = low - p.trim_input[i];
        w.upper(j * Nu + i) = high - p.trim_input[i];
      }
    }
  }

  // Common case first: the unconstrained minimiser from one precomputed map, certified a priori
  // (unconstrained.hpp). If it sits inside the box by more than its rounding bound, it is the
  // QP's solution and neither f, H nor the solver are needed.
  Scalar minimiser_error = std::numeric_limits<Scalar>::infinity();  // bound on ‖K z + k0 − U_unc‖₂
  if (p.unconstrained_map != nullptr) {
    constexpr int Nq = 2 * Nx + Np * N + Nd;
    using ParameterVectorMap = Eigen::Map<const Eigen::Matrix<Scalar, Nq, 1>>;
    w.parameters.template head<Nx>() = deviation;
    w.parameters.template segment<Nx>(Nx) = x_reference - x_p;
    if constexpr (Np > 0) {
      w.parameters.template segment<Np * N>(2 * Nx) = Eigen::Map<const Eigen::Matrix<Scalar, Np * N, 1>>(preview.data());
    }
    if constexpr (Nd > 0) w.parameters.template tail<Nd>() = w.disturbance_estimate;
    // K z + k0 column by column, skipping the exact zeros of z (a zero reference and the channels
    // nobody previews are common): the product is bound by reading K, so each skipped column
    // saves its share. Every entry is summed k0, j = 0, 1, 2, … whatever the SIMD width; the
    // error bound below holds for any order, and skipped terms are exact zeros.
    int nonzero[Nq];
    int count = 0;
    for (int j = 0; j < Nq; ++j) {
      nonzero[count] = j;
      count += w.parameters(j) != Scalar(0) ? 1 : 0;
    }
    const auto column = [&](int q) { return p.unconstrained_map + static_cast<std::ptrdiff_t>(nonzero[q]) * Nz; };
    Scalar* const u = w.unconstrained.data();
    for (int i = 0; i < Nz; ++i) u[i] = p.unconstrained_constant[i];
    int q = 0;
    for (; q + 4 <= count; q += 4) {  // four columns per pass over U
      const Scalar* const k0 = column(q);
      const Scalar* const k1 = column(q + 1);
      const Scalar* const k2 = column(q + 2);
      const Scalar* const k3 = column(q + 3);
      const Scalar z0 = w.parameters(nonzero[q]), z1 = w.parameters(nonzero[q + 1]);
      const Scalar z2 = w.parameters(nonzero[q + 2]), z3 = w.parameters(nonzero[q + 3]);
      for (int i = 0; i < Nz; ++i) u[i] = u[i] + z0 * k0[i] + z1 * k1[i] + z2 * k2[i] + z3 * k3[i];
    }
    for (; q < count; ++q) {
      const Scalar* const kq = column(q);
      const Scalar zq = w.parameters(nonzero[q]);
      for (int i = 0; i < Nz; ++i) u[i] += zq * kq[i];
    }
    const Scalar error =
        ParameterVectorMap(p.unconstrained_column_error).dot(w.parameters.cwiseAbs()) + p.unconstrained_constant_error;
    minimiser_error = error * detail::SqrtOf(Scalar(Nz));
    bool interior = minimiser_error <= p.tolerance;
    for (int i = 0; i < Nz && interior; ++i) {
      // Written so that NaN fails the test.
      interior = w.unconstrained(i) - error > w.lower(i) && w.unconstrained(i) + error < w.upper(i);
    }
    if (interior) {
      w.solution = w.unconstrained;
      StepInfo info;
      info.status = SolveStatus::kConverged;
      info.optimality = static_cast<double>(minimiser_error);
      detail::FinishStep(p, w, preview, thrust);
      return info;
    }
  }

  const DecisionVector* warm = nullptr;
  if (w.has_solution) {
    w.warm_start.template head<Nz - Nu>() = w.solution.template tail<Nz - Nu>();
    w.warm_start.template tail<Nu>() = w.solution.template tail<Nu>();
    warm = &w.warm_start;
  }
  const BoxQpData<Scalar, Nz> data =
      MakeBoxQpData<Scalar, Nz>(p.hessian, p.hessian_inverse, p.eigenvalue_min, p.eigenvalue_max);
  BoxQpSettings<Scalar> settings;
  settings.tolerance = p.tolerance;
  settings.max_newton_iterations = p.max_newton_iterations;
  settings.max_gradient_iterations = p.max_gradient_iterations;

  // The constrained step, without forming f: the solver takes the QP whose unconstrained
  // minimiser is exactly Ũ = K z + k0 (f̃ = −HŨ). Its solution is within √(L/μ)·‖Ũ − U_unc‖₂
  // of the real one (the H-norm projection onto the box is non-expansive, docs/solver.md §3a),
  // so the solver works to the tolerance minus that and the step reports the sum (both rounded
  // outwards by a few ulps). Only when the a-priori error is too large for that (huge states) or
  // Ũ is beyond the solver's input limit is f formed. Double only: the generator's error bound
  // for K is against the double data, and a float controller stores H and F rounded to float.
  if constexpr (sizeof(Scalar) >= sizeof(double)) {
    constexpr Scalar kOutward = Scalar(1) + Scalar(8) * std::numeric_limits<Scalar>::epsilon();
    const Scalar perturbation = detail::SqrtOf(p.eigenvalue_max / p.eigenvalue_min) * minimiser_error * kOutward;
    if (perturbation <= Scalar(0.5) * p.tolerance) {  // false for NaN and +inf
      settings.tolerance = (p.tolerance - perturbation) / kOutward;
      StepInfo info = SolveBoxQpFromMinimiser<Scalar, Nz>(data, w.unconstrained, w.lower, w.upper, warm, settings,
                                                          w.solver, w.solution);
      settings.tolerance = p.tolerance;
      if (info.status != SolveStatus::kInvalidInput) {
        info.optimality += static_cast<double>(perturbation);
        detail::FinishStep(p, w, preview, thrust);
        return info;
      }
    }
  }

  {
    // f row by row: one pass over the three row-major maps (fixed-size dot products), instead of
    // three general row-major gemvs (measured ≈ 2× slower on these shapes).
    using StateRow = Eigen::Map<const Eigen::Matrix<Scalar, 1, Nx>>;
    const typename Problem::StateVector reference_deviation = x_reference - x_p;
    for (int i = 0; i < Nz; ++i) {
      Scalar value = StateRow(p.state_map + static_cast<std::ptrdiff_t>(i) * Nx).dot(deviation.transpose());
      value += StateRow(p.reference_map + static_cast<std::ptrdiff_t>(i) * Nx).dot(reference_deviation.transpose());
      if constexpr (Np > 0) {
        using PreviewRow = Eigen::Map<const Eigen::Matrix<Scalar, 1, Np * N>>;
        value += PreviewRow(p.preview_map + static_cast<std::ptrdiff_t>(i) * Np * N)
                     .dot(Eigen::Map<const Eigen::Matrix<Scalar, 1, Np * N>>(preview.data()));
      }
      w.linear(i) = value;
    }
  }
  w.linear += DecisionMap(p.constant_term);
  if constexpr (Nd > 0) {
    using DisturbanceMap = Eigen::Map<const Eigen::Matrix<Scalar, Nz, Nd, Nd == 1 ? Eigen::ColMajor : kRowMajor>>;
    w.linear.noalias() += DisturbanceMap(p.disturbance_map) * w.disturbance_estimate;
  }
  // The fast path's K z + k0 is −M f up to rounding: the solver starts from it instead of
  // spending a mat-vec on −M f (its certificates use f itself, so nothing depends on which).
  const DecisionVector* unconstrained = p.unconstrained_map != nullptr ? &w.unconstrained : nullptr;
  const StepInfo info = SolveBoxQp<Scalar, Nz>(data, w.linear, w.lower, w.upper, warm, settings, w.solver,
                                               w.solution, unconstrained);
  if (info.status == SolveStatus::kInvalidInput) {
    detail::SafeThrust(p, w, thrust);
    return info;
  }
  detail::FinishStep(p, w, preview, thrust);
  return info;
}

}  // namespace holdfast::runtime
