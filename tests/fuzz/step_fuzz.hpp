#pragma once
// One fuzz case for a generated controller's step: bytes → state, reference, preview, and the
// caller-writable memory of the workspace (a possibly corrupted warm start, a possibly absurd
// previous thrust); the step's contract is checked (runtime/include/holdfast/runtime/mpc_step.hpp,
// docs/reliability.md §1):
//   - no crash; thrust finite and within the absolute bounds;
//   - with a rate limit, |thrust − F[k−1]| ≤ Δ for F[k−1] the sanitised previous thrust (non-finite
//     → trim, clamped into the absolute bounds);
//   - status kInvalidInput (and path kInvalidInput) exactly when a state, reference or preview
//     entry is non-finite or above kSignalLimit in magnitude; never because of the workspace;
//   - a converged step's bound is within the tolerance (on a constrained controller's rows paths,
//     where it is the rows solver's estimate, recorded instead), a capped one's is finite.
// A constrained controller (kNumRows > 0, docs/spec.md [[constraints]]) must also satisfy, on
// every valid input (CheckRows below):
//   - its path is unconstrained, rows, rows_fallback or rows_relaxed (never a box-only path);
//     rows ⇒ converged or solved_inaccurate; rows_relaxed ⇒ infeasible (and the controller has
//     hard rows); rows_fallback ⇒ infeasible or max_iterations; infeasible ⇒ relaxed or fallback;
//   - the returned thrust is the first stage of the plan left in Workspace::solution (F_trim + U_0
//     clamped to the bounds), the plan is finite and within the QP's box, the largest slack is
//     finite, ≥ 0 and 0 off the rows paths;
//   - on the unconstrained path and on rows + converged the plan's predicted rows hold:
//     G U + o(z) within [row_lower − tol, row_upper + tol] for every hard row, and within the
//     bounds widened by StepInfo::largest_slack for every soft row, with o(z) recomputed here
//     from the problem's row_offset and row_parameter_map on z = [x − x_p; x_ref − x_p; preview]
//     (not the step's own w.row_lower_now/row_upper_now, which are checked against it as well);
//     tol = kRowTolerance · (1 + Σ|G_rk U_k| + |o_r| + Σ|map_rq z_q| + |bound|), relative,
//     1e-7 in double and 1e-3 in float.
//   Counted, not checked (CaseOutcome::infeasible_unreported, a finding with its reproducer in
//   step_fuzz_test.cpp): a hard row that no plan within the box can meet (the range of g_rᵀU over
//   the box misses its bounds by more than the tolerance) with a status other than infeasible or
//   max_iterations (docs/solver.md §9b: the plan of least violation, status infeasible).
// Shared by the libFuzzer target (clang) and the seeded random driver (any compiler).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>

#include "holdfast/runtime/mpc_step.hpp"

namespace holdfast::fuzz {

/// Reads doubles from the byte stream: each entry takes one selector byte, which picks a special
/// value (NaN, ±Inf, ±1e300, a denormal, a huge pose, ±kSignalLimit at the edge), a value of the
/// operating regime or near station, or reads 8 raw bytes.
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  double Next() {
    const std::uint8_t selector = Byte();
    switch (selector % 16) {
      case 0: return std::numeric_limits<double>::quiet_NaN();
      case 1: return (selector & 0x10) ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity();
      case 2: return (selector & 0x10) ? 1e300 : -1e300;
      case 3: return (selector & 0x10) ? 4.9e-324 : -2.2e-308;  // denormals
      case 4: return (selector & 0x10) ? 9.9e5 : -9.9e5;          // huge but valid pose
      case 5: return (selector & 0x10) ? runtime::kSignalLimit : -runtime::kSignalLimit;  // at the edge: valid
      case 6: return (selector & 0x10) ? std::nextafter(runtime::kSignalLimit, 2e6) : -std::nextafter(runtime::kSignalLimit, 2e6);
      case 7: case 8: {  // the operating regime
        const double unit = static_cast<double>(Byte()) / 255.0 - 0.5;
        return unit * ((selector & 0x10) ? 0.2 : 2.0);
      }
      case 9: {  // near station
        const double unit = static_cast<double>(Byte()) / 255.0 - 0.5;
        return unit * ((selector & 0x10) ? 2e-4 : 2e-3);
      }
      default: {
        std::uint64_t bits = 0;
        for (int k = 0; k < 8; ++k) bits |= static_cast<std::uint64_t>(Byte()) << (8 * k);
        double value;
        std::memcpy(&value, &bits, sizeof value);
        return value;
      }
    }
  }

