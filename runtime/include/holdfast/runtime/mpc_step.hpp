#pragma once
/// @file
/// The controller step that every generated controller exposes (generated/<name>/<name>.hpp).
///
///   f  = Fx (x − x_p) + Fr (x_ref − x_p) + Fw vec(preview) + f0
///   U* = argmin ½ UᵀHU + fᵀU  s.t.  lb ≤ U ≤ ub        (box_qp.hpp)
///   thrust = F_trim + U*_0
///
/// computed as: Ũ = K z + k0 (the unconstrained minimiser −H⁻¹f through one precomputed map,
/// with an a-priori error bound e); if Ũ is inside the box by more than e, U* = Ũ (the
/// unconstrained path); otherwise SolveBoxQpFromMinimiser on the QP whose minimiser is Ũ, with
/// √(L/μ) times Ũ's error added to the reported bound (the minimiser path), or f formed and
/// SolveBoxQp, with the rounding of f over μ added to the bound (the linear-term path) — in
/// double, whichever of the two added terms is smaller, the minimiser path when its term is at
/// most half the tolerance; in float always the linear-term path (docs/solver.md §3a).
///
/// Contract, for an onboard integrator:
/// - No heap, no exceptions, bounded work (the solver's iteration caps); all memory is the
///   caller's Workspace (one per controller instance, nothing hidden in statics).
/// - `thrust` is always finite and within the absolute input bounds [input_lower, input_upper],
///   whatever the inputs and whatever the Workspace holds; with run-time bounds
///   (MpcSetInputBounds(): a thruster known to be dead gets 0 N) also within those.
/// - kInvalidInput exactly when a state, reference or preview entry is non-finite or larger in
///   magnitude than kSignalLimit (or the solver rejects the data): then `thrust` is the trim
///   thrust F_trim (the equilibrium at the operating point) clamped to the bounds and, with a
///   rate limit, to within the rate limit of the previous thrust; the warm start and the
///   observer memory are forgotten.
/// - Rate limits (when the spec gives [inputs].rate_limit Δ): the returned thrust satisfies
///   |F[k] − F[k−1]| ≤ Δ exactly (unless run-time bounds, MpcSetInputBounds(), exclude the
///   reachable set: they win), because stage 0 of the QP is boxed by F[k−1] ± Δ; stage j of
///   the plan is boxed by the reachable set F[k−1] ± (j+1)Δ (docs/solver.md, "Rate limits"); with
///   move blocking, block b by the set reachable at its first step, F[k−1] ± (block_start[b]+1)Δ.
///   F[k−1] is the thrust this step returned last time (the trim after MpcReset()); a caller
///   whose actuators did something else writes it into Workspace::previous_thrust. That value is
///   sanitised before use: a non-finite entry is taken as the trim thrust, and every entry is
///   clamped into the absolute bounds.
/// - kMaxIterations: the solver hit a cap; `thrust` comes from the best feasible iterate and
///   StepInfo::optimality bounds its distance to the optimum. Safe to apply.
/// - kSolvedInaccurate (double): the QP was solved, but at this input size the rounding of its
///   data alone (K z + k0 or f) exceeds the tolerance; StepInfo::optimality includes it. Safe.
/// - Warm start: the previous solution shifted by one stage (last stage repeated) seeds the
///   solver's active set; with move blocking by one prediction step (block b takes the last plan's
///   input at step block_start[b] + 1); MpcReset() forgets it. A warm start that is not finite or beyond the
///   solver's input limit (memory corruption, a caller's write) is not used: the solve is cold.
///   Hot start: when the last box solve ended in the dual active set, the next one starts from the
///   longest leading part of its working set that still has multipliers of the right sign, with
///   the factors kept in Workspace::solver (BoxQpSettings::hot_start, one O(a²) test per sample;
///   StepInfo::hot_start_accepted); MpcReset() forgets it.
/// - Constrained controllers (Nc > 0 rows, docs/solver.md §9b): the thrust is the first stage of
///   the plan that meets every row (path kRows), lets soft rows give way at their price, or, when
///   the hard rows have no common point with the box, violates them least (path kRowsRelaxed,
///   status kInfeasible); at a rows cap the box-only solve's (kRowsFallback, kMaxIterations). On
///   the rows paths kConverged means the rows solver finished with no row violated beyond its
///   relative tolerance; StepInfo::optimality is then its estimate (docs/solver.md §9a), not a
///   rigorous bound and often above `tolerance` (the reference checks, not the certificate, give
///   the accuracy: 1e-7 N on the recorded constrained steps).
/// - Offset-free controllers (Nd > 0) first run the generated steady-state Kalman filter,
///     x⁻ = A x̂ + B δu_prev + W_p w_prev + W_d d̂ + e,  ε = (x_measured − x_p) − x⁻,
///     x̂ = x⁻ + L_x ε,  d̂ = d̂ + L_d ε,
///   where δu_prev is the thrust this step returned last time (minus trim) and w_prev the first
///   column of last time's preview, then solve with x̂ and f += Fd d̂. The first step after
///   MpcReset() starts from x̂ = x_measured − x_p, d̂ = 0.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <new>

#include <Eigen/Core>

#include "holdfast/runtime/box_qp.hpp"
#include "holdfast/runtime/rows_qp.hpp"
#include "holdfast/runtime/status.hpp"

