#pragma once
/// @file
/// The types of the onboard box-QP solver (box_qp.hpp): the offline data, the settings, the
/// optional starting information and the caller-owned workspace.
///
/// Memory layout: every array in a workspace is a 64-byte aligned member of fixed size, and the
/// Eigen vectors in it are `Eigen::DontAlign`, so sizeof and offsets are the same whatever Eigen's
/// vectorisation or alignment settings (-mavx, -mavx512f, EIGEN_DONT_VECTORIZE, …) a translation
/// unit is compiled with: a library and a firmware file built with different flags agree. No
/// fixed-size Eigen object in the solver exceeds Nz elements, so Eigen's stack-allocation limit
/// (EIGEN_STACK_ALLOCATION_LIMIT, 128 KiB) never applies, whatever Nz.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

#include <Eigen/Core>

#if defined(__FAST_MATH__) || defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__
// The solver's guards against corrupt data test for NaN and infinity (e.g. abs(x) <= max(),
// written so that NaN fails); -ffast-math / -ffinite-math-only let the compiler assume there are
// none and delete those tests, so a corrupt input could reach the actuators.
#error "holdfast runtime: do not compile with -ffast-math or -ffinite-math-only (they remove the NaN/Inf guards). Fix: drop the flag for the files that include holdfast/runtime (e.g. -fno-fast-math, or -fno-finite-math-only after it)."
#endif

