// The target image for any generated controller (targets.py count, docs/your-vehicle.md): steps
// it on the samples of one of its own closed-loop runs (holdfast-validate --target-vectors), in
// order with its warm start, then every tenth of them again with a tolerance no certificate
// reaches (every solve to both iteration caps: the worst case), and prints every step for the
// instruction counts. A controller with an estimator also runs StepWithReadings()'s worst case
// (estimator_load.hpp) on the first 2 (MaxDelay + 1) samples: set cap_estimated, and the
// estimator's share alone, set estimator. A constrained controller (rows, kNumRows > 0) gets the
// rows solves' worst case (RowsWorstCase, below) instead of set cap: on every HOLDFAST_CAP_STRIDE-th
// sample that takes the constrained path, the step with every rows solve stopped at once and the
// box fallback at both caps (set cap_box), and each rows solve of that sample capped at 1, 2, …
// (sets rows_hard, rows_soft, rows_relaxed); on the first and the last of them the full working
// set (sets rows_full_box, rows_full_rows).
//
// Built with -DHOLDFAST_CONTROLLER=<name> -DHOLDFAST_DESCRIPTOR=<namespace>::Descriptor against the
// installed runtime and the controller's generated folder. No heap, no exceptions, no stdio.
//
// Output: "step <k> <set> <status> <newton> <gradient> <bound bits> <thrust bits…>" per measured
// step (region k+1 of the icount plugin; region 0 is the empty calibration region), as
// target_test.cpp; "# …" lines are information; a step whose thrust is not within the two
// certified bounds of the host's (plus 1e-9 relative) is a FAIL line. Exit status: failures.
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#define HOLDFAST_STRINGIFY2(x) #x
#define HOLDFAST_STRINGIFY(x) HOLDFAST_STRINGIFY2(x)
#include HOLDFAST_STRINGIFY(HOLDFAST_CONTROLLER/HOLDFAST_CONTROLLER.hpp)

#include "estimator_load.hpp"
#include "holdfast_scenario_vectors.hpp"
#include "line.hpp"
#include "platform.h"

// RowsWorstCase: the worst case of a constrained controller's step (Nc > 0 rows; docs/targets.md,
// "Constrained controllers (rows)").
//
// A constrained step that the unconstrained minimiser does not settle runs up to three rows
// solves (runtime/include/holdfast/runtime/mpc_step.hpp): the rows QP in U with every row hard
// (hard), the soft QP over [U; s] when it has soft rows and the hard one did not finish (soft),
// the plan of least violation when the hard rows have no common point with the box and it has
// hard rows' slacks (relaxed); then, when none finished, the box-only solve as the fallback
// (box). The rows solves share one budget, problem().max_row_iterations (0: 5·(Nu·N + Nc) + 20):
// each gets what the ones before it left, a spent budget sends the step to the box solve, which
// is capped by its own two caps.
//
// No setting of the problem makes the rows solver run to its cap (it stops when no constraint is
// violated by more than its own feasibility tolerance, which the step does not expose), so the
// worst case is measured in parts, each on the target, on the recorded steps of a closed-loop run:
//   - set cap_box: MpcStep on a copy of problem() with max_row_iterations = 1 and a tolerance no
//     certificate reaches: the hard rows solve stops at its first iteration, the budget is spent,
//     and the box fallback runs to both of its caps: the step's fixed work, the hard solve's
//     set-up and the box solve at its caps;
//   - sets rows_hard, rows_soft, rows_relaxed: SolveRowsQp on each of the step's three rows QPs
//     (formed as MpcStep forms them, from the step's own f, box and row bounds), with the cap at
//     1, 2, … up to the iterations the solve takes: the difference between consecutive caps is
//     the cost of one iteration at the active set it has there (step lines: iterations in the
//     "newton" field, active constraints in the "gradient" one, the first Nu entries of the
//     solution as the "thrust");
//   - sets rows_full_box, rows_full_rows (the full working set, on the first and last measured
//     samples; FullWorkingSet): the QP's variables fixed at a point that is no face's optimum, so
//     that every iteration adds a constraint until all n are active; with the first Nc variables
//     free and every row an equality, rows enter as the set fills too. Iterations at active sets
//     the recorded QPs do not reach.
//   Large solves (more than kSweepAll iterations) are measured at pairs of caps (j, j + 1).
// targets.py (rows_worst_case) composes the bound: cap_box + the set-up and first iterations of
// every other rows solve the step can run (each measured capped at 1) + (the budget − the
// iterations cap_box already ran) × the most expensive iteration measured in any of its rows
// solves; and the same with the most expensive iteration of the recorded QPs only. The measured solves use the controller's own data and the
// SolveRowsQp of its sizes, the function its step calls (a template instantiated in the controller
// library and in this image from the same header and flags; the linker keeps one copy).
namespace holdfast::target_images {

/// True for a controller Descriptor with constraint rows (kNumRows > 0).
template <typename D, typename = void>
struct HasRows : std::false_type {};
template <typename D>
struct HasRows<D, std::void_t<decltype(D::kNumRows)>> : std::bool_constant<(D::kNumRows > 0)> {};

/// The rows solves of a constrained step, measured one by one (see the comment above).
template <typename D>
struct RowsWorstCase {
  using Scalar = typename D::Scalar;
  using Problem = typename D::Problem;
  static constexpr int kNu = D::kNumInputs;
  static constexpr int kNz = D::kNumDecisionVariables;
  static constexpr int kNc = D::kNumRows;
  static constexpr int kNs = D::kNumSlacks;
  static constexpr int kNzs = kNz + kNs;
  static_assert(kNc > 0, "RowsWorstCase: for constrained controllers (kNumRows > 0)");