namespace holdfast::runtime {

/// Which way a step computed its thrust.
enum class StepPath : std::uint8_t {
  kInvalidInput,   ///< inputs rejected: the safe thrust
  kUnconstrained,  ///< Ũ = K z + k0 inside the box by more than its error bound: no QP solve
  kMinimiser,      ///< SolveBoxQpFromMinimiser on the QP defined by Ũ (f never formed)
  kLinearTerm,     ///< f formed, SolveBoxQp
  kRows,           ///< constrained controller (rows): f formed, SolveRowsQp on the box and the rows
  /// constrained controller: SolveRowsQp ended infeasible, at its cap or on invalid data (the
  /// status says which); the thrust is the box-only solve's (the rows dropped for this sample)
  kRowsFallback,
  /// constrained controller: the hard rows have no common point with the box; the thrust is the
  /// plan of least violation (every hard row relaxed at a high price; status kInfeasible)
  kRowsRelaxed,
};

[[nodiscard]] constexpr const char* ToString(StepPath path) noexcept {
  switch (path) {
    case StepPath::kInvalidInput: return "invalid_input";
    case StepPath::kUnconstrained: return "unconstrained";
    case StepPath::kMinimiser: return "minimiser";
    case StepPath::kLinearTerm: return "linear_term";
    case StepPath::kRows: return "rows";
    case StepPath::kRowsFallback: return "rows_fallback";
    case StepPath::kRowsRelaxed: return "rows_relaxed";
  }
  return "unknown";
}

/// Result of one controller step: the solver's counters and certified accuracy, and the path.
struct StepInfo : SolveInfo {
  StepPath path{StepPath::kInvalidInput};
  /// Constrained controllers: the largest slack of a soft row in the plan [row units]; 0 when
  /// every soft row holds (or there are none).
  double largest_slack{0.0};
  /// Constrained controllers: the rows solves' iterations of this step in all, at most
  /// MpcProblem::max_row_iterations (also counted in newton_iterations, with the box fallback's).
  int row_iterations{0};
};

/// Largest accepted magnitude of any state, reference or preview entry (model units). Beyond
/// it the linear prediction is meaningless and float arithmetic could overflow.
inline constexpr double kSignalLimit = 1e6;

/// sizeof of MpcProblem<…>::Workspace for these sizes and sizeof(Scalar) (4 or 8), on every
/// target and with any Eigen flags; the generator emits it and every generated header asserts it.
/// nc, ns: the constraint rows and slacks of a constrained controller (0 for box-only ones); nb: the
/// move blocks (0: n, no blocking).
constexpr std::size_t MpcWorkspaceBytes(int nx, int nu, int np, int n, int nd, std::size_t scalar_bytes, int nc = 0,
                                        int ns = 0, int nb = 0) noexcept {
  const auto padded = [](std::size_t bytes) { return (bytes < 1 ? 64 : (bytes + 63) / 64 * 64); };
  const auto s = scalar_bytes;
  const int stages = nb > 0 ? nb : n;
  const auto nz = static_cast<std::size_t>(nu) * static_cast<std::size_t>(stages);
  const auto nq = 2 * static_cast<std::size_t>(nx) + static_cast<std::size_t>(np) * static_cast<std::size_t>(n) +
                  static_cast<std::size_t>(nd);
  std::size_t rows = 0;
  if (nc > 0) {
    // The soft solver's scratch overlays the hard one's (RowStorage): the larger of the two.
    rows = (ns > 0 ? RowsQpWorkspaceBytes(nu * stages + ns, nc, s) + 4 * padded((nz + static_cast<std::size_t>(ns)) * s)
                   : RowsQpWorkspaceBytes(nu * stages, nc, s)) +
           2 * padded(static_cast<std::size_t>(nc) * s);
  }
  return rows + BoxQpWorkspaceBytes(nu * stages, s) + 6 * padded(nz * s) + padded(nq * s) + 4 * padded(static_cast<std::size_t>(nu) * s) +
         padded(static_cast<std::size_t>(nx) * s) + padded(static_cast<std::size_t>(nd) * s) +
         padded(static_cast<std::size_t>(np) * s) + 64;
}

namespace detail {

/// The constrained step's memory (Nc > 0): the rows solver's workspace and the augmented QP's
/// vectors over [U; slacks]; empty for box-only controllers, so their Workspace is unchanged.
template <typename Scalar, int Nz, int Ns, int Nc>
struct RowStorage {
  static constexpr int Nzs = Nz + Ns;
  /// The two rows solves run one after the other and nothing of the first is read once the second
  /// starts, so their scratch overlays: the step begins each one's lifetime by placement new
  /// (default-initialising: nothing is written, no heap), and neither needs destroying (arrays of
  /// scalars and ints, trivially destructible).
  union Solvers {
    Solvers() noexcept {}
    RowsQpWorkspace<Scalar, Nz, Nc> hard;   ///< the rows QP in U (every row hard)
    RowsQpWorkspace<Scalar, Nzs, Nc> soft;  ///< the rows QP in [U; s] (soft rows giving way)
  } solvers;
  alignas(64) WorkVector<Scalar, Nzs> soft_linear;    ///< [f; ρ]
  alignas(64) WorkVector<Scalar, Nzs> soft_lower;     ///< [lb; 0]
  alignas(64) WorkVector<Scalar, Nzs> soft_upper;     ///< [ub; slack_upper]
  alignas(64) WorkVector<Scalar, Nzs> soft_solution;  ///< [U; s] of the last soft solve
  alignas(64) WorkVector<Scalar, Nc> row_lower_now;   ///< row bounds of the last step, in U
  alignas(64) WorkVector<Scalar, Nc> row_upper_now;
};
template <typename Scalar, int Nz, int Nc>
struct RowStorage<Scalar, Nz, 0, Nc> {
  struct Solvers {
    RowsQpWorkspace<Scalar, Nz, Nc> hard;
  } solvers;
  alignas(64) WorkVector<Scalar, Nc> row_lower_now;
  alignas(64) WorkVector<Scalar, Nc> row_upper_now;
};
template <typename Scalar, int Nz, int Ns>
struct RowStorage<Scalar, Nz, Ns, 0> {};
template <typename Scalar, int Nz>
struct RowStorage<Scalar, Nz, 0, 0> {};

}  // namespace detail

/// The constant data of a generated controller: views over its constexpr arrays (row-major,
/// except the unconstrained map K, which is column-major).
///
/// A constrained controller (Nc > 0, issue 17) adds Nc rows on the predicted states and the
/// inputs, row_lower ≤ G [U; s] + o(z) ≤ row_upper, o(z) = row_offset + row_parameter_map z, and
/// Ns ≥ 0 slacks s ≥ 0 for its soft rows, priced ρ per unit and ½ q s² in the QP (docs/spec.md,
/// [[constraints]]; docs/solver.md §9a).
///
/// Move blocking (Nb < N, docs/spec.md [horizon].blocks): the input is held over each of Nb blocks of
/// the N prediction steps, U = [v_0; …; v_{Nb−1}] has Nu·Nb entries and block b starts at step
/// block_start[b]; the preview still has N columns. Without blocking Nb = N (block b = step b).
template <typename Scalar_, int Nx, int Nu, int Np, int N, int Nd = 0, int Nc = 0, int Ns = 0, int Nb = N>
struct MpcProblem {
  using Scalar = Scalar_;
  static constexpr int kNumStates = Nx;
  static constexpr int kNumInputs = Nu;
  static constexpr int kNumPreviewed = Np;
  static constexpr int kHorizon = N;
  static constexpr int kNumEstimated = Nd;  ///< offset-free disturbance states (0: plain MPC)
  static constexpr int kNumBlocks = Nb;  ///< decision stages (move blocks); N without blocking
  static_assert(Nb >= 1 && Nb <= N, "MpcProblem: 1 <= Nb <= N");
  static constexpr int kNumDecisionVariables = Nu * Nb;
  static constexpr int kNumRows = Nc;      ///< constraint rows (0: box only)
  static constexpr int kNumSlacks = Ns;    ///< slacks of the soft rows
  static_assert(Nc >= 0 && Ns >= 0 && Ns <= Nc, "MpcProblem: 0 <= Ns <= Nc");
  static constexpr int kNumParameters = 2 * Nx + Np * N + Nd;  ///< entries of z
  using StateVector = Eigen::Matrix<Scalar, Nx, 1>;
  using InputVector = Eigen::Matrix<Scalar, Nu, 1>;
  using PreviewMatrix = Eigen::Matrix<Scalar, Np, N>;  ///< column j: previewed disturbance at step j
  using DecisionVector = Eigen::Matrix<Scalar, Nu * Nb, 1>;