 private:
  std::uint8_t Byte() { return position_ < size_ ? data_[position_++] : 0; }
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t position_ = 0;
};

inline bool ValidSignal(double v) { return v >= -runtime::kSignalLimit && v <= runtime::kSignalLimit; }

/// What one case did, for the driver's path statistics.
struct CaseOutcome {
  bool ok = true;
  runtime::StepPath path = runtime::StepPath::kInvalidInput;
  runtime::SolveStatus status = runtime::SolveStatus::kInvalidInput;
  // Constrained controllers only (CheckRows): whether the plan's rows were checked (unconstrained
  // path, rows + converged), the largest row violation there over its tolerance (≤ 1 passes), the
  // same on rows + solved_inaccurate (reported, not checked: the rows solver says the clamped plan
  // violates a row), and the step's largest slack.
  bool rows_checked = false;
  double row_ratio = 0.0;
  double inaccurate_row_ratio = 0.0;
  double largest_slack = 0.0;
  double optimality = 0.0;  ///< StepInfo::optimality
  bool solver_rejected = false;  ///< kInvalidInput on signals within kSignalLimit: f beyond the solver's input limit
  /// A hard row that no plan within the box can meet (proved row by row, beyond the tolerance),
  /// yet the step's status is neither infeasible nor max_iterations (docs/solver.md §9b, step 4:
  /// then the plan of least violation, status infeasible). Not part of `ok`: a finding the
  /// drivers count (see step_fuzz_test.cpp), with its reproducer.
  bool infeasible_unreported = false;
  bool infeasible_proved = false;  ///< some hard row provably cannot be met (the case above or not)
};

/// The caps of `problem` starved (1 active-set and 3 gradient iterations; a constrained controller
/// also 1 rows-solver iteration), so that the capped paths are fuzzed too.
template <typename Problem>
void Starve(Problem& problem) {
  problem.max_newton_iterations = 1;
  problem.max_gradient_iterations = 3;
  if constexpr (Problem::kNumRows > 0) problem.max_row_iterations = 1;
}

/// Relative tolerance of the predicted rows' check (see the file comment).
template <typename Scalar>
inline constexpr double kRowTolerance = sizeof(Scalar) >= sizeof(double) ? 1e-7 : 1e-3;

/// Prints a case's inputs in full (17 significant digits: they read back exactly), for a reproducer.
template <typename Problem>
void PrintCase(const typename Problem::StateVector& x, const typename Problem::StateVector& reference,
               const typename Problem::PreviewMatrix& preview, bool warm_started) {
  const auto print = [](const char* name, const auto& v) {
    std::fprintf(stderr, "fuzz:   %s = {", name);
    for (Eigen::Index i = 0; i < v.size(); ++i) std::fprintf(stderr, "%s%.17g", i > 0 ? ", " : "", static_cast<double>(v.data()[i]));
    std::fprintf(stderr, "}\n");
  };
  print("x", x);
  print("reference", reference);
  print("preview (column-major, channel fastest)", preview);
  std::fprintf(stderr, "fuzz:   warm start %s\n", warm_started ? "present (the workspace of the previous case)" : "absent");
}