  enum class Solve { kHard, kSoft, kRelaxed };
  static constexpr int kSweepAll = 100;  ///< solves of up to this many iterations: every cap measured

  /// The step's rows budget (MpcStep's default when max_row_iterations is 0), shared by its rows
  /// solves: none of them runs more iterations than it.
  static int Budget(const Problem& p) { return p.max_row_iterations > 0 ? p.max_row_iterations : 5 * (kNz + kNc) + 20; }
  /// Which rows solves the step can run (mpc_step.hpp): the soft one with soft rows, the relaxed
  /// one with hard rows' slacks.
  static bool RunsSoft(const Problem& p) { return kNs > 0 && p.num_soft_slacks > 0; }
  static bool RunsRelaxed(const Problem& p) { return kNs > p.num_soft_slacks; }

  // Static memory, as the controller's workspace (class members: no function-local statics).
  static inline runtime::RowsQpWorkspace<Scalar, kNz, kNc> hard_workspace;
  static inline runtime::RowsQpWorkspace<Scalar, kNzs, kNc> soft_workspace;
  static inline Scalar linear[kNzs], lower[kNzs], upper[kNzs], solution[kNzs], fixed_lower[kNzs], fixed_upper[kNzs], point[kNzs];
  static inline Scalar equality[kNc], row_none_lower[kNc], row_none_upper[kNc];
  static inline long stack = -1;  ///< the most stack one measured solve used (bare metal)
  static inline int failures = 0;

  static runtime::RowsQpData<Scalar, kNz, kNc> HardData(const Problem& p) {
    runtime::RowsQpData<Scalar, kNz, kNc> data{};
    data.hessian = p.hessian;
    data.inverse_hessian = p.hessian_inverse;
    data.rows = p.row_matrix;
    data.inverse_hessian_rows = p.row_inverse_hessian;
    data.row_gram = p.row_gram;
    data.min_eigenvalue = p.eigenvalue_min;
    return data;
  }
  static runtime::RowsQpData<Scalar, kNzs, kNc> SoftData(const Problem& p) {
    runtime::RowsQpData<Scalar, kNzs, kNc> data{};
    data.hessian = p.soft_hessian;
    data.inverse_hessian = p.soft_hessian_inverse;
    data.rows = p.soft_row_matrix;
    data.inverse_hessian_rows = p.soft_row_inverse_hessian;
    data.row_gram = p.soft_row_gram;
    data.min_eigenvalue = p.soft_eigenvalue_min;
    data.decoupled_tail = kNs;
    return data;
  }