  /// Caller-owned memory of one controller instance; its layout does not depend on Eigen's
  /// vectorisation flags (box_qp_types.hpp), sizeof = MpcWorkspaceBytes(…).
  struct Workspace : detail::RowStorage<Scalar, Nu * Nb, Ns, Nc> {
    template <int Size>
    using Vector = WorkVector<Scalar, Size>;
    BoxQpWorkspace<Scalar, Nu * Nb> solver;
    alignas(64) Vector<Nu * Nb> linear;         ///< f of the last step that formed it (see MpcStep)
    alignas(64) Vector<Nu * Nb> solution;       ///< U* of the last step
    alignas(64) Vector<Nu * Nb> warm_start;     ///< shifted previous solution
    alignas(64) Vector<Nu * Nb> lower;          ///< the bounds of the last step's QP (deviation from trim)
    alignas(64) Vector<Nu * Nb> upper;
    alignas(64) Vector<kNumParameters> parameters;  ///< z of the unconstrained map
    alignas(64) Vector<Nu * Nb> unconstrained;  ///< K z + k0 of the last step
    alignas(64) Vector<Nu> previous_thrust = Vector<Nu>::Zero();  ///< F[k−1], absolute (rate limits)
    /// Run-time absolute bounds (MpcSetInputBounds(): a thruster known to be dead, derated), within
    /// the spec's; used only with has_input_bounds.
    alignas(64) Vector<Nu> input_lower_now = Vector<Nu>::Zero();
    alignas(64) Vector<Nu> input_upper_now = Vector<Nu>::Zero();
    // Offset-free state (unused when Nd = 0).
    alignas(64) Vector<Nx> state_estimate = Vector<Nx>::Zero();         ///< x̂ − x_p
    alignas(64) Vector<Nd> disturbance_estimate = Vector<Nd>::Zero();   ///< d̂
    alignas(64) Vector<Nu> previous_input = Vector<Nu>::Zero();         ///< δu of the last step
    alignas(64) Vector<Np> previous_preview = Vector<Np>::Zero();       ///< w of the last step
    alignas(64) bool has_solution = false;  ///< whether `solution` may seed the next step
    bool has_previous_thrust = false;       ///< false: F[k−1] = F_trim
    bool has_estimate = false;
    bool has_input_bounds = false;          ///< input_lower_now / input_upper_now apply
  };