/// The constrained step's part of the contract (the file comment) on a valid case; prints why not.
template <typename Problem>
void CheckRows(const Problem& p, const typename Problem::StateVector& x, const typename Problem::StateVector& reference,
               const typename Problem::PreviewMatrix& preview, const typename Problem::Workspace& w,
               const runtime::StepInfo& info, const typename Problem::InputVector& thrust, CaseOutcome& outcome) {
  using runtime::SolveStatus;
  using runtime::StepPath;
  using Scalar = typename Problem::Scalar;
  constexpr int Nx = Problem::kNumStates, Nu = Problem::kNumInputs, Np = Problem::kNumPreviewed, N = Problem::kHorizon;
  constexpr int Nd = Problem::kNumEstimated, Nz = Problem::kNumDecisionVariables, Nc = Problem::kNumRows;
  constexpr int Ns = Problem::kNumSlacks, Nq = Problem::kNumParameters;
  constexpr double kRel = kRowTolerance<Scalar>;
  constexpr double kEps = std::numeric_limits<Scalar>::epsilon();
  bool& ok = outcome.ok;
  const StepPath path = info.path;
  const SolveStatus status = info.status;
  const bool has_hard_slacks = Ns > p.num_soft_slacks;

  // The path and the status agree.
  bool consistent = false;
  switch (path) {
    case StepPath::kUnconstrained: consistent = status == SolveStatus::kConverged; break;
    case StepPath::kRows: consistent = status == SolveStatus::kConverged || status == SolveStatus::kSolvedInaccurate; break;
    case StepPath::kRowsRelaxed: consistent = status == SolveStatus::kInfeasible && has_hard_slacks; break;
    case StepPath::kRowsFallback:
      consistent = status == SolveStatus::kInfeasible || status == SolveStatus::kMaxIterations;
      break;
    default: consistent = false; break;  // a box-only path on a constrained controller
  }
  if (!consistent) {
    std::fprintf(stderr, "fuzz: constrained step with path %s and status %s\n", runtime::ToString(path), runtime::ToString(status));
    ok = false;
  }

  // The plan: finite, within the QP's box; the thrust is its first stage.
  for (int i = 0; i < Nz; ++i) {
    const double u = static_cast<double>(w.solution(i));
    const double low = static_cast<double>(w.lower(i)), high = static_cast<double>(w.upper(i));
    const double slack = kRel * (1.0 + std::fabs(low) + std::fabs(high));
    if (!std::isfinite(u) || u < low - slack || u > high + slack) {
      std::fprintf(stderr, "fuzz: path %s: plan entry U_%d = %.17g outside the box [%g, %g]\n", runtime::ToString(path), i, u, low, high);
      ok = false;
    }
  }
  for (int i = 0; i < Nu; ++i) {
    const double trim = static_cast<double>(p.trim_input[i]);
    const double stage = trim + static_cast<double>(w.solution(i));
    // F_trim + U_0 within stage 0's box (the rate limit's, the run-time bounds') and the spec's.
    const double low = std::max(static_cast<double>(p.input_lower[i]), trim + static_cast<double>(w.lower(i)));
    const double high = std::min(static_cast<double>(p.input_upper[i]), trim + static_cast<double>(w.upper(i)));
    const double expected = std::min(high, std::max(low, stage));
    const double u = static_cast<double>(thrust(i));
    if (!(std::fabs(u - expected) <= 8.0 * kEps * (1.0 + std::fabs(trim) + std::fabs(stage)))) {
      std::fprintf(stderr, "fuzz: path %s: thrust %d = %.17g is not the plan's first stage F_trim + U_%d = %.17g\n",
                   runtime::ToString(path), i, u, i, expected);
      ok = false;
    }
  }
  outcome.largest_slack = info.largest_slack;
  const bool slack_path = path == StepPath::kRows || path == StepPath::kRowsRelaxed;
  if (!std::isfinite(info.largest_slack) || info.largest_slack < 0.0 || (!slack_path && info.largest_slack != 0.0)) {
    std::fprintf(stderr, "fuzz: path %s with largest slack %g\n", runtime::ToString(path), info.largest_slack);
    ok = false;
  }

  // z as the step forms it, in double: [x − x_p; x_ref − x_p; vec(preview); d̂] (an offset-free
  // controller's x̂ − x_p from its observer).
  double z[Nq];
  for (int i = 0; i < Nx; ++i) {
    const double x_p = static_cast<double>(p.operating_state[i]);
    if constexpr (Nd > 0) {
      z[i] = static_cast<double>(w.state_estimate(i));
    } else {
      z[i] = static_cast<double>(x(i)) - x_p;
    }
    z[Nx + i] = static_cast<double>(reference(i)) - x_p;
  }
  for (int k = 0; k < Np * N; ++k) z[2 * Nx + k] = static_cast<double>(preview.data()[k]);
  if constexpr (Nd > 0) {
    for (int k = 0; k < Nd; ++k) z[2 * Nx + Np * N + k] = static_cast<double>(w.disturbance_estimate(k));
  }
  // o(z) per row, with the size of its terms (for the tolerance).
  double offsets[Nc], offset_sizes[Nc];
  for (int r = 0; r < Nc; ++r) {
    double offset = static_cast<double>(p.row_offset[r]), size = std::fabs(offset);
    for (int q = 0; q < Nq; ++q) {
      const double term = static_cast<double>(p.row_parameter_map[static_cast<std::ptrdiff_t>(r) * Nq + q]) * z[q];
      offset += term;
      size += std::fabs(term);
    }
    offsets[r] = offset;
    offset_sizes[r] = size;
  }
  const auto row_tolerance = [&](int r, double terms_size) {
    const double lower = static_cast<double>(p.row_lower[r]), upper = static_cast<double>(p.row_upper[r]);
    return kRel * (1.0 + terms_size + offset_sizes[r] + (std::isfinite(lower) ? std::fabs(lower) : 0.0) +
                   (std::isfinite(upper) ? std::fabs(upper) : 0.0));
  };
  const auto is_soft = [&](int r) { return p.row_price != nullptr && std::isfinite(static_cast<double>(p.row_price[r])); };
  // Soft rows' slacks: when a soft row gave way (largest_slack > 0) the soft QP ran this step and
  // its [U; s] is in the workspace; then each row is checked with its own slack.
  const bool with_slacks = info.largest_slack > 0.0;
  const bool check = path == StepPath::kUnconstrained || (path == StepPath::kRows && status == SolveStatus::kConverged);
  const bool inaccurate = path == StepPath::kRows && status == SolveStatus::kSolvedInaccurate;
  if constexpr (Ns > 0) {
    if (with_slacks) {
      for (int i = 0; i < Nz; ++i) {
        if (!(w.soft_solution(i) == w.solution(i))) {
          std::fprintf(stderr, "fuzz: path %s: a soft row gave way but the plan is not the soft QP's U\n", runtime::ToString(path));
          ok = false;
          break;
        }
      }
    }
  }
  double worst = 0.0;
  int worst_row = -1;
  for (int r = 0; r < Nc; ++r) {
    double gu = 0.0, gu_size = 0.0;
    for (int k = 0; k < Nz; ++k) {
      const double term = static_cast<double>(p.row_matrix[static_cast<std::ptrdiff_t>(r) * Nz + k]) * static_cast<double>(w.solution(k));
      gu += term;
      gu_size += std::fabs(term);
    }
    const double offset = offsets[r];
    const double lower = static_cast<double>(p.row_lower[r]), upper = static_cast<double>(p.row_upper[r]);
    const double tolerance = row_tolerance(r, gu_size);
    // The step's own bounds in U, row_lower − o(z) and row_upper − o(z), against these.
    const auto same_bound = [&](double mine, double its) {
      return std::isfinite(mine) ? std::fabs(mine - its) <= tolerance : mine == its;
    };
    const double lower_now = std::isfinite(lower) ? lower - offset : lower;
    const double upper_now = std::isfinite(upper) ? upper - offset : upper;
    if (!same_bound(lower_now, static_cast<double>(w.row_lower_now(r))) || !same_bound(upper_now, static_cast<double>(w.row_upper_now(r)))) {
      std::fprintf(stderr, "fuzz: row %d: the step's bounds in U [%.17g, %.17g], recomputed [%.17g, %.17g]\n", r,
                   static_cast<double>(w.row_lower_now(r)), static_cast<double>(w.row_upper_now(r)), lower_now, upper_now);
      ok = false;
    }
    if (!check && !inaccurate) continue;
    double value = gu + offset;
    if constexpr (Ns > 0) {
      if (is_soft(r) && with_slacks) {  // G_s [U; s]: the row's slack enters with ±1
        for (int k = 0; k < Ns; ++k) {
          value += static_cast<double>(p.soft_row_matrix[static_cast<std::ptrdiff_t>(r) * (Nz + Ns) + Nz + k]) *
                   static_cast<double>(w.soft_solution(Nz + k));
        }
      }
    }
    // −inf for an absent bound; a non-finite row value (impossible for a finite plan) fails.
    const double violation = std::isfinite(value) ? std::max({0.0, lower - value, value - upper}) : HUGE_VAL;
    const double ratio = std::isnan(violation / tolerance) ? HUGE_VAL : violation / tolerance;
    if (ratio > worst) {
      worst = ratio;
      worst_row = r;
    }
  }
  // Infeasible hard rows, proved row by row: the range of g_rᵀU over the box [lb, ub] misses the
  // row's bounds by more than the tolerance. Then the step's status must be infeasible (rows_relaxed,
  // or rows_fallback when even the relaxed plan cannot be found) or max_iterations (rows_fallback).
  for (int r = 0; r < Nc; ++r) {
    if (is_soft(r)) continue;
    double low = 0.0, high = 0.0, size = 0.0;
    for (int k = 0; k < Nz; ++k) {
      const double g = static_cast<double>(p.row_matrix[static_cast<std::ptrdiff_t>(r) * Nz + k]);
      const double a = g * static_cast<double>(w.lower(k)), b = g * static_cast<double>(w.upper(k));
      low += std::min(a, b);
      high += std::max(a, b);
      size += std::max(std::fabs(a), std::fabs(b));
    }
    const double lower = static_cast<double>(p.row_lower[r]), upper = static_cast<double>(p.row_upper[r]);
    const double tolerance = row_tolerance(r, size);
    if (high + offsets[r] < lower - tolerance || low + offsets[r] > upper + tolerance) {
      outcome.infeasible_proved = true;
      if (status != SolveStatus::kInfeasible && status != SolveStatus::kMaxIterations) outcome.infeasible_unreported = true;
      break;
    }
  }
  if (check) {
    outcome.rows_checked = true;
    outcome.row_ratio = worst;
    if (!(worst <= 1.0)) {
      std::fprintf(stderr, "fuzz: path %s, status %s: predicted row %d violated by %g of its tolerance (largest slack %g)\n",
                   runtime::ToString(path), runtime::ToString(status), worst_row, worst, info.largest_slack);
      ok = false;
    }
  } else if (inaccurate) {
    outcome.inaccurate_row_ratio = worst;
  }
}

