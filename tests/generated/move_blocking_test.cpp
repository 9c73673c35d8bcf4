// A move-blocked controller (specs/bluerov2_heavy_long.toml: N = 80 steps in 10 blocks, 80
// variables) through the generated step: its QP solved to the certified bound against the exact
// optimum, the thrust the first block's input, and the warm start shifted by one prediction step
// (not by one block). The blocked QP itself is checked against the full one in
// tests/generator/condense_test.cpp (H_V = Eᵀ H E).
#include <doctest/doctest.h>

#include <cmath>
#include <memory>
#include <random>

#include "bluerov2_heavy_long/bluerov2_heavy_long.hpp"
#include "holdfast/gen/generate.hpp"
#include "holdfast/gen/spec.hpp"
#include "support/step_reference.hpp"

namespace holdfast {
namespace {

namespace ctl = generated::bluerov2_heavy_long;
using runtime::SolveStatus;
using runtime::StepPath;

static_assert(ctl::Problem::kHorizon == 80 && ctl::Problem::kNumBlocks == 10 && ctl::kNumDecisionVariables == 80,
              "bluerov2_heavy_long: 80 steps in 10 blocks");
static_assert(ctl::PreviewMatrix::ColsAtCompileTime == 80, "the preview keeps one column per prediction step");

/// A state far from station (σ = 0.5 in model units on every state) and a random preview.
void RandomSample(std::mt19937_64& rng, ctl::StateVector& x, ctl::PreviewMatrix& preview) {
  std::normal_distribution<double> normal(0.0, 1.0);
  const auto& p = ctl::problem();
  for (int i = 0; i < ctl::kNumStates; ++i) x(i) = p.operating_state[i] + 0.5 * normal(rng);
  for (int j = 0; j < ctl::kHorizon; ++j) {
    for (int i = 0; i < ctl::kNumPreviewed; ++i) preview(i, j) = 5.0 * normal(rng);
  }
}

TEST_CASE("Move blocking (bluerov2_heavy_long): far from station the step solves the blocked QP to its bound, thrust = trim + block 0") {
  const auto& p = ctl::problem();
  auto workspace = std::make_unique<ctl::Workspace>();
  std::mt19937_64 rng(2026);
  int constrained = 0, inaccurate = 0;
  double worst_distance = 0.0;
  for (int k = 0; k < 60; ++k) {
    ctl::StateVector x;
    ctl::PreviewMatrix preview;
    RandomSample(rng, x, preview);
    const ctl::StateVector reference = Eigen::Map<const ctl::StateVector>(p.operating_state);
    ctl::Reset(*workspace);
    ctl::InputVector thrust;
    const runtime::StepInfo info = ctl::Step(x, reference, preview, *workspace, thrust);
    CAPTURE(k);
    // Solved-inaccurate: solved, the rounding of the data alone (cond(H) = 1.8e8) above the 1e-6 N
    // tolerance at these far states; the bound still holds and is checked below.
    REQUIRE((info.status == SolveStatus::kConverged || info.status == SolveStatus::kSolvedInaccurate));
    inaccurate += info.status == SolveStatus::kSolvedInaccurate ? 1 : 0;
    const testing::LongVector exact = testing::ReferenceBoxQp(testing::HessianOf(p), testing::ExactLinearTerm(p, x, reference, preview),
                                                              workspace->lower, workspace->upper, workspace->solution);
    const double distance = static_cast<double>((workspace->solution.cast<long double>() - exact).norm());
    CAPTURE(distance);
    CAPTURE(info.optimality);
    CHECK(distance <= info.optimality);
    if (info.status == SolveStatus::kConverged) CHECK(info.optimality <= p.tolerance);
    worst_distance = std::max(worst_distance, distance);
    constrained += info.path != StepPath::kUnconstrained ? 1 : 0;
    for (int i = 0; i < ctl::kNumInputs; ++i) {
      CHECK(thrust(i) == doctest::Approx(p.trim_input[i] + workspace->solution(i)).epsilon(1e-12).scale(1.0));
    }
  }
  MESSAGE("60 far states: ", constrained, " constrained steps, ", inaccurate, " solved-inaccurate, worst |U - U*| = ", worst_distance,
          " N");
  CHECK(constrained >= 30);  // the test is about the solver, not the unconstrained map
}

TEST_CASE("Move blocking (bluerov2_heavy_long): the warm start shifts the last plan by one prediction step") {
  // One step later block b starts where the last plan was at step block_start[b] + 1: a block of
  // one step takes the next block's input, a longer block its own; the last block repeats.
  const auto& p = ctl::problem();
  auto workspace = std::make_unique<ctl::Workspace>();
  std::mt19937_64 rng(7);
  ctl::StateVector x;
  ctl::PreviewMatrix preview;
  const ctl::StateVector reference = Eigen::Map<const ctl::StateVector>(p.operating_state);
  ctl::InputVector thrust;
  ctl::Reset(*workspace);
  RandomSample(rng, x, preview);
  REQUIRE(ctl::Step(x, reference, preview, *workspace, thrust).path != StepPath::kUnconstrained);
  const ctl::Problem::DecisionVector last = workspace->solution;
  RandomSample(rng, x, preview);
  REQUIRE(ctl::Step(x, reference, preview, *workspace, thrust).path != StepPath::kUnconstrained);
  // blocks [1, 1, 2, 2, 4, 6, 8, 12, 20, 24]: block 0 and 1 have one step (take blocks 1, 2).
  const int expected_source[ctl::Problem::kNumBlocks] = {1, 2, 2, 3, 4, 5, 6, 7, 8, 9};
  for (int b = 0; b < ctl::Problem::kNumBlocks; ++b) {
    CAPTURE(b);
    CHECK(workspace->warm_start.segment<ctl::kNumInputs>(b * ctl::kNumInputs) ==
          last.segment<ctl::kNumInputs>(expected_source[b] * ctl::kNumInputs));
  }
}

TEST_CASE("Move blocking (bluerov2_heavy_long): the generator's linear-term signal limit is where the solver starts to reject f") {
  // The maps of the 4 s horizon are large (row sums up to 6.5e5): signals within the step's
  // kSignalLimit can form an f beyond the box solver's input limit. Generate() reports the level
  // (holdfast-generate prints it); here the signs of the worst row's map entries, at 0.99 and
  // 1.01 of that level, on state, reference and preview alike.
  const gen::GeneratedController g = gen::Generate(gen::ParseSpecFile(HOLDFAST_SOURCE_DIR "/specs/bluerov2_heavy_long.toml"));
  const double level = g.linear_term_signal_limit;
  CHECK(level > 1e4);
  CHECK(level < runtime::kSignalLimit);
  const auto& p = ctl::problem();
  constexpr int Nx = ctl::kNumStates, Nw = ctl::kNumPreviewed * ctl::kHorizon, Nz = ctl::kNumDecisionVariables;
  int worst = 0;
  double worst_sum = 0.0;
  for (int i = 0; i < Nz; ++i) {
    double sum = 0.0;
    for (int j = 0; j < Nx; ++j) sum += std::abs(p.state_map[i * Nx + j]) + std::abs(p.reference_map[i * Nx + j]);
    for (int j = 0; j < Nw; ++j) sum += std::abs(p.preview_map[i * Nw + j]);
    if (sum > worst_sum) worst_sum = sum, worst = i;
  }
  const auto sign = [](double v) { return v < 0.0 ? -1.0 : 1.0; };
  for (const double scale : {0.99, 1.01}) {
    ctl::StateVector x, reference;
    ctl::PreviewMatrix preview;
    for (int j = 0; j < Nx; ++j) {
      x(j) = p.operating_state[j] + scale * level * sign(p.state_map[worst * Nx + j]);
      reference(j) = p.operating_state[j] + scale * level * sign(p.reference_map[worst * Nx + j]);
    }
    for (int j = 0; j < Nw; ++j) preview.data()[j] = scale * level * sign(p.preview_map[worst * Nw + j]);
    auto w = std::make_unique<ctl::Workspace>();
    ctl::Reset(*w);
    ctl::InputVector thrust;
    const runtime::StepInfo info = ctl::Step(x, reference, preview, *w, thrust);
    CAPTURE(scale);
    CHECK((info.status == SolveStatus::kInvalidInput) == (scale > 1.0));
    for (int i = 0; i < ctl::kNumInputs; ++i) CHECK(std::isfinite(thrust(i)));
  }
}

}  // namespace
}  // namespace holdfast