  static const char* SolveName(Solve s) {
    return s == Solve::kHard ? "hard" : s == Solve::kSoft ? "soft" : "relaxed";
  }

  static void Report(long step, Solve solve, const char* set, int cap, const runtime::RowsQpInfo& info) {
    Line line;
    line.Text("step ").Int(step).Text("_").Text(SolveName(solve)).Text("_").Int(cap).Space().Text(set).Space()
        .Text(runtime::ToString(info.status)).Space().Int(info.iterations).Space().Int(info.active).Space()
        .Bits(info.optimality);
    for (int i = 0; i < kNu; ++i) line.Space().Bits(solution[i]);
    line.Emit();
  }

  /// One measured SolveRowsQp on the QP of `solve` held in linear/lower/upper (the row bounds
  /// are the step's), capped at `cap`.
  static runtime::RowsQpInfo Measured(const Problem& p, Solve solve, int cap, const Scalar* lb, const Scalar* ub,
                                      const Scalar* rl, const Scalar* ru, bool measure = true) {
    runtime::RowsQpSettings<Scalar> settings;
    settings.max_iterations = cap;
    runtime::RowsQpInfo info;
    hf_stack_mark();
    if (solve == Solve::kHard) {
      // As the step's hard solve: a soft row's multiplier past its price ends it.
      if constexpr (kNs > 0) settings.row_multiplier_limit = p.row_multiplier_limit;
      const auto data = HardData(p);
      if (measure) hf_marker_begin();
      info = runtime::SolveRowsQp<Scalar, kNz, kNc>(data, linear, lb, ub, rl, ru, settings, hard_workspace, solution);
      if (measure) hf_marker_end();
    } else {
      const auto data = SoftData(p);
      if (measure) hf_marker_begin();
      info = runtime::SolveRowsQp<Scalar, kNzs, kNc>(data, linear, lb, ub, rl, ru, settings, soft_workspace, solution);
      if (measure) hf_marker_end();
    }
    const long used = hf_stack_since_mark();
    stack = used > stack ? used : stack;
    return info;
  }

  /// The QP of `solve` on the step's data (after a step on the constrained path, which formed f,
  /// the box and the row bounds in the workspace), as MpcStep forms it.
  static void Form(const Problem& p, const typename D::Workspace& w, Solve solve) {
    for (int i = 0; i < kNz; ++i) {
      linear[i] = w.linear(i);
      lower[i] = w.lower(i);
      upper[i] = w.upper(i);
    }
    if (solve == Solve::kHard) return;
    for (int k = 0; k < kNs; ++k) {
      linear[kNz + k] = p.slack_price[k];
      lower[kNz + k] = Scalar(0);
      upper[kNz + k] = (solve == Solve::kRelaxed || k < p.num_soft_slacks) ? p.slack_upper[k] : Scalar(0);
    }
  }

  static const char* SetName(Solve s) {
    return s == Solve::kHard ? "rows_hard" : s == Solve::kSoft ? "rows_soft" : "rows_relaxed";
  }

  /// The solve at `cap`, then at caps 1, 2, … below the iterations it took, each measured.
  static void Sweep(const Problem& p, long step, Solve solve, const char* set, int cap, const Scalar* lb, const Scalar* ub,
                    const Scalar* rl, const Scalar* ru) {
    const runtime::RowsQpInfo full = Measured(p, solve, cap, lb, ub, rl, ru);
    Report(step, solve, set, cap, full);
    if (full.status == runtime::SolveStatus::kInvalidInput) {
      Line().Text("FAIL step ").Int(step).Text(": the ").Text(SolveName(solve)).Text(" rows QP was refused (").Text(set).Text(")").Emit();
      ++failures;
      return;
    }
    // Every cap below the iterations taken; beyond kSweepAll iterations pairs of caps (j, j + 1)
    // at every stride-th j, so that a solve near its cap does not cost a quadratic number of solves.
    const int last = full.iterations < cap ? full.iterations : cap;
    const int stride = last <= kSweepAll ? 1 : (last + kSweepAll - 1) / kSweepAll * 2;
    for (int j = 1; j == 1 || j < last; ++j) {  // cap 1 always: the first iterations, a part of cap_box
      if (stride > 1 && j % stride != 1 && j % stride != 2) continue;
      const runtime::RowsQpInfo info = Measured(p, solve, j, lb, ub, rl, ru);
      Report(step, solve, set, j, info);
      // The cap bounds the main loop; only the slacks' initial bounds (decoupled_tail) come first.
      if (info.iterations > (j > kNs ? j : kNs) || info.iterations > full.iterations) {
        Line().Text("FAIL step ").Int(step).Text(": a rows solve capped at ").Int(j).Text(" ran ").Int(info.iterations).Text(" iterations").Emit();
        ++failures;
      }
    }
  }