/// The step's signals of one case (what a reproducer needs besides the workspace).
template <typename Problem>
struct CaseSignals {
  typename Problem::StateVector x, reference;
  typename Problem::PreviewMatrix preview;
};

template <typename Problem>
CaseOutcome CheckSignals(const Problem& problem, const CaseSignals<Problem>& signals, typename Problem::Workspace& workspace);

/// Runs one case on `problem` (a generated controller's, or a copy with other caps) with the
/// entries in the order state, reference, preview, warm start, previous thrust; returns whether
/// the contract held (after printing why not) and the path and status. `signals`, when given,
/// receives the case's state, reference and preview (for a reproducer).
template <typename Problem>
CaseOutcome CheckStep(const Problem& problem, const std::uint8_t* data, std::size_t size,
                      typename Problem::Workspace& workspace, CaseSignals<Problem>* signals = nullptr) {
  using Scalar = typename Problem::Scalar;
  const Problem& p = problem;
  ByteReader in(data, size);
  CaseSignals<Problem> read;
  // States and references are drawn around the operating point (near station means near x_p; a
  // lagged model's delivered thrusts sit at the trim there).
  auto fill = [&](auto& v, bool around_operating_point) {
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      const double offset = around_operating_point ? static_cast<double>(p.operating_state[i]) : 0.0;
      v(i) = static_cast<Scalar>(in.Next() + offset);
    }
  };
  fill(read.x, true);
  fill(read.reference, true);
  fill(read.preview, false);
  if (signals != nullptr) *signals = read;
  // The caller-writable memory, corrupted on some cases as memory corruption or a caller's bug
  // would: the warm start (every 7th entry) and the previous thrust (every entry).
  const double warm = in.Next();
  if (workspace.has_solution && !(std::isfinite(warm) && std::fabs(warm) < 1.0)) {
    for (Eigen::Index i = 0; i < workspace.solution.size(); i += 7) workspace.solution(i) = static_cast<Scalar>(warm);
  }
  const double previous_value = in.Next();
  if (!(std::isfinite(previous_value) && std::fabs(previous_value) < 1.0)) {
    workspace.previous_thrust.setConstant(static_cast<Scalar>(previous_value));
    workspace.has_previous_thrust = true;
  }
  return CheckSignals(p, read, workspace);
}