  const Scalar* operating_state = nullptr;   ///< x_p (Nx)
  const Scalar* trim_input = nullptr;        ///< F_trim (Nu)
  const Scalar* input_lower = nullptr;       ///< absolute bounds (Nu)
  const Scalar* input_upper = nullptr;
  const Scalar* deviation_lower = nullptr;   ///< lb = tile(lower − F_trim) (Nu·Nb)
  const Scalar* deviation_upper = nullptr;   ///< ub (Nu·Nb)
  /// Move blocking: the first prediction step of each block (Nb, increasing from 0); nullptr
  /// without blocking (block b is step b).
  const int* block_start = nullptr;
  const Scalar* rate_limit = nullptr;        ///< Δ per sample (Nu), nullptr: no rate limit
  const Scalar* hessian = nullptr;           ///< H (Nu·Nb × Nu·Nb)
  const Scalar* hessian_inverse = nullptr;   ///< H⁻¹
  const Scalar* state_map = nullptr;         ///< Fx (Nu·Nb × Nx)
  const Scalar* reference_map = nullptr;     ///< Fr (Nu·Nb × Nx)
  const Scalar* preview_map = nullptr;       ///< Fw (Nu·Nb × Np·N), nullptr when Np = 0
  const Scalar* constant_term = nullptr;     ///< f0 (Nu·Nb)
  // The unconstrained minimiser as one map (generator/include/holdfast/gen/unconstrained.hpp).
  const Scalar* unconstrained_map = nullptr;          ///< K (Nu·Nb × kNumParameters), column-major
  const Scalar* unconstrained_constant = nullptr;     ///< k0 (Nu·Nb)
  const Scalar* unconstrained_column_error = nullptr; ///< c_j (kNumParameters)
  Scalar unconstrained_constant_error = Scalar(0);    ///< c_0
  // The rounding of f as computed by the step: |fl(f)_i − f_i| ≤ Σ_j d_j |z_j| + d_0.
  const Scalar* linear_term_column_error = nullptr;   ///< d_j (kNumParameters)
  Scalar linear_term_constant_error = Scalar(0);      ///< d_0
  // Offset-free data (nullptr when Nd = 0).
  const Scalar* disturbance_map = nullptr;   ///< Fd (Nu·Nb × Nd)
  const Scalar* observer_state = nullptr;    ///< A (Nx × Nx)
  const Scalar* observer_input = nullptr;    ///< B (Nx × Nu)
  const Scalar* observer_preview = nullptr;  ///< W_p (Nx × Np)
  const Scalar* observer_disturbance = nullptr;  ///< W_d (Nx × Nd)
  const Scalar* observer_affine = nullptr;   ///< e (Nx)
  const Scalar* observer_state_gain = nullptr;   ///< L_x (Nx × Nx)
  const Scalar* observer_disturbance_gain = nullptr;  ///< L_d (Nd × Nx)
  Scalar eigenvalue_min = Scalar(0);         ///< lower bound on λ_min(H)
  Scalar eigenvalue_max = Scalar(0);         ///< upper bound on λ_max(H)
  Scalar hessian_norm = Scalar(0);           ///< ‖H‖∞ (an upper bound)
  int max_newton_iterations = 0;
  int max_gradient_iterations = 0;
  Scalar tolerance = Scalar(0);              ///< bound on ‖U − U*‖₂ [input units]
  // Constraint rows (nullptr when Nc = 0): row_lower ≤ G U + o(z) ≤ row_upper, every row hard.
  const Scalar* row_matrix = nullptr;          ///< G (Nc × Nu·Nb), row-major
  const Scalar* row_inverse_hessian = nullptr; ///< H⁻¹ Gᵀ (Nu·Nb × Nc), column-major
  const Scalar* row_gram = nullptr;            ///< G H⁻¹ Gᵀ (Nc × Nc, symmetric)
  const Scalar* row_parameter_map = nullptr;   ///< (Nc × kNumParameters), row-major: o(z) − row_offset
  const Scalar* row_offset = nullptr;          ///< (Nc)
  const Scalar* row_lower = nullptr;           ///< (Nc), −infinity: no lower bound
  const Scalar* row_upper = nullptr;           ///< (Nc), +infinity: no upper bound
  const Scalar* row_norm1 = nullptr;           ///< Σ_k |G_rk| over the U part (Nc): the interior test's margin
  // Soft rows (nullptr when Ns = 0): the QP in [U; s], Nzs = Nu·Nb + Ns, G_s = [G, ±E] (a soft
  // row's slack enters with + on its lower side, − on its upper side).
  const Scalar* row_price = nullptr;           ///< ρ of each row's slack (Nc), +infinity for a hard row
  /// Largest multiplier of each row (Nc) in the QP with every row hard: ρ for a soft row (past it
  /// the soft QP follows), the least-violation price for a hard row (past it the hard rows are
  /// taken as not met together: the least-violation plan follows).
  const Scalar* row_multiplier_limit = nullptr;
  const Scalar* slack_price = nullptr;         ///< ρ of each slack (Ns), QP units
  const Scalar* slack_upper = nullptr;         ///< largest slack (Ns)
  const Scalar* soft_row_matrix = nullptr;     ///< G_s (Nc × Nzs), row-major
  const Scalar* soft_row_inverse_hessian = nullptr;  ///< M_s G_sᵀ (Nzs × Nc), column-major
  const Scalar* soft_row_gram = nullptr;       ///< G_s M_s G_sᵀ (Nc × Nc, symmetric)
  const Scalar* soft_hessian = nullptr;        ///< H_s = blkdiag(H, q) (Nzs × Nzs)
  const Scalar* soft_hessian_inverse = nullptr;  ///< M_s = blkdiag(H⁻¹, 1/q)
  Scalar soft_eigenvalue_min = Scalar(0);      ///< ≤ λ_min(H_s)
  int num_soft_slacks = 0;                     ///< slacks [0, num_soft_slacks) are soft rows'; the rest hard rows'
  /// The rows iterations of one step in all, over its rows solves (every row hard, the soft QP, the
  /// least-violation plan): each solve gets what the ones before it left, and a step whose budget
  /// is spent takes the box-only solve (path rows_fallback). So the step's worst case is one
  /// budget of iterations, not one per solve. 0: 5(Nu·Nb + Nc) + 20 (SolveRowsQp's default for
  /// the QP in U). The generator emits [solver].max_row_iterations (derived: Nu·Nb + Nc).
  int max_row_iterations = 0;
};

namespace detail {

template <typename Derived>
bool WithinSignalLimit(const Eigen::MatrixBase<Derived>& v) noexcept {
  bool ok = true;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const double value = static_cast<double>(v.coeff(i));
    ok &= value >= -kSignalLimit && value <= kSignalLimit;  // false for NaN
  }
  return ok;
}

/// Clamp into [low, high] (low ≤ high), written so that NaN becomes `low`.
template <typename Scalar>
Scalar Clamp(Scalar value, Scalar low, Scalar high) noexcept {
  return !(value >= low) ? low : (value > high ? high : value);
}

/// Makes Workspace::previous_thrust usable as F[k−1] (rate-limited controllers): the trim after
/// MpcReset() or for a non-finite entry, every entry clamped into the absolute bounds.
template <typename Problem>
void SanitisePreviousThrust(const Problem& p, typename Problem::Workspace& w) noexcept {
  using Scalar = typename Problem::Scalar;
  for (int i = 0; i < Problem::kNumInputs; ++i) {
    const Scalar previous = w.previous_thrust(i);
    const bool usable = w.has_previous_thrust && std::abs(previous) <= std::numeric_limits<Scalar>::max();
    w.previous_thrust(i) = Clamp(usable ? previous : p.trim_input[i], p.input_lower[i], p.input_upper[i]);
  }
  w.has_previous_thrust = true;
}

/// The absolute bounds of input i now: the spec's, or the run-time ones (MpcSetInputBounds(),
/// which keeps them within the spec's).
template <typename Problem>
void AbsoluteBounds(const Problem& p, const typename Problem::Workspace& w, int i, typename Problem::Scalar& low,
                    typename Problem::Scalar& high) noexcept {
  low = w.has_input_bounds ? w.input_lower_now(i) : p.input_lower[i];
  high = w.has_input_bounds ? w.input_upper_now(i) : p.input_upper[i];
}

/// Bounds of the thrust at stage `stage` (0-based): the absolute bounds, intersected with the
/// reachable set F[k−1] ± (stage + 1)Δ under a rate limit (F[k−1] sanitised, so low ≤ high).
/// When run-time bounds leave the reachable set (a thruster declared dead while commanded
/// away from 0), the run-time bounds win: the nearest point of them to the reachable set.
template <typename Problem>
void StageBounds(const Problem& p, const typename Problem::Workspace& w, int i, int stage,
                 typename Problem::Scalar& low, typename Problem::Scalar& high) noexcept {
  using Scalar = typename Problem::Scalar;
  Scalar absolute_low, absolute_high;
  AbsoluteBounds(p, w, i, absolute_low, absolute_high);
  low = absolute_low;
  high = absolute_high;
  if (p.rate_limit != nullptr) {
    const Scalar previous = w.previous_thrust(i);
    const Scalar reach = Scalar(stage + 1) * p.rate_limit[i];
    low = Clamp(previous - reach > low ? previous - reach : low, absolute_low, absolute_high);
    high = Clamp(previous + reach < high ? previous + reach : high, absolute_low, absolute_high);
  }
}

/// thrust_i = F_trim,i + U_i within the stage-0 bounds and, last, within the absolute bounds
/// (F_trim + lb can round one ulp past a bound; a NaN, impossible unless memory is corrupt,
/// becomes the trim thrust).
template <typename Problem, typename Solution>
void ThrustFromSolution(const Problem& p, const typename Problem::Workspace& w, const Solution& solution,
                        typename Problem::InputVector& thrust) noexcept {
  using Scalar = typename Problem::Scalar;
  for (int i = 0; i < Problem::kNumInputs; ++i) {
    Scalar low, high;
    StageBounds(p, w, i, 0, low, high);
    const Scalar trim = p.trim_input[i];
    const Scalar value = trim + solution(i);
    Scalar absolute_low, absolute_high;
    AbsoluteBounds(p, w, i, absolute_low, absolute_high);
    // Last, the spec's bounds, which hold whatever the Workspace holds (run-time bounds written
    // into it by hand are not trusted).
    thrust(i) = Clamp(Clamp(Clamp(value == value ? value : trim, low, high), absolute_low, absolute_high), p.input_lower[i],
                      p.input_upper[i]);
  }
}

/// The thrust from w.solution and the memory the next step needs.
template <typename Problem>
void FinishStep(const Problem& p, typename Problem::Workspace& w, const typename Problem::PreviewMatrix& preview,
                typename Problem::InputVector& thrust) noexcept {
  w.has_solution = true;
  ThrustFromSolution(p, w, w.solution, thrust);
  w.previous_thrust = thrust;
  w.has_previous_thrust = true;
  if constexpr (Problem::kNumEstimated > 0) {
    for (int i = 0; i < Problem::kNumInputs; ++i) w.previous_input(i) = thrust(i) - p.trim_input[i];
    if constexpr (Problem::kNumPreviewed > 0) w.previous_preview = preview.col(0);
  }
}

template <typename Problem>
void SafeThrust(const Problem& p, typename Problem::Workspace& w, typename Problem::InputVector& thrust) noexcept {
  ThrustFromSolution(p, w, Problem::InputVector::Zero(), thrust);
  w.previous_thrust = thrust;
  w.has_previous_thrust = true;
  w.has_solution = false;
  w.has_estimate = false;
  ForgetHotStart(w.solver);
}

/// The first prediction step of block b (b without move blocking; block_start sanitised: an
/// entry outside [b, N − Nb + b] is taken as b, so a corrupted table cannot index past the horizon).
template <typename Problem>
int BlockStart(const Problem& p, int b) noexcept {
  if (p.block_start == nullptr) return b;
  const int start = p.block_start[b];
  return start >= b && start <= Problem::kHorizon - Problem::kNumBlocks + b ? start : b;
}

template <typename Scalar>
Scalar SqrtOf(Scalar value) noexcept {
  using std::sqrt;
  return sqrt(value);
}

}  // namespace detail