  /// The full working set, around the solution U* of the step's own QP of `solve`, at the point
  /// P = U* + δ (δ_i = ±(1 + i mod 5)·10⁻² input units: no face's optimum, so every constraint
  /// through P must enter): (1) every variable fixed at P (lb = ub) and no row bound, so that each
  /// iteration adds one box bound until all n are active; (2) the variables from the kNc-th on fixed
  /// at P, the first kNc in their box at U*, every row an equality at its value there, so that row
  /// candidates enter as the working set fills.
  static void FullWorkingSet(const Problem& p, const typename D::Workspace& w, long step, Solve solve) {
    constexpr Scalar kInfinity = std::numeric_limits<Scalar>::infinity();
    const int n = solve == Solve::kHard ? kNz : kNzs;
    const int cap = Budget(p);
    Form(p, w, solve);
    const runtime::RowsQpInfo solved = Measured(p, solve, cap, lower, upper, w.row_lower_now.data(), w.row_upper_now.data(), false);
    if (solved.status == runtime::SolveStatus::kInvalidInput) return;
    for (int i = 0; i < n; ++i) {
      const Scalar delta = Scalar(0.01) * Scalar(1 + i % 5) * (i % 2 == 0 ? Scalar(1) : Scalar(-1));
      fixed_lower[i] = fixed_upper[i] = solution[i] + delta;
    }
    for (int r = 0; r < kNc; ++r) {
      row_none_lower[r] = -kInfinity;
      row_none_upper[r] = kInfinity;
    }
    Sweep(p, step, solve, "rows_full_box", cap, fixed_lower, fixed_upper, row_none_lower, row_none_upper);
    for (int i = 0; i < n && i < kNc; ++i) {
      fixed_lower[i] = lower[i];
      fixed_upper[i] = upper[i];
      point[i] = solution[i];
    }
    for (int i = kNc; i < n; ++i) point[i] = fixed_lower[i];
    for (int r = 0; r < kNc; ++r) {
      const Scalar* g = (solve == Solve::kHard ? p.row_matrix : p.soft_row_matrix) + static_cast<std::ptrdiff_t>(r) * n;
      Scalar value = Scalar(0);
      for (int i = 0; i < n; ++i) value += g[i] * point[i];
      equality[r] = value;
    }
    Sweep(p, step, solve, "rows_full_rows", cap, fixed_lower, fixed_upper, equality, equality);
  }

  /// Every rows solve of one step on the constrained path, on the step's own data.
  static void Step(const Problem& p, const typename D::Workspace& w, long step) {
    const Solve solves[] = {Solve::kHard, Solve::kSoft, Solve::kRelaxed};
    for (const Solve solve : solves) {
      if ((solve == Solve::kSoft && !RunsSoft(p)) || (solve == Solve::kRelaxed && !RunsRelaxed(p))) continue;
      Form(p, w, solve);
      Sweep(p, step, solve, SetName(solve), Budget(p), lower, upper, w.row_lower_now.data(),
            w.row_upper_now.data());
    }
  }