/// The largest signal deviation (state, reference from x_p; preview) for which every entry of f =
/// Fx δx + Fr δr + Fw w + c stays within the box solver's input limit: (limit − max|c|) / the
/// largest row sum of |[Fx Fr Fw]| (the generator's GeneratedController::linear_term_signal_limit,
/// recomputed here from the emitted maps). Cached per map.
template <typename Problem>
double LinearTermSignalLevel(const Problem& p) {
  static std::map<const void*, double> cache;
  const auto found = cache.find(p.state_map);
  if (found != cache.end()) return found->second;
  constexpr int Nx = Problem::kNumStates, Nw = Problem::kNumPreviewed * Problem::kHorizon, Nz = Problem::kNumDecisionVariables;
  double largest = 0.0, constant = 0.0;
  for (int i = 0; i < Nz; ++i) {
    double sum = 0.0;
    for (int j = 0; j < Nx; ++j) {
      sum += std::fabs(static_cast<double>(p.state_map[i * Nx + j])) + std::fabs(static_cast<double>(p.reference_map[i * Nx + j]));
    }
    for (int j = 0; j < Nw; ++j) sum += std::fabs(static_cast<double>(p.preview_map[i * Nw + j]));
    largest = std::max(largest, sum);
    constant = std::max(constant, std::fabs(static_cast<double>(p.constant_term[i])));
  }
  const double limit = static_cast<double>(runtime::BoxQpSettings<typename Problem::Scalar>{}.input_limit);
  const double level = largest > 0.0 ? (limit - constant) / largest : std::numeric_limits<double>::infinity();
  cache.emplace(p.state_map, level);
  return level;
}