/// Run-time absolute input bounds, for every stage of the horizon until cleared: a thruster
/// known to be dead gets lower = upper = 0 and the QP redistributes its share; a derated one a
/// narrower box. They are intersected with the spec's bounds, and the step's thrust stays
/// within them (with a rate limit, they win over it). Returns kInvalidInput and changes nothing
/// when an entry is not finite, lower > upper, or the box misses the spec's box. MpcReset()
/// keeps them.
template <typename Problem>
[[nodiscard]] SolveStatus MpcSetInputBounds(const Problem& p, typename Problem::Workspace& w,
                                            const typename Problem::InputVector& lower,
                                            const typename Problem::InputVector& upper) noexcept {
  using Scalar = typename Problem::Scalar;
  typename Problem::InputVector low, high;
  for (int i = 0; i < Problem::kNumInputs; ++i) {
    const bool finite = std::abs(lower(i)) <= std::numeric_limits<Scalar>::max() && std::abs(upper(i)) <= std::numeric_limits<Scalar>::max();
    if (!finite || !(lower(i) <= upper(i))) return SolveStatus::kInvalidInput;
    low(i) = lower(i) > p.input_lower[i] ? lower(i) : p.input_lower[i];
    high(i) = upper(i) < p.input_upper[i] ? upper(i) : p.input_upper[i];
    if (!(low(i) <= high(i))) return SolveStatus::kInvalidInput;
  }
  w.input_lower_now = low;
  w.input_upper_now = high;
  w.has_input_bounds = true;
  return SolveStatus::kConverged;
}

/// Back to the spec's input bounds.
template <typename Workspace>
void MpcClearInputBounds(Workspace& workspace) noexcept {
  workspace.has_input_bounds = false;
}

/// Forgets the warm start and the solver's hot-start working set.
template <typename Workspace>
void MpcReset(Workspace& workspace) noexcept {
  ForgetHotStart(workspace.solver);
  workspace.has_solution = false;
  workspace.has_estimate = false;
  workspace.has_previous_thrust = false;
}