  /// The full working set of each rows QP the step runs (FullWorkingSet).
  static void Full(const Problem& p, const typename D::Workspace& w, long step) {
    FullWorkingSet(p, w, step, Solve::kHard);
    if (RunsSoft(p)) FullWorkingSet(p, w, step, Solve::kSoft);
    if (RunsRelaxed(p)) FullWorkingSet(p, w, step, Solve::kRelaxed);
  }

  /// The problem of set cap_box: every rows solve stopped at once, the box fallback to its caps.
  static Problem CapBoxProblem() {
    Problem capped = D::problem();
    capped.max_row_iterations = 1;
    capped.tolerance = std::numeric_limits<Scalar>::min();
    capped.hessian_norm = Scalar(0);
    return capped;
  }

  /// "# rows_caps budget <B> soft <1|0> relaxed <1|0> box_newton <n> box_gradient <n>": the step's
  /// rows budget, which rows solves besides the hard one it can run, the box fallback's caps.
  static void PrintCaps() {
    const Problem& p = D::problem();
    Line().Text("# rows_caps budget ").Int(Budget(p)).Text(" soft ").Int(RunsSoft(p) ? 1 : 0).Text(" relaxed ")
        .Int(RunsRelaxed(p) ? 1 : 0).Text(" box_newton ").Int(p.max_newton_iterations).Text(" box_gradient ")
        .Int(p.max_gradient_iterations).Emit();
  }
};

}  // namespace holdfast::target_images

#ifndef HOLDFAST_CAP_STRIDE
#define HOLDFAST_CAP_STRIDE 10
#endif

namespace {

using D = HOLDFAST_DESCRIPTOR;
using Scalar = D::Scalar;
using holdfast::runtime::SolveStatus;
using holdfast::target_images::Line;
namespace sv = holdfast::scenario_vectors;

static_assert(D::kNumStates == sv::kNumStates && D::kNumInputs == sv::kNumInputs &&
                  D::kNumPreviewed * D::kHorizon == sv::kPreviewSize,
              "the scenario vectors are for another controller: rewrite them with holdfast-validate --target-vectors");

D::Workspace workspace;  // one controller instance, static memory (.bss)
int failures = 0;
long step_stack = -1;
bool constrained_path[sv::kNumSteps];  // section 1: whether step k took the constrained path (rows controllers)

void Fail(long k, const char* what) {
  Line().Text("FAIL step ").Int(k).Text(": ").Text(what).Emit();
  ++failures;
}

struct Inputs {
  D::StateVector state;
  D::StateVector reference;
  D::PreviewMatrix preview;
};

Inputs Load(int k) {
  Inputs in;
  const double* a = sv::kArguments[k];
  for (int i = 0; i < D::kNumStates; ++i) {
    in.state(i) = static_cast<Scalar>(a[i]);
    in.reference(i) = static_cast<Scalar>(a[D::kNumStates + i]);
  }
  for (int i = 0; i < sv::kPreviewSize; ++i) in.preview.data()[i] = static_cast<Scalar>(a[2 * D::kNumStates + i]);
  return in;
}

holdfast::runtime::StepInfo MeasuredStep(const D::Problem& problem, const Inputs& in, D::InputVector& thrust) {
  hf_stack_mark();
  hf_marker_begin();
  const auto info = holdfast::runtime::MpcStep(problem, in.state, in.reference, in.preview, workspace, thrust);
  hf_marker_end();
  const long used = hf_stack_since_mark();
  step_stack = used > step_stack ? used : step_stack;
  return info;
}

void Report(long k, const char* set, const holdfast::runtime::StepInfo& info, const D::InputVector& thrust) {
  Line line;
  line.Text("step ").Int(k).Space().Text(set).Space().Text(holdfast::runtime::ToString(info.status)).Space()
      .Int(info.newton_iterations).Space().Int(info.gradient_iterations).Space().Bits(info.optimality);
  for (int i = 0; i < D::kNumInputs; ++i) line.Space().Bits(thrust(i));
  line.Emit();
}

void CheckFeasible(long k, const D::InputVector& thrust) {
  const auto& p = D::problem();
  for (int i = 0; i < D::kNumInputs; ++i) {
    if (!(thrust(i) >= p.input_lower[i] && thrust(i) <= p.input_upper[i])) Fail(k, "thrust outside the bounds or NaN");
  }
}

/// 3. The estimator's worst case, for a controller with one (target_test.cpp, section 5).
template <typename C, bool = holdfast::target_images::HasEstimator<C>::value>
struct EstimatorSection {
  static void Run() {}
};

template <typename C>
struct EstimatorSection<C, true> {
  // Static memory, as the controller's workspace; a class member, not a function-local static
  // (whose guard would need the C++ runtime).
  static inline holdfast::target_images::WorstCaseEstimator<C> worst;