/// One step on given signals and workspace, with every check of CheckStep.
template <typename Problem>
CaseOutcome CheckSignals(const Problem& problem, const CaseSignals<Problem>& signals, typename Problem::Workspace& workspace) {
  const Problem& p = problem;
  const auto& x = signals.x;
  const auto& reference = signals.reference;
  const auto& preview = signals.preview;
  bool expect_invalid = false;
  const auto check_valid = [&](const auto& v) {
    for (Eigen::Index i = 0; i < v.size(); ++i) expect_invalid |= !ValidSignal(static_cast<double>(v.data()[i]));
  };
  check_valid(x);
  check_valid(reference);
  check_valid(preview);
  // F[k−1] as the contract defines it.
  double previous[Problem::kNumInputs];
  for (int i = 0; i < Problem::kNumInputs; ++i) {
    const double stored = static_cast<double>(workspace.previous_thrust(i));
    const double trim = static_cast<double>(p.trim_input[i]);
    const double value = workspace.has_previous_thrust && std::isfinite(stored) ? stored : trim;
    previous[i] = std::min(static_cast<double>(p.input_upper[i]), std::max(static_cast<double>(p.input_lower[i]), value));
  }
  typename Problem::InputVector thrust;
  const bool warm_started = workspace.has_solution;
  // f is the step's output (formed each call): cleared, so that a rejected f below is this case's.
  workspace.linear.setZero();
  const runtime::StepInfo info = runtime::MpcStep(p, x, reference, preview, workspace, thrust);
  CaseOutcome outcome;
  outcome.path = info.path;
  outcome.status = info.status;
  const bool invalid = info.status == runtime::SolveStatus::kInvalidInput;
  bool& ok = outcome.ok;
  for (int i = 0; i < Problem::kNumInputs; ++i) {
    const double u = static_cast<double>(thrust(i));
    if (!std::isfinite(u) || u < static_cast<double>(p.input_lower[i]) || u > static_cast<double>(p.input_upper[i])) {
      std::fprintf(stderr, "fuzz: thrust %d = %g outside [%g, %g]\n", i, u, static_cast<double>(p.input_lower[i]),
                   static_cast<double>(p.input_upper[i]));
      ok = false;
    }
    if (p.rate_limit != nullptr) {
      const double limit = static_cast<double>(p.rate_limit[i]);
      if (std::fabs(u - previous[i]) > limit * (1.0 + 1e-6) + 1e-6 * (1.0 + std::fabs(previous[i]))) {
        std::fprintf(stderr, "fuzz: thrust %d moved %g from %g, rate limit %g\n", i, u - previous[i], previous[i], limit);
        ok = false;
      }
    }
  }
  // Signals within kSignalLimit may still form an f beyond the box solver's input limit when the
  // linear-term maps are large (a long, move-blocked horizon: ‖F‖ above 10⁴): the contract's "or
  // the solver rejects the data". Accepted only when this case's f is indeed beyond that limit.
  // Both: this case's f is beyond the limit, and some signal is beyond the level below which the
  // maps cannot form such an f (so a runtime bug that inflates f on moderate signals still fails).
  const double input_limit = static_cast<double>(runtime::BoxQpSettings<typename Problem::Scalar>{}.input_limit);
  double largest_signal = 0.0;
  for (int i = 0; i < Problem::kNumStates; ++i) {
    const double x_p = static_cast<double>(p.operating_state[i]);
    largest_signal = std::max({largest_signal, std::fabs(static_cast<double>(x(i)) - x_p), std::fabs(static_cast<double>(reference(i)) - x_p)});
  }
  for (Eigen::Index i = 0; i < preview.size(); ++i) largest_signal = std::max(largest_signal, std::fabs(static_cast<double>(preview.data()[i])));
  const bool solver_rejects = invalid && !expect_invalid && !(workspace.linear.cwiseAbs().maxCoeff() <= input_limit) &&
                              largest_signal > LinearTermSignalLevel(p);
  outcome.solver_rejected = solver_rejects;
  if ((invalid != expect_invalid && !solver_rejects) || invalid != (info.path == runtime::StepPath::kInvalidInput)) {
    std::fprintf(stderr, "fuzz: status %s, path %s, but the inputs are %s\n", runtime::ToString(info.status),
                 runtime::ToString(info.path), expect_invalid ? "invalid" : "valid");
    ok = false;
  }
  // On a constrained controller's rows paths the bound is the rows solver's certificate, an
  // estimate reported beside a status that says the rows hold (docs/solver.md §9a, §9b): recorded
  // (CaseOutcome::optimality), not checked against the tolerance.
  const bool rows_certificate = info.path == runtime::StepPath::kRows || info.path == runtime::StepPath::kRowsRelaxed;
  outcome.optimality = info.optimality;
  if (info.status == runtime::SolveStatus::kConverged && !rows_certificate && !(info.optimality <= static_cast<double>(p.tolerance))) {
    std::fprintf(stderr, "fuzz: converged with bound %g above the tolerance %g\n", info.optimality,
                 static_cast<double>(p.tolerance));
    ok = false;
  }
  if (!invalid && !std::isfinite(info.optimality)) {
    std::fprintf(stderr, "fuzz: status %s with a non-finite bound\n", runtime::ToString(info.status));
    ok = false;
  }
  if constexpr (Problem::kNumRows > 0) {
    if (!invalid) CheckRows(p, x, reference, preview, workspace, info, thrust, outcome);
  }
  if (!ok) {
    std::fprintf(stderr, "fuzz: the case (path %s, status %s, bound %g):\n", runtime::ToString(info.path), runtime::ToString(info.status),
                 info.optimality);
    PrintCase<Problem>(x, reference, preview, warm_started);
  }
  return outcome;
}

}  // namespace holdfast::fuzz