namespace holdfast::runtime {

/// Unaligned fixed-size vector: the member type of every workspace (layout independent of the
/// vectorisation flags, see the file comment).
template <typename Scalar, int Size>
using WorkVector = Eigen::Matrix<Scalar, Size, 1, Eigen::ColMajor | Eigen::DontAlign>;

/// The offline part of the QP: views over caller-owned (typically constexpr) arrays, not copies.
/// Both matrices are symmetric, so row- or column-major storage gives the same map.
template <typename Scalar, int Nz>
struct BoxQpData {
  using MatrixMap = Eigen::Map<const Eigen::Matrix<Scalar, Nz, Nz>>;
  MatrixMap hessian;          ///< H (Nz×Nz), symmetric positive definite
  MatrixMap inverse_hessian;  ///< M ≈ H⁻¹ (Nz×Nz); only H and f define the QP and its certificate
  /// μ: a lower bound on λ_min(H), > 0. The error bound is rigorous only if μ ≤ λ_min(H) of the
  /// stored H, so round the computed eigenvalue down (the generator does, outwards in Scalar).
  Scalar min_eigenvalue;
  Scalar max_eigenvalue;  ///< L: an upper bound on λ_max(H), ≥ μ
  Scalar gradient_step;   ///< 1/L, the fast-gradient step
  Scalar momentum;        ///< (√L − √μ)/(√L + √μ), the constant fast-gradient momentum, in [0, 1)
  /// ‖H‖∞ = max_i Σ_j |H_ij| (an upper bound), for the rounding term of the certificate in double
  /// (box_qp.hpp, "The certificate"); 0 drops that term (then the bound is rigorous only up to
  /// the rounding of the gradient).
  Scalar hessian_norm = Scalar(0);
};

/// Builds BoxQpData from raw arrays of Nz·Nz values, the eigenvalue bounds and ‖H‖∞ (computes the
/// step and momentum). The arrays must outlive the returned view. Pass hessian_norm = 0 only to
/// give up the rounding term on purpose (it is unused in float).
template <typename Scalar, int Nz>
[[nodiscard]] BoxQpData<Scalar, Nz> MakeBoxQpData(const Scalar* hessian, const Scalar* inverse_hessian,
                                                  Scalar min_eigenvalue, Scalar max_eigenvalue,
                                                  Scalar hessian_norm) noexcept {
  using std::sqrt;
  using MatrixMap = typename BoxQpData<Scalar, Nz>::MatrixMap;
  const Scalar sqrt_l = sqrt(max_eigenvalue);
  const Scalar sqrt_mu = sqrt(min_eigenvalue);
  return BoxQpData<Scalar, Nz>{MatrixMap(hessian),
                               MatrixMap(inverse_hessian),
                               min_eigenvalue,
                               max_eigenvalue,
                               Scalar(1) / max_eigenvalue,
                               (sqrt_l - sqrt_mu) / (sqrt_l + sqrt_mu),
                               hessian_norm};
}

/// Default termination tolerance on the error bound [input units]: 1e-6 in double. In float the
/// bound is an estimate (the rounding of g is left out, docs/solver.md §6) and the rounding of g
/// alone keeps it at 0.1–0.2 N on the thesis instances although the actual error is ≤ 4e-2 N, so
/// the float default is 0.3.
template <typename Scalar>
constexpr Scalar DefaultBoxQpTolerance() noexcept {
  return sizeof(Scalar) >= sizeof(double) ? Scalar(1e-6) : Scalar(3e-1);
}

/// Solver settings. The worst case for given caps is docs/solver.md §5's formula.
template <typename Scalar>
struct BoxQpSettings {
  /// Stop when the certified bound on ‖U − U*‖₂ is at most this [input units]; > 0.
  Scalar tolerance = DefaultBoxQpTolerance<Scalar>();
  /// Cap on the iterations of the dual active set (Phase 2), ≥ 0; 0 skips Phase 2. One iteration
  /// adds or drops one bound (also while building the warm start's set): ≤ 2·Nz² multiply-adds
  /// for an add, ≤ 9.5·Nz² for a drop, and there are never more drops than adds. The thesis
  /// recovery QPs need ≤ 61. The face solves (warm start, after a cap, in Phase 3) and the
  /// refinements are bounded on their own and do not use this budget.
  int max_newton_iterations = 80;
  /// Cap on fast-gradient iterations (Phase 3, one Nz×Nz mat-vec each), ≥ 0.
  int max_gradient_iterations = 300;
  /// Fast-gradient iterations between two Newton attempts (solves of the face the gradient
  /// iterate has identified), ≥ 1.
  int newton_attempt_period = 100;
  /// Face solves per Newton attempt — after a Phase 2 cap, and in Phase 3 — each correcting the
  /// face from the last one's projection, ≥ 1. One costs ≤ (Nz/2)³/3 multiply-adds for its
  /// factorisation plus ≈ 3 Nz×Nz mat-vecs (docs/solver.md §5).
  int newton_attempt_solves = 3;
  /// Newton corrections U ← U − M v after Phase 1 when the bound misses the tolerance, ≥ 0.
  int max_refinements = 1;
  /// Inputs (f, lb, ub, warm start, minimiser) with a magnitude above this are rejected as
  /// kInvalidInput; > 0. Bounds must therefore be finite: use a large finite value for "unbounded".
  Scalar input_limit = Scalar(1e10);
  /// Hot start across solves: when the previous solve with this workspace ended in Phase 2b on
  /// the same M (by address), start Phase 2b from the longest leading part of its working set
  /// whose multipliers have the right sign for this QP and whose bounds the warm start, if one is
  /// given, holds at the same side; its factors are still in the workspace
  /// (detail/box_qp_active_set.hpp, docs/solver.md §4a). For a sequence of QPs with one H, such as
  /// an MPC controller's samples. The test costs ≈ a² multiply-adds (a = that set's size, less
  /// than a mat-vec); the result is certified the same way either way. Off by default: the solve
  /// then depends on its arguments only. After changing H and M in place, call ForgetHotStart().
  bool hot_start = false;
};

namespace detail {
/// Contiguous fixed-size vector of Scalar: a Matrix (aligned or not), a Map or a contiguous block.
template <typename Derived, typename Scalar, int Size>
constexpr bool kIsContiguousVector =
    std::is_same_v<typename Derived::Scalar, Scalar> && Derived::SizeAtCompileTime == Size &&
    (Derived::RowsAtCompileTime == 1 || Derived::ColsAtCompileTime == 1) &&
    (static_cast<unsigned>(Derived::Flags) & Eigen::DirectAccessBit) != 0 && Derived::InnerStrideAtCompileTime == 1;
}  // namespace detail

/// A guess of U* for the warm start (only its active set is used), or none (a cold start).
/// Constructed explicitly from a contiguous vector of Nz values, so it cannot be swapped with a
/// MinimiserSeed by accident.
template <typename Scalar, int Nz>
class WarmStart {
 public:
  constexpr WarmStart() noexcept = default;
  constexpr WarmStart(std::nullptr_t) noexcept {}  // NOLINT: nullptr means "cold"
  /// Nz values at `values`, or a cold start for nullptr.
  explicit constexpr WarmStart(const Scalar* values) noexcept : values_(values) {}
  template <typename Derived>
  explicit WarmStart(const Eigen::MatrixBase<Derived>& guess) noexcept : values_(guess.derived().data()) {
    static_assert(detail::kIsContiguousVector<Derived, Scalar, Nz>,
                  "WarmStart: pass a contiguous vector of Nz Scalars (a Matrix, a Map or a contiguous block)");
  }
  [[nodiscard]] const Scalar* values() const noexcept { return values_; }

