// The seeded fuzz driver's every-run test cases (step_fuzz_driver.hpp; runs under g++ in every
// test run, the libFuzzer target libfuzzer_step.cpp explores the same cases coverage-guided,
// scripts/fuzz): 10⁶ cases over the box-only controllers, 10⁵ over the constrained ones (their
// 10⁶-case run is step_fuzz_long_test.cpp, ctest label "long"), and the reproducers of what the
// constrained runs found.
#include <doctest/doctest.h>

#include <algorithm>
#include <memory>
#include <string>

#include "controllers.hpp"
#include "step_fuzz.hpp"
#include "step_fuzz_driver.hpp"

namespace holdfast::fuzz {
namespace {

TEST_CASE("fuzz: koch2017 keeps its contract on 300000 seeded cases, every step path reached (x HOLDFAST_FUZZ_CASES_PERCENT %)") {
  Campaign<Koch2017>("koch2017", 2017u, Scaled(300000), kDouble);
}
TEST_CASE("fuzz: koch2017_float keeps its contract on 150000 seeded cases, every step path reached (x HOLDFAST_FUZZ_CASES_PERCENT %)") {
  Campaign<Koch2017Float>("koch2017_float", 32u, Scaled(150000), kFloat);
}
TEST_CASE("fuzz: koch2017_lagged keeps its contract on 100000 seeded cases, every step path reached (x HOLDFAST_FUZZ_CASES_PERCENT %)") {
  Campaign<Koch2017Lagged>("koch2017_lagged", 25u, Scaled(100000), kDouble);
}
TEST_CASE("fuzz: koch2017_offset_free keeps its contract on 80000 seeded cases, every step path reached (x HOLDFAST_FUZZ_CASES_PERCENT %)") {
  Campaign<Koch2017OffsetFree>("koch2017_offset_free", 6u, Scaled(80000), kDouble);
}
TEST_CASE("fuzz: koch2017_offset_free_lagged keeps its contract on 200000 seeded cases, every step path reached (x HOLDFAST_FUZZ_CASES_PERCENT %)") {
  Campaign<Koch2017OffsetFreeLagged>("koch2017_offset_free_lagged", 5u, Scaled(200000), kDouble);
}
TEST_CASE("fuzz: bluerov2_heavy keeps its contract on 100000 seeded cases, every step path reached (x HOLDFAST_FUZZ_CASES_PERCENT %)") {
  Campaign<Bluerov2Heavy>("bluerov2_heavy", 8u, Scaled(100000), kDouble);
}
TEST_CASE("fuzz: bluerov2_heavy_offset_free keeps its contract on 70000 seeded cases, every step path reached (x HOLDFAST_FUZZ_CASES_PERCENT %)") {
  Campaign<Bluerov2HeavyOffsetFree>("bluerov2_heavy_offset_free", 9u, Scaled(70000), kDouble);
}

TEST_CASE("fuzz: bluerov2_heavy_long (80 steps in 10 move blocks) keeps its contract on 20000 seeded cases, each of its paths reached, no minimiser path (x HOLDFAST_FUZZ_CASES_PERCENT %)") {
  Campaign<Bluerov2HeavyLong>("bluerov2_heavy_long", 80u, Scaled(20000), kLongBlocked);
}

// ---- Constrained controllers: 10⁵ cases per run (the 10⁶-case run: step_fuzz_long_test.cpp) ----

TEST_CASE("fuzz: koch2017_pitch_envelope keeps the constrained contract on 30000 seeded cases (x HOLDFAST_FUZZ_CASES_PERCENT %)") {
  RowsCampaign<Koch2017PitchEnvelope>("koch2017_pitch_envelope", 50u, Scaled(30000), kSoftRowsMinimum, kPitchEnvelope);
}
TEST_CASE("fuzz: koch2017_depth_ceiling keeps the constrained contract on 30000 seeded cases (x HOLDFAST_FUZZ_CASES_PERCENT %)") {
  RowsCampaign<Koch2017DepthCeiling>("koch2017_depth_ceiling", 51u, Scaled(30000), kHardRowsMinimum, kDepthCeiling);
}
TEST_CASE("fuzz: bluerov2_heavy_arm_envelope keeps the constrained contract on 10000 seeded cases (x HOLDFAST_FUZZ_CASES_PERCENT %)") {
  RowsCampaign<Bluerov2HeavyArmEnvelope>("bluerov2_heavy_arm_envelope", 52u, Scaled(10000), kSoftRowsMinimum, kArmEnvelope);
}
TEST_CASE("fuzz: koch2017_pitch_envelope_float keeps the constrained contract on 30000 seeded cases (x HOLDFAST_FUZZ_CASES_PERCENT %)") {
  RowsCampaign<Koch2017PitchEnvelopeFloat>("koch2017_pitch_envelope_float", 53u, Scaled(30000), kSoftRowsMinimum, kPitchEnvelope);
}

// ---- Reproducers of the constrained runs' findings ----

// Found by the depth-ceiling campaigns (seed 51: 13–20 of 30 000 cases, 113–116 of 250 000; every
// one reproduces from a reset workspace). Here a clean one: the vehicle rising at 0.65 m/s, 0.4 m
// deep, the ceiling at z = −0.05 m, everything else at station and no preview. It cannot stop in
// 0.45 m: the hard rows z_k ≥ −0.05 have no plan within the box (proved row by row below), and
// docs/solver.md §9b says the step then returns the plan of least violation, status infeasible,
// path rows_relaxed. Measured at 9d1fb4f: path rows, status solved_inaccurate, a bound of 5e10
// (the rows solver's multipliers diverging) and a plan far from the least violation (printed);
// the thrust is within its bounds. Fixed since: a solved-inaccurate rows solve whose violation
// exceeds √tolerance of the box is taken as infeasible (mpc_step.hpp). Not a knife edge: 196 of 200 states within 10⁻³ of this one do
// the same (near w = −0.5 m/s, z = 0.15 m it flips with the last bit of z). (At c944c3f, before
// the rows solver's entering rule changed in e1d9516, q = −0.07 rad/s at the ceiling with a
// previewed heave ramp w3 = −12·(j+1) N did the same; it now gives rows_relaxed.)
// Since the step's rows solves share one budget (the generated 70 = Nu·N + Nc), this state needs
// more than it: the hard solve stops at 24 iterations (a row's multiplier past its least-violation
// price), the least-violation solve needs 56 more; with the generated budget the step takes the
// box-only solve and says so (status max_iterations, path rows_fallback), with a budget that
// allows both (0: 5(Nu·N + Nc) + 20) it returns the least-violation plan.
TEST_CASE("fuzz finding: koch2017_depth_ceiling rising towards the ceiling too fast to stop returns the least-violation plan") {
  using C = Koch2017DepthCeiling;
  using Problem = C::Problem;
  constexpr int Nz = Problem::kNumDecisionVariables, Nq = Problem::kNumParameters;
  namespace ceiling = generated::koch2017_depth_ceiling;
  Problem p = C::problem();
  CaseSignals<Problem> signals;
  signals.x.setZero();
  signals.x(StateIndex<C>("w")) = -0.65;  // heave velocity, + down: rising
  signals.x(StateIndex<C>("z")) = 0.4;
  signals.reference.setZero();
  signals.preview.setZero();
  auto w = std::make_unique<C::Workspace>();
  runtime::MpcReset(*w);
  const CaseOutcome generated_budget = CheckSignals(p, signals, *w);
  CHECK(generated_budget.ok);
  CHECK(generated_budget.status == runtime::SolveStatus::kMaxIterations);
  CHECK(generated_budget.path == runtime::StepPath::kRowsFallback);
  p.max_row_iterations = 0;
  runtime::MpcReset(*w);
  const CaseOutcome outcome = CheckSignals(p, signals, *w);
  REQUIRE(outcome.infeasible_proved);  // no plan within the box holds the ceiling
  CHECK(outcome.ok);                   // the rest of the fuzz contract holds
  // The plan's predicted depth z_k = g_kᵀU + o_k against the ceiling and against the deepest
  // z_k any plan within the box reaches.
  std::string rows;
  for (int r = 0; r < Problem::kNumRows; ++r) {
    double plan = p.row_offset[r], deepest = p.row_offset[r];
    for (int q = 0; q < Nq; ++q) {
      const double term = p.row_parameter_map[r * Nq + q] * w->parameters(q);
      plan += term;
      deepest += term;
    }
    for (int k = 0; k < Nz; ++k) {
      const double g = p.row_matrix[r * Nz + k];
      plan += g * w->solution(k);
      deepest += std::max(g * w->lower(k), g * w->upper(k));
    }
    rows += "\n  " + std::string(ceiling::kRowNames[r]) + ": plan " + std::to_string(plan) + " m, deepest reachable " +
            std::to_string(deepest) + " m (ceiling " + std::to_string(p.row_lower[r]) + " m)";
  }
  MESSAGE("path " << std::string(runtime::ToString(outcome.path)) << ", status " << std::string(runtime::ToString(outcome.status))
                  << ", bound " << outcome.optimality << rows);
  CHECK(outcome.status == runtime::SolveStatus::kInfeasible);
  CHECK(outcome.path == runtime::StepPath::kRowsRelaxed);
}

}  // namespace
}  // namespace holdfast::fuzz