  static void Run() {
    using Worst = holdfast::target_images::WorstCaseEstimator<C>;
    constexpr int kWanted = 2 * (C::kEstimatorMaxDelay + 1);  // two calls that fill the history
    const int samples = kWanted < sv::kNumSteps ? kWanted : sv::kNumSteps;
    if (samples <= C::kEstimatorMaxDelay) {
      Line().Text("FAIL estimator: the run has ").Int(sv::kNumSteps).Text(" steps, the worst case needs ").Int(C::kEstimatorMaxDelay + 1)
          .Text(" (give --target-steps ").Int(kWanted).Text(" or more)").Emit();
      ++failures;
      return;
    }
    for (const typename Worst::Pass pass : Worst::kPasses) {
      worst.Reset(workspace, Load(0).state);
      for (int k = 0; k < samples; ++k) {
        const Inputs in = Load(k);
        holdfast::runtime::EstimatorInfo e;
        typename C::InputVector thrust;
        long stack = -1;
        const auto info = worst.Sample(pass, in.state, in.reference, in.preview, workspace, thrust, e, stack);
        step_stack = stack > step_stack ? stack : step_stack;
        Report(k, Worst::SetName(pass), info, thrust);
        if (worst.missed() != nullptr) Fail(k, worst.missed());
        if (pass == Worst::Pass::kStepAtCaps) CheckFeasible(k, thrust);
      }
    }
  }
};

/// 2. The worst case of a box-only controller: a tolerance no certificate reaches runs every solve
///    to both caps, on every HOLDFAST_CAP_STRIDE-th step (each one costs the whole cap budget:
///    hundreds of millions of instructions under QEMU for a large controller).
template <typename C, bool = holdfast::target_images::HasRows<C>::value>
struct CapSection {
  static void Run() {
    typename C::Problem capped = C::problem();
    capped.tolerance = std::numeric_limits<Scalar>::min();
    capped.hessian_norm = Scalar(0);
    typename C::InputVector thrust;
    C::Reset(workspace);
    for (int k = 0; k < sv::kNumSteps; k += HOLDFAST_CAP_STRIDE) {
      const auto info = MeasuredStep(capped, Load(k), thrust);
      Report(k, "cap", info, thrust);
      CheckFeasible(k, thrust);
    }
  }
};

/// 2. A constrained controller (RowsWorstCase, above): the rows solves' worst case on every
///    HOLDFAST_CAP_STRIDE-th step on the constrained path, replayed in order.
template <typename C>
struct CapSection<C, true> {
  using Worst = holdfast::target_images::RowsWorstCase<C>;
  static inline typename C::Workspace scratch;  // the cap_box step's copy of the replay's workspace