 private:
  const Scalar* values_ = nullptr;
};

/// The caller's value of the unconstrained minimiser −M f (e.g. a generated controller's
/// K z + k0), or none. SolveBoxQp only starts from it (every certificate uses f itself).
template <typename Scalar, int Nz>
class MinimiserSeed {
 public:
  constexpr MinimiserSeed() noexcept = default;
  constexpr MinimiserSeed(std::nullptr_t) noexcept {}  // NOLINT: nullptr means "none"
  /// Nz values at `values`, or none for nullptr.
  explicit constexpr MinimiserSeed(const Scalar* values) noexcept : values_(values) {}
  template <typename Derived>
  explicit MinimiserSeed(const Eigen::MatrixBase<Derived>& minimiser) noexcept : values_(minimiser.derived().data()) {
    static_assert(detail::kIsContiguousVector<Derived, Scalar, Nz>,
                  "MinimiserSeed: pass a contiguous vector of Nz Scalars (a Matrix, a Map or a contiguous block)");
  }
  [[nodiscard]] const Scalar* values() const noexcept { return values_; }

 private:
  const Scalar* values_ = nullptr;
};

/// Which side of its box a variable is on. One convention everywhere in the solver: the
/// gradient (= multiplier) g_i of a variable held at its bound has the sign −side, i.e. g_i ≥ 0
/// at lb and ≤ 0 at ub; a fixed variable (lb = ub) has no sign condition.
enum : std::int8_t { kAtLower = -1, kFree = 0, kAtUpper = 1 };

/// Caller-owned scratch memory for one solver (one per concurrent solve; static memory on a
/// microcontroller): three Nz×Nz matrices and 23 vectors, sizeof = BoxQpWorkspaceBytes(Nz,
/// sizeof(Scalar)) (98 560 B for Nz = 60 in double, 49 472 B in float, 1.4 MB for Nz = 240 in double).
/// Nothing in it needs initialising; the only state that persists between solves is the working
/// set and its factors that BoxQpSettings::hot_start uses (hot_set_valid, hot_set_key).
template <typename Scalar, int Nz>
struct BoxQpWorkspace {
  static_assert(Nz >= 1, "BoxQpWorkspace: Nz must be positive");
  using Vector = WorkVector<Scalar, Nz>;
  using MatrixView = Eigen::Map<Eigen::Matrix<Scalar, Nz, Nz>, Eigen::Aligned64>;
  using ConstMatrixView = Eigen::Map<const Eigen::Matrix<Scalar, Nz, Nz>, Eigen::Aligned64>;

  // The dual active set's factors (leading num_active columns in use): R row-major (its drops
  // rotate rows), P and T column-major.
  alignas(64) Scalar factor_storage[Nz * Nz];          // R with RᵀR = M_AA; also the face solve's L (column-major)
  alignas(64) Scalar basis_storage[Nz * Nz];           // P = M_{:,A} R⁻¹
  alignas(64) Scalar inverse_factor_storage[Nz * Nz];  // T = R⁻¹ (upper triangular, exact zeros below)
  using RowMajorView = Eigen::Map<Eigen::Matrix<Scalar, Nz, Nz, Nz == 1 ? Eigen::ColMajor : Eigen::RowMajor>, Eigen::Aligned64>;
  RowMajorView factor_rows() noexcept { return RowMajorView(factor_storage); }  // R (dual active set)
  MatrixView factor() noexcept { return MatrixView(factor_storage); }  // the face solve's one-shot L
  MatrixView basis() noexcept { return MatrixView(basis_storage); }
  MatrixView inverse_factor() noexcept { return MatrixView(inverse_factor_storage); }
  ConstMatrixView factor() const noexcept { return ConstMatrixView(factor_storage); }
  ConstMatrixView basis() const noexcept { return ConstMatrixView(basis_storage); }
  ConstMatrixView inverse_factor() const noexcept { return ConstMatrixView(inverse_factor_storage); }

