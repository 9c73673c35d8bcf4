// Every spec the generator accepts gives code that compiles and converges: the size grid of
// tests/generated/grid/*.toml (N 5 … 60, move blocking, 6 and 8 inputs, 0, 1, 2 and 6 previewed channels,
// double and float, no [solver] caps: derived from the problem), generated at build time by
// holdfast_add_controller, stepped cold on random states as the issue that asked for it did:
// 1 500 near station (σ = 0.05 in model units on all 12 states) and 500 far (σ = 0.5), with a
// random preview (σ = 5 N or N m). Near station no step may end at a cap (or be rejected); far
// from it every thrust is finite and within the bounds, and no step ends at a cap either. With a
// rate limit (grid_koch_n60_blocked, also move-blocked) every block's box is the set reachable at
// its first step.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <string>

#include "grid_controllers.hpp"  // written by CMake: the grid's headers and HOLDFAST_GRID_CONTROLLERS(X)

namespace {

using holdfast::runtime::SolveStatus;

struct Counts {
  int near_capped = 0, near_invalid = 0, far_capped = 0, far_invalid = 0, outside = 0;
  int box_mismatch = 0;  ///< rate-limited: QP bounds that are not the reachable set at the block's first step
};

template <typename D>
Counts StepRandomStates() {
  using Scalar = typename D::Scalar;
  std::mt19937_64 rng(std::hash<std::string>{}(D::kName));
  std::normal_distribution<double> normal(0.0, 1.0);
  auto workspace = std::make_unique<typename D::Workspace>();
  const auto& p = D::problem();
  Counts c;
  for (int k = 0; k < 2000; ++k) {
    const bool near = k < 1500;
    const double sigma = near ? 0.05 : 0.5;
    typename D::StateVector x, reference;
    for (int i = 0; i < D::kNumStates; ++i) {
      x(i) = static_cast<Scalar>(p.operating_state[i] + sigma * normal(rng));
      reference(i) = p.operating_state[i];
    }
    typename D::PreviewMatrix preview;
    for (int j = 0; j < D::kHorizon; ++j) {
      for (int i = 0; i < D::kNumPreviewed; ++i) preview(i, j) = static_cast<Scalar>(5.0 * normal(rng));
    }
    typename D::InputVector thrust;
    D::Reset(*workspace);
    const auto info = D::Step(x, reference, preview, *workspace, thrust);
    const bool capped = info.status == SolveStatus::kMaxIterations, invalid = info.status == SolveStatus::kInvalidInput;
    (near ? c.near_capped : c.far_capped) += capped;
    (near ? c.near_invalid : c.far_invalid) += invalid;
    for (int i = 0; i < D::kNumInputs; ++i) {
      if (!(thrust(i) >= p.input_lower[i] && thrust(i) <= p.input_upper[i])) ++c.outside;
    }
    if constexpr (D::kRateLimited) {
      // After Reset() F[k−1] is the trim: block b (of one step without blocking) is boxed by
      // trim ± (s_b + 1)Δ within the absolute bounds, s_b its first prediction step.
      if (info.path != holdfast::runtime::StepPath::kUnconstrained) {
        using Problem = typename D::Problem;
        for (int b = 0; b < Problem::kNumBlocks; ++b) {
          const int first_step = p.block_start != nullptr ? p.block_start[b] : b;
          for (int i = 0; i < D::kNumInputs; ++i) {
            const double trim = p.trim_input[i], reach = (first_step + 1) * static_cast<double>(p.rate_limit[i]);
            const double low = std::max<double>(p.input_lower[i], trim - reach) - trim;
            const double high = std::min<double>(p.input_upper[i], trim + reach) - trim;
            const int entry = b * D::kNumInputs + i;
            c.box_mismatch += std::abs(workspace->lower(entry) - low) > 1e-12 * (1 + std::abs(low)) ||
                              std::abs(workspace->upper(entry) - high) > 1e-12 * (1 + std::abs(high));
          }
        }
      }
    }
  }
  return c;
}

template <typename D>
void Check() {
  const Counts c = StepRandomStates<D>();
  MESSAGE(std::string(D::kName), ": ", D::kNumDecisionVariables, " variables, caps ", D::problem().max_newton_iterations, "/",
          D::problem().max_gradient_iterations, "; capped near ", c.near_capped, "/1500, far ", c.far_capped,
          "/500; invalid near ", c.near_invalid, ", far ", c.far_invalid);
  CHECK_MESSAGE(c.near_capped == 0, D::kName);
  CHECK_MESSAGE(c.near_invalid == 0, D::kName);
  CHECK_MESSAGE(c.far_invalid == 0, D::kName);
  CHECK_MESSAGE(c.far_capped == 0, D::kName);  // derived caps: none does (fixed 80 / 300: 37 … 415 of 500)
  CHECK_MESSAGE(c.outside == 0, D::kName);
  CHECK_MESSAGE(c.box_mismatch == 0, D::kName);
}

}  // namespace

TEST_CASE("Size grid: every generated controller steps near station without a cap, and far from it within its bounds") {
#define HOLDFAST_GRID_CHECK(descriptor) Check<descriptor>();
  HOLDFAST_GRID_CONTROLLERS(HOLDFAST_GRID_CHECK)
#undef HOLDFAST_GRID_CHECK
}