  static void Run() {
    const typename C::Problem& p = C::problem();
    const typename C::Problem capped = Worst::CapBoxProblem();
    Worst::PrintCaps();
    int selected = 0, last = -1, fallbacks = 0;
    int constrained = 0;
    for (int k = 0; k < sv::kNumSteps; ++k) {
      if (constrained_path[k] && constrained++ % HOLDFAST_CAP_STRIDE == 0) last = k;
    }
    constrained = 0;
    C::Reset(workspace);
    for (int k = 0; k < sv::kNumSteps; ++k) {
      const Inputs in = Load(k);
      const bool measure = constrained_path[k] && constrained++ % HOLDFAST_CAP_STRIDE == 0;
      typename C::InputVector thrust;
      if (measure) {
        // The step with every rows solve stopped at once and the box fallback at both caps, from
        // the replay's state (a copy: the replay goes on as recorded).
        std::memcpy(static_cast<void*>(&scratch), static_cast<const void*>(&workspace), sizeof scratch);
        hf_stack_mark();
        hf_marker_begin();
        const auto info = holdfast::runtime::MpcStep(capped, in.state, in.reference, in.preview, scratch, thrust);
        hf_marker_end();
        const long used = hf_stack_since_mark();
        step_stack = used > step_stack ? used : step_stack;
        Report(k, "cap_box", info, thrust);
        CheckFeasible(k, thrust);
        // A hard QP that its first iteration solves ends the step there (no fallback); any other
        // forced step falls back to the box solve, which runs to its gradient cap.
        if (info.path == holdfast::runtime::StepPath::kRowsFallback) {
          ++fallbacks;
          if (info.gradient_iterations != capped.max_gradient_iterations) Fail(k, "the box fallback did not run to its gradient cap");
        } else if (info.newton_iterations > 1) {
          Fail(k, "the forced step neither fell back to the box solve nor finished in one rows iteration");
        }
      }
      const auto info = holdfast::runtime::MpcStep(p, in.state, in.reference, in.preview, workspace, thrust);
      if (!measure) continue;
      if (info.path == holdfast::runtime::StepPath::kUnconstrained || info.path == holdfast::runtime::StepPath::kInvalidInput) {
        Fail(k, "the replay left the constrained path");
        continue;
      }
      Worst::Step(p, workspace, k);
      if (selected++ == 0 || k == last) Worst::Full(p, workspace, k);
    }
    failures += Worst::failures;
    step_stack = Worst::stack > step_stack ? Worst::stack : step_stack;
    if (selected == 0 || fallbacks == 0) Fail(0, "no recorded step took the constrained path to the box fallback: record a run in which the rows matter");
  }
};

}  // namespace

int main() {
  Line().Text("# controller ").Text(D::kName).Text(" scalar ").Text(sizeof(Scalar) == 4 ? "float" : "double")
      .Text(" vectors ").Int(sv::kNumSteps).Emit();
  Line().Text("# workspace_bytes ").Int(static_cast<long>(sizeof(D::Workspace))).Emit();
  hf_marker_begin();  // region 0: the empty region (marker overhead, subtracted by targets.py)
  hf_marker_end();

  // 1. The run's steps in order, warm-started as in the run.
  D::InputVector thrust;
  D::Reset(workspace);
  for (int k = 0; k < sv::kNumSteps; ++k) {
    const auto info = MeasuredStep(D::problem(), Load(k), thrust);
    Report(k, "scenario", info, thrust);
    constrained_path[k] = info.path != holdfast::runtime::StepPath::kUnconstrained && info.path != holdfast::runtime::StepPath::kInvalidInput;
    if (holdfast::target_images::HasRows<D>::value) {
      Line().Text("# path ").Int(k).Space().Text(holdfast::runtime::ToString(info.path)).Text(" largest_slack ").Fixed(info.largest_slack).Emit();
    }
    if (info.status == SolveStatus::kInvalidInput) Fail(k, "invalid input");
    CheckFeasible(k, thrust);
    // Both within their certified bound of the same U*: their first moves differ by at most the sum.
    for (int i = 0; i < D::kNumInputs; ++i) {
      const double expected = sv::kThrust[k][i];
      const double allowed = info.optimality + sv::kBound[k] + 1e-9 * (1.0 + std::fabs(expected));
      if (!(std::fabs(static_cast<double>(thrust(i)) - expected) <= allowed)) Fail(k, "thrust differs from the host's by more than both bounds");
    }
  }

  // 2. The worst case (CapSection).
  CapSection<D>::Run();

  EstimatorSection<D>::Run();

  const long stack = hf_stack_high_water();
  if (stack >= 0) Line().Text("# stack_used_bytes ").Int(stack).Emit();
  if (step_stack >= 0) Line().Text("# step_stack_bytes ").Int(step_stack).Emit();
  Line().Text("# failures ").Int(failures).Emit();
  return failures;
}