  alignas(64) Vector unconstrained;      // U_unc = −M f, or the caller's minimiser
  alignas(64) Vector linear;             // f = −H·U_unc, formed for Phase 3 when the QP is given by U_unc
  alignas(64) Vector face_solution;      // the current point of Phases 1–2 (and of a face solve)
  alignas(64) Vector face_gradient;      // its gradient (the multipliers on the active set)
  alignas(64) Vector residual;           // projected gradient v
  alignas(64) Vector residual_product;   // M v (valid when residual_product_valid)
  alignas(64) Vector difference;         // U − U_unc, for the gradient H(U − U_unc) in minimiser mode
  alignas(64) Vector score;              // Phase 2: dual gain of every candidate bound
  alignas(64) Vector best;               // feasible point with the smallest certified bound
  alignas(64) Vector iterate;            // fast gradient: x_k
  alignas(64) Vector previous;           // x_{k−1}
  alignas(64) Vector extrapolated;       // y_k
  alignas(64) Vector hess_iterate;       // H x_k
  alignas(64) Vector hess_previous;      // H x_{k−1}
  alignas(64) Vector hess_extrapolated;  // H y_k
  alignas(64) Vector gradient;           // H y_k + f, then H x_k + f
  alignas(64) Vector multipliers;        // w_A = g_A, in active-set order; the face solve's right-hand side
  alignas(64) Vector multiplier_sign;    // per active position: −side (+1 at lb, −1 at ub), 0 if fixed
  alignas(64) Vector row;                // R⁻ᵀ M_{A,j}
  alignas(64) Vector direction;          // M_AA⁻¹ M_{A,j}
  alignas(64) Vector step;               // M_{:,j} − M_{:,A} M_AA⁻¹ M_{A,j}
  alignas(64) Vector violation_floor;    // bound violations treated as rounding (16 ε (1 + |bound|)); ∞: not a candidate
  alignas(64) Vector schur_diagonal;     // M_jj − ‖P_{j,:}‖²: the Schur complement of every candidate j
  alignas(64) int active_index[Nz];      // A, in factor order (also the face solve's index list)
  alignas(64) std::int8_t side[Nz];      // kAtLower, kFree or kAtUpper per variable
  alignas(64) int num_active = 0;      // |A|
  bool residual_product_valid = false;  // residual_product holds M·residual
  Scalar best_bound = Scalar(0);        // the certified bound of `best`
  // Hot start: the factors, active_index, num_active and side describe the working set the last
  // solve's Phase 2b certified, for the M at hot_set_key (compared by address, never read).
  bool hot_set_valid = false;
  const void* hot_set_key = nullptr;
};

/// Forgets the working set a hot start would use (BoxQpSettings::hot_start): the next solve with
/// this workspace starts cold. Call it after changing H and M in place.
template <typename Scalar, int Nz>
void ForgetHotStart(BoxQpWorkspace<Scalar, Nz>& workspace) noexcept {
  workspace.hot_set_valid = false;
  workspace.hot_set_key = nullptr;
}

/// sizeof(BoxQpWorkspace<Scalar, Nz>) for scalar_bytes = sizeof(Scalar) (4 or 8), on every target
/// and with any Eigen flags (asserted below and by every generated controller).
constexpr std::size_t BoxQpWorkspaceBytes(int nz, std::size_t scalar_bytes) noexcept {
  const auto padded = [](std::size_t bytes) { return (bytes + 63) / 64 * 64; };
  const auto n = static_cast<std::size_t>(nz);
  return 3 * padded(n * n * scalar_bytes) + 23 * padded(n * scalar_bytes) + padded(4 * n) + padded(n) + 64;
}
static_assert(sizeof(BoxQpWorkspace<double, 60>) == BoxQpWorkspaceBytes(60, sizeof(double)));
static_assert(sizeof(BoxQpWorkspace<float, 7>) == BoxQpWorkspaceBytes(7, sizeof(float)));

}  // namespace holdfast::runtime