namespace detail {

/// MpcStep(), with the offset-free disturbance estimate from outside when `disturbance` is
/// given (then x_measured is the estimate and the built-in observer does not run).
template <typename Scalar, int Nx, int Nu, int Np, int N, int Nd, int Nc, int Ns, int Nb>
[[nodiscard]] StepInfo MpcStepImpl(const MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>& p,
                                   const typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>::StateVector& x_measured,
                                   const typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>::StateVector& x_reference,
                                   const typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>::PreviewMatrix& preview,
                                   typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>::Workspace& w,
                                   typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>::InputVector& thrust,
                                   const Eigen::Matrix<Scalar, Nd == 0 ? 1 : Nd, 1>* disturbance) noexcept {
  using Problem = MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>;
  constexpr int Nz = Problem::kNumDecisionVariables;
  constexpr int Nq = Problem::kNumParameters;
  constexpr int kRowMajor = Eigen::RowMajor;
  using StateVectorMap = Eigen::Map<const Eigen::Matrix<Scalar, Nx, 1>>;
  using DecisionMap = Eigen::Map<const Eigen::Matrix<Scalar, Nz, 1>>;
  using ParameterVectorMap = Eigen::Map<const Eigen::Matrix<Scalar, Nq, 1>>;
  // Outward rounding of the bound terms (a few ulps), so a converged step never reports more
  // than the tolerance.
  constexpr Scalar kOutward = Scalar(1) + Scalar(8) * std::numeric_limits<Scalar>::epsilon();

  if (p.rate_limit != nullptr) detail::SanitisePreviousThrust(p, w);
  StepInfo info;
  info.optimality = std::numeric_limits<double>::infinity();
  if (!detail::WithinSignalLimit(x_measured) || !detail::WithinSignalLimit(x_reference) ||
      !detail::WithinSignalLimit(preview) || (disturbance != nullptr && !detail::WithinSignalLimit(*disturbance))) {
    detail::SafeThrust(p, w, thrust);
    info.status = SolveStatus::kInvalidInput;
    return info;
  }

  const StateVectorMap x_p(p.operating_state);
  typename Problem::StateVector deviation = x_measured - x_p;
  if constexpr (Nd > 0) {
    using SquareMap = Eigen::Map<const Eigen::Matrix<Scalar, Nx, Nx, Nx == 1 ? Eigen::ColMajor : kRowMajor>>;
    using InputMap = Eigen::Map<const Eigen::Matrix<Scalar, Nx, Nu, Nu == 1 ? Eigen::ColMajor : kRowMajor>>;
    using EstimateMap = Eigen::Map<const Eigen::Matrix<Scalar, Nx, Nd, Nd == 1 ? Eigen::ColMajor : kRowMajor>>;
    using GainMap = Eigen::Map<const Eigen::Matrix<Scalar, Nd, Nx, kRowMajor>>;
    if (disturbance != nullptr) {  // an outside estimator's x̂ and d̂
      w.state_estimate = deviation;
      w.disturbance_estimate = *disturbance;
      w.has_estimate = true;
    } else if (w.has_estimate) {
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
  if (p.rate_limit != nullptr || w.has_input_bounds) {
    for (int j = 0; j < Nb; ++j) {
      // A block is boxed by the reachable set at its first step (it holds the input from there on).
      const int stage = detail::BlockStart(p, j);
      for (int i = 0; i < Nu; ++i) {
        Scalar low, high;
        detail::StageBounds(p, w, i, stage, low, high);
        w.lower(j * Nu + i) = low - p.trim_input[i];
        w.upper(j * Nu + i) = high - p.trim_input[i];
      }
    }
  }

  // z = [x − x_p; x_ref − x_p; vec(preview); d̂], the parameters of both maps.
  w.parameters.template head<Nx>() = deviation;
  w.parameters.template segment<Nx>(Nx) = x_reference - x_p;
  if constexpr (Np > 0) {
    w.parameters.template segment<Np * N>(2 * Nx) = Eigen::Map<const Eigen::Matrix<Scalar, Np * N, 1>>(preview.data());
  }
  if constexpr (Nd > 0) w.parameters.template tail<Nd>() = w.disturbance_estimate;

  // Common case first: the unconstrained minimiser from one precomputed map, certified a priori
  // (unconstrained.hpp). If it sits inside the box by more than its rounding bound, it is the
  // QP's solution and neither f, H nor the solver are needed.
  //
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
  {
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
  }
  // e ≥ |Ũ_i − U_unc,i| for every i, so ‖Ũ − U_unc‖₂ ≤ √Nz·e.
  const Scalar error =
      ParameterVectorMap(p.unconstrained_column_error).dot(w.parameters.cwiseAbs()) + p.unconstrained_constant_error;
  const Scalar minimiser_error = error * detail::SqrtOf(Scalar(Nz));
  {
    bool interior = minimiser_error <= p.tolerance;
    for (int i = 0; i < Nz && interior; ++i) {
      // Written so that NaN fails the test.
      interior = w.unconstrained(i) - error > w.lower(i) && w.unconstrained(i) + error < w.upper(i);
    }
    if constexpr (Nc > 0) {
      // The rows' bounds now, in U: row_lower − o(z) ≤ G [U; s] ≤ row_upper − o(z), and whether Ũ
      // (with s = 0) is inside every row by more than its error: then Ũ is the constrained QP's
      // solution too (an active slack bound at 0 has multiplier ρ > 0).
      constexpr Scalar kInfinity = std::numeric_limits<Scalar>::infinity();
      constexpr Scalar kRoundingMargin = Scalar(4 * (Nz + Nq)) * std::numeric_limits<Scalar>::epsilon();
      using ParameterRow = Eigen::Map<const Eigen::Matrix<Scalar, 1, Nq>>;
      using DecisionRow = Eigen::Map<const Eigen::Matrix<Scalar, 1, Nz>>;
      for (int r = 0; r < Nc; ++r) {
        const ParameterRow map_row(p.row_parameter_map + static_cast<std::ptrdiff_t>(r) * Nq);
        const Scalar offset = p.row_offset[r] + map_row.dot(w.parameters.transpose());
        const Scalar offset_size = std::abs(p.row_offset[r]) + map_row.cwiseAbs().dot(w.parameters.cwiseAbs().transpose());
        w.row_lower_now(r) = p.row_lower[r] == -kInfinity ? -kInfinity : p.row_lower[r] - offset;
        w.row_upper_now(r) = p.row_upper[r] == kInfinity ? kInfinity : p.row_upper[r] - offset;
        if (interior) {
          const DecisionRow g(p.row_matrix + static_cast<std::ptrdiff_t>(r) * Nz);
          const Scalar value = g.dot(w.unconstrained.transpose());
          const Scalar margin = p.row_norm1[r] * error * kOutward +
                                kRoundingMargin * (g.cwiseAbs().dot(w.unconstrained.cwiseAbs().transpose()) + offset_size +
                                                   std::abs(p.row_lower[r] == -kInfinity ? Scalar(0) : p.row_lower[r]) +
                                                   std::abs(p.row_upper[r] == kInfinity ? Scalar(0) : p.row_upper[r]));
          interior = value - margin > w.row_lower_now(r) && value + margin < w.row_upper_now(r);  // false for NaN
        }
      }
    }
    if (interior) {
      w.solution = w.unconstrained;
      info.status = SolveStatus::kConverged;
      info.optimality = static_cast<double>(minimiser_error);
      info.path = StepPath::kUnconstrained;
      detail::FinishStep(p, w, preview, thrust);
      return info;
    }
  }

  // The constrained step. A warm start that is not finite or beyond the solver's input limit is
  // not used (memory corruption or a caller's write): the solve is then cold.
  const BoxQpData<Scalar, Nz> data =
      MakeBoxQpData<Scalar, Nz>(p.hessian, p.hessian_inverse, p.eigenvalue_min, p.eigenvalue_max, p.hessian_norm);
  BoxQpSettings<Scalar> settings;
  settings.max_newton_iterations = p.max_newton_iterations;
  settings.max_gradient_iterations = p.max_gradient_iterations;
  settings.hot_start = true;  // H is the same every sample: the last box solve's working set carries over
  WarmStart<Scalar, Nz> warm;
  if (w.has_solution) {
    if constexpr (Nb == N) {
      w.warm_start.template head<Nz - Nu>() = w.solution.template tail<Nz - Nu>();
      w.warm_start.template tail<Nu>() = w.solution.template tail<Nu>();
    } else {
      // One step later, block b starts where the last plan was at step block_start[b] + 1: in
      // block b itself when it is longer than one step, else in block b + 1 (the last block
      // repeats).
      for (int b = 0; b < Nb; ++b) {
        const int source = b + 1 < Nb && detail::BlockStart(p, b) + 1 >= detail::BlockStart(p, b + 1) ? b + 1 : b;
        w.warm_start.template segment<Nu>(b * Nu) = w.solution.template segment<Nu>(source * Nu);
      }
    }
    if (detail::WithinLimit<Scalar, Nz>(w.warm_start.data(), settings.input_limit)) warm = WarmStart<Scalar, Nz>(w.warm_start);
  }
  // The two ways to solve, and what each adds to the solver's bound (rounded outwards):
  //   minimiser: the QP whose minimiser is exactly Ũ, within √(L/μ)·‖Ũ − U_unc‖₂ of the real one
  //     (the H-norm projection onto the box is non-expansive, docs/solver.md §3a);
  //   linear term: the QP with f = fl(F z + f0), within ‖fl(f) − f‖₂/μ ≤ √Nz(Σ d_j|z_j| + d_0)/μ.
  // Both are measured against the emitted double data; a float controller stores it rounded,
  // so in float neither term is rigorous (float bounds are estimates) and f is always formed.
  // The solver's certificate carries its own rounding term (box_qp.hpp), which grows with the
  // operand of its mat-vec: U − Ũ on the minimiser path (so with |Ũ|), U alone on the other.
  // The path is chosen on these a-priori totals: the minimiser path (the faster) whenever its
  // total leaves room for the solver, else the smaller total.
  const Scalar minimiser_term = detail::SqrtOf(p.eigenvalue_max / p.eigenvalue_min) * minimiser_error * kOutward;
  Scalar linear_term_term = Scalar(0);
  bool use_minimiser = false;
  if constexpr (detail::kRigorousBound<Scalar>) {
    const Scalar f_error =
        ParameterVectorMap(p.linear_term_column_error).dot(w.parameters.cwiseAbs()) + p.linear_term_constant_error;
    linear_term_term = detail::SqrtOf(Scalar(Nz)) * f_error / p.eigenvalue_min * kOutward;
    const detail::RoundingAllowance<Scalar, Nz> allowance = detail::MakeRoundingAllowance<Scalar, Nz>(data);
    const Scalar box_norm = w.lower.cwiseAbs().cwiseMax(w.upper.cwiseAbs()).norm();
    const Scalar solver_rounding = detail::RoundingPart<Scalar, Nz>(allowance, box_norm);
    const Scalar minimiser_total =
        minimiser_term + solver_rounding + detail::RoundingPart<Scalar, Nz>(allowance, w.unconstrained.norm());
    const Scalar linear_term_total = linear_term_term + solver_rounding;
    use_minimiser = minimiser_total <= Scalar(0.9) * p.tolerance || minimiser_total <= linear_term_total;
  }
  // The solver works to the tolerance minus the added term, or to half of it when the term
  // alone takes more than half (the step then cannot certify its tolerance: kSolvedInaccurate).
  Scalar added = Scalar(0);
  const auto take = [&](Scalar term) {
    added = term;
    settings.tolerance = term <= Scalar(0.5) * p.tolerance ? (p.tolerance - term) / kOutward : Scalar(0.5) * p.tolerance;
  };
  const auto finish = [&](const SolveInfo& solve, StepPath path) {
    static_cast<SolveInfo&>(info) = solve;
    info.path = path;
    if constexpr (detail::kRigorousBound<Scalar>) {
      info.optimality += static_cast<double>(added);
      if (info.status == SolveStatus::kConverged && !(info.optimality <= static_cast<double>(p.tolerance))) {
        info.status = SolveStatus::kSolvedInaccurate;
      }
    } else {
      // float: no path term (added is 0) and no double arithmetic, which a single-precision
      // FPU (Cortex-M4F) would run in software; the solver's bound is the step's.
      static_cast<void>(added);
    }
    detail::FinishStep(p, w, preview, thrust);
  };
  // f = Fx δx + Fr δx_r + Fw vec(preview) + f0 (+ Fd d̂).
  const auto form_linear = [&]() {
    {
      // f row by row: one pass over the three row-major maps (fixed-size dot products), instead of
      // three general row-major gemvs (measured ≈ 2× slower on these shapes).
      using StateRow = Eigen::Map<const Eigen::Matrix<Scalar, 1, Nx>>;
      const auto reference_deviation = w.parameters.template segment<Nx>(Nx);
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
  };
  if constexpr (Nc > 0) {
    // A constrained controller whose Ũ is not inside the box and the rows. First the QP with every
    // row hard, in U. Its solution is the soft QP's too (with s = 0) when each soft row's
    // multiplier is at most its price ρ (the exact penalty's condition); otherwise, or when the
    // hard rows have no common point, the soft QP over [U; s]:
    //   min ½UᵀHU + fᵀU + ρᵀs + ½ sᵀ q s,  [lb; 0] ≤ [U; s] ≤ [ub; slack_upper].
    form_linear();
    RowsQpSettings<Scalar> rows_settings;
    const int row_budget = p.max_row_iterations > 0 ? p.max_row_iterations : 5 * (Nz + Nc) + 20;
    rows_settings.max_iterations = row_budget;
    if constexpr (Ns > 0) rows_settings.row_multiplier_limit = p.row_multiplier_limit;  // past it a row gives way
    RowsQpData<Scalar, Nz, Nc> rows_data{};
    rows_data.hessian = p.hessian;
    rows_data.inverse_hessian = p.hessian_inverse;
    rows_data.rows = p.row_matrix;
    rows_data.inverse_hessian_rows = p.row_inverse_hessian;
    rows_data.row_gram = p.row_gram;
    rows_data.min_eigenvalue = p.eigenvalue_min;
    auto* const hard_solver = ::new (static_cast<void*>(&w.solvers.hard)) RowsQpWorkspace<Scalar, Nz, Nc>;
    RowsQpInfo rows = SolveRowsQp<Scalar, Nz, Nc>(rows_data, w.linear.data(), w.lower.data(), w.upper.data(), w.row_lower_now.data(),
                                                  w.row_upper_now.data(), rows_settings, *hard_solver, w.solution.data());
    int iterations = rows.iterations;
    bool relaxed = false;  // the least-violation plan of infeasible hard rows
    // Solved: converged; without hard rows also solved-inaccurate when nearly feasible (no row
    // violated beyond √tolerance of the box, RowsQpInfo::nearly_feasible). With hard rows a
    // solved-inaccurate solve goes on to the least-violation plan, which tells whether they could
    // be met (a fuzz finding: a vehicle rising too fast to stop below a hard ceiling, multipliers
    // diverging, was reported solved).
    const bool has_hard_rows = Ns == 0 || Ns > p.num_soft_slacks;
    const auto acceptable = [&](const RowsQpInfo& r) {
      return r.status == SolveStatus::kConverged ||
             (r.status == SolveStatus::kSolvedInaccurate && r.nearly_feasible);
    };
    const auto solved = [&](const RowsQpInfo& r) {
      return r.status == SolveStatus::kConverged || (!has_hard_rows && acceptable(r));
    };
    bool done = solved(rows);
    if constexpr (Ns > 0) {
      // The QP over [U; s]: soft rows' slacks priced ρ; hard rows' slacks fixed at 0 (`relax`:
      // free, priced high: the plan of least violation). Slacks start at 0 (decoupled_tail).
      constexpr int Nzs = Nz + Ns;
      bool soft_ran = false;
      // The largest slack of [from, to) in the soft solution.
      const auto largest_slack = [&](int from, int to) {
        Scalar largest = Scalar(0);
        for (int k = from; k < to; ++k) largest = w.soft_solution(Nz + k) > largest ? w.soft_solution(Nz + k) : largest;
        return largest;
      };
      // Whether a rows solve can still run on what the earlier ones left of the step's budget.
      const auto budget_left = [&]() { return iterations < row_budget; };
      const auto soft_solve = [&](bool relax) {
        rows_settings.max_iterations = row_budget - iterations;
        w.soft_linear.template head<Nz>() = w.linear;
        w.soft_lower.template head<Nz>() = w.lower;
        w.soft_upper.template head<Nz>() = w.upper;
        for (int k = 0; k < Ns; ++k) {
          w.soft_linear(Nz + k) = p.slack_price[k];
          w.soft_lower(Nz + k) = Scalar(0);
          w.soft_upper(Nz + k) = (relax || k < p.num_soft_slacks) ? p.slack_upper[k] : Scalar(0);
        }
        RowsQpData<Scalar, Nzs, Nc> soft_data{};
        soft_data.hessian = p.soft_hessian;
        soft_data.inverse_hessian = p.soft_hessian_inverse;
        soft_data.rows = p.soft_row_matrix;
        soft_data.inverse_hessian_rows = p.soft_row_inverse_hessian;
        soft_data.row_gram = p.soft_row_gram;
        soft_data.min_eigenvalue = p.soft_eigenvalue_min;
        soft_data.decoupled_tail = Ns;
        auto* const soft_solver = ::new (static_cast<void*>(&w.solvers.soft)) RowsQpWorkspace<Scalar, Nzs, Nc>;
        rows = SolveRowsQp<Scalar, Nzs, Nc>(soft_data, w.soft_linear.data(), w.soft_lower.data(), w.soft_upper.data(),
                                            w.row_lower_now.data(), w.row_upper_now.data(), rows_settings, *soft_solver,
                                            w.soft_solution.data());
        iterations += rows.iterations;
        done = solved(rows);
        soft_ran = true;
      };
      // The hard solve stopped because a soft row's multiplier passed its price
      // (row_multiplier_limit), or found no common point, or capped: soft rows give way. A hard
      // row's multiplier past its least-violation price: the hard rows are taken as not met
      // together, straight to the least-violation plan (which is the hard solve's plan when they
      // are, exact penalty).
      const bool hard_limited = rows.limited && !(p.row_price[rows.limited_row] < std::numeric_limits<Scalar>::infinity());
      rows_settings.row_multiplier_limit = nullptr;
      if (!done && !hard_limited && rows.status != SolveStatus::kInvalidInput && p.num_soft_slacks > 0 && budget_left()) {
        soft_solve(false);
      }
      // The hard rows have no common point with the box (with the soft rows relaxed): the plan of
      // least violation.
      if (!done && (rows.status == SolveStatus::kInfeasible || rows.status == SolveStatus::kSolvedInaccurate || hard_limited) &&
          Ns > p.num_soft_slacks && budget_left()) {
        soft_solve(true);
        done = acceptable(rows);
        // The least-violation plan; a hard row's slack above the rounding level says the hard
        // rows could not all be met (else the relaxed solve found them feasible after all).
        relaxed = done && largest_slack(p.num_soft_slacks, Ns) >
                              rows_settings.feasibility_tolerance *
                                  (Scalar(1) + w.soft_solution.template head<Nz>().template lpNorm<Eigen::Infinity>());
      }
      if (done && soft_ran) {
        w.solution = w.soft_solution.template head<Nz>();
        info.largest_slack = static_cast<double>(largest_slack(0, p.num_soft_slacks));
      }
    }
    info.row_iterations = iterations;
    if (done) {
      info.status = relaxed ? SolveStatus::kInfeasible : rows.status;
      info.newton_iterations = iterations;
      info.optimality = rows.optimality;
      info.path = relaxed ? StepPath::kRowsRelaxed : StepPath::kRows;
      detail::FinishStep(p, w, preview, thrust);
      return info;
    }
    // Infeasible hard rows, a cap or data the rows solver refuses: this sample's thrust is the
    // box-only solve's (below, on the same f), with the rows solver's status.
    take(linear_term_term);
    const SolveInfo solve = SolveBoxQp<Scalar, Nz>(data, w.linear, w.lower, w.upper, warm, settings, w.solver, w.solution,
                                                   MinimiserSeed<Scalar, Nz>());
    if (solve.status == SolveStatus::kInvalidInput) {
      detail::SafeThrust(p, w, thrust);
      info.status = SolveStatus::kInvalidInput;
      info.path = StepPath::kInvalidInput;
      return info;
    }
    finish(solve, StepPath::kRowsFallback);
    // A rows solve that ended solved-inaccurate beyond the accepted violation did not meet the rows.
    info.status = rows.status == SolveStatus::kSolvedInaccurate ? SolveStatus::kInfeasible : rows.status;
    info.newton_iterations += iterations;
    return info;
  }
  if (use_minimiser) {
    take(minimiser_term);
    const SolveInfo solve = SolveBoxQpFromMinimiser<Scalar, Nz>(data, w.unconstrained, w.lower, w.upper, warm,
                                                                settings, w.solver, w.solution);
    if (solve.status != SolveStatus::kInvalidInput) {
      finish(solve, StepPath::kMinimiser);
      return info;
    }
    // Ũ beyond the solver's input limit: form f.
  }
  take(linear_term_term);
  form_linear();
  // Ũ is −M f up to its error: the solver starts from it instead of spending a mat-vec on −M f,
  // but only when that error is small against the tolerance (its certificates use f itself, so a
  // poor seed costs iterations, never accuracy; a seed off by more than the tolerance sends
  // Phase 2's result into Phase 3).
  const MinimiserSeed<Scalar, Nz> seed =
      minimiser_term <= settings.tolerance ? MinimiserSeed<Scalar, Nz>(w.unconstrained) : MinimiserSeed<Scalar, Nz>();
  const SolveInfo solve =
      SolveBoxQp<Scalar, Nz>(data, w.linear, w.lower, w.upper, warm, settings, w.solver, w.solution, seed);
  if (solve.status == SolveStatus::kInvalidInput) {
    detail::SafeThrust(p, w, thrust);
    info.status = SolveStatus::kInvalidInput;
    info.path = StepPath::kInvalidInput;
    return info;
  }
  finish(solve, StepPath::kLinearTerm);
  return info;
}

}  // namespace detail

/// One controller sample (see the file comment for the contract).
template <typename Scalar, int Nx, int Nu, int Np, int N, int Nd, int Nc, int Ns, int Nb>
[[nodiscard]] StepInfo MpcStep(const MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>& p,
                               const typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>::StateVector& x_measured,
                               const typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>::StateVector& x_reference,
                               const typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>::PreviewMatrix& preview,
                               typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>::Workspace& w,
                               typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>::InputVector& thrust) noexcept {
  return detail::MpcStepImpl(p, x_measured, x_reference, preview, w, thrust,
                             static_cast<const Eigen::Matrix<Scalar, Nd == 0 ? 1 : Nd, 1>*>(nullptr));
}

/// An offset-free controller's sample (Nd > 0) on an outside estimate of its state and of its
/// disturbance states (the augmented estimator of estimated_step.hpp): the built-in observer
/// does not run; x_estimate and the disturbance estimate are checked like x_measured
/// (kInvalidInput beyond kSignalLimit or non-finite). Otherwise the contract of MpcStep().
template <typename Scalar, int Nx, int Nu, int Np, int N, int Nd, int Nc, int Ns, int Nb>
[[nodiscard]] StepInfo MpcStepWithEstimate(const MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>& p,
                                           const typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>::StateVector& x_estimate,
                                           const Eigen::Matrix<Scalar, Nd, 1>& disturbance_estimate,
                                           const typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>::StateVector& x_reference,
                                           const typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>::PreviewMatrix& preview,
                                           typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>::Workspace& w,
                                           typename MpcProblem<Scalar, Nx, Nu, Np, N, Nd, Nc, Ns, Nb>::InputVector& thrust) noexcept {
  static_assert(Nd > 0, "MpcStepWithEstimate: for offset-free controllers (Nd > 0); use MpcStep");
  return detail::MpcStepImpl(p, x_estimate, x_reference, preview, w, thrust, &disturbance_estimate);
}

}  // namespace holdfast::runtime
