// Seeded random driver for the step fuzz cases (runs under g++ in every test run; the libFuzzer
// target libfuzzer_step.cpp explores the same cases coverage-guided, scripts/fuzz). Every
// generated controller, float included, with its own data and with a copy whose iteration caps
// are starved (so the capped path is fuzzed too). Each controller's run prints the share of cases
// on each step path and asserts a minimum for each: a fuzz that never reaches a path tests
// nothing there.
#include <doctest/doctest.h>

#include <array>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include "controllers.hpp"
#include "step_fuzz.hpp"

namespace holdfast::fuzz {
namespace {

/// Byte buffers biased towards cases the solver must really work on. Per case a regime: every
/// entry near station (the unconstrained path), in the operating regime (constrained), or
/// huge-but-valid; sometimes one special value among them; sometimes fully random bytes. The
/// last two entries are the warm start and the previous thrust, mostly honest.
class CaseGenerator {
 public:
  explicit CaseGenerator(std::uint32_t seed) : rng_(seed) {}
  const std::vector<std::uint8_t>& Next(int entries) {
    bytes_.clear();
    const int regime = static_cast<int>(rng_() % 100);
    const int special_at = regime < 80 ? -1 : static_cast<int>(rng_() % static_cast<unsigned>(entries + 2));
    for (int e = 0; e < entries + 2; ++e) {
      if (regime >= 95) {
        for (int k = 0; k < 9; ++k) bytes_.push_back(static_cast<std::uint8_t>(rng_()));
        continue;
      }
      std::uint8_t selector;
      if (e == special_at) {
        selector = static_cast<std::uint8_t>(rng_() % 7);              // NaN, Inf, 1e300, denormal, huge, edges
      } else if (e >= entries) {
        selector = static_cast<std::uint8_t>(rng_() % 8 == 0 ? rng_() % 7 : 9);  // memory: mostly honest
      } else if (regime < 30) {
        selector = 9;                                                 // near station
      } else if (regime < 36) {
        selector = static_cast<std::uint8_t>(4 + rng_() % 2);         // huge but valid
      } else {
        selector = static_cast<std::uint8_t>(7 + rng_() % 2);         // operating regime
      }
      selector = static_cast<std::uint8_t>(selector | (rng_() & 0x10));
      bytes_.push_back(selector);
      bytes_.push_back(static_cast<std::uint8_t>(rng_()));
      if (selector % 16 >= 10) {
        for (int k = 0; k < 7; ++k) bytes_.push_back(static_cast<std::uint8_t>(rng_()));
      }
    }
    return bytes_;
  }

 private:
  std::mt19937 rng_;
  std::vector<std::uint8_t> bytes_;
};

// 10⁶ cases in total (docs/reliability.md: the command for a longer run). The sanitizer build
// (scripts/test, stage 1) runs a tenth of them: instrumented code is about 10× slower there, and
// the full count runs uninstrumented in stage 2.
#ifndef HOLDFAST_FUZZ_CASES_PERCENT
#define HOLDFAST_FUZZ_CASES_PERCENT 100
#endif
constexpr long Scaled(long cases) { return cases * HOLDFAST_FUZZ_CASES_PERCENT / 100; }

/// Minimum shares of the cases (of the variant with the generated caps) on each path, and of
/// capped steps with starved caps. Chosen at about half the shares measured with these seeds
/// (printed by every run), so that a generator change that stops reaching a path fails.
struct PathShares {
  double unconstrained, minimiser, linear_term, invalid, capped_when_starved;
};

template <typename Controller>
void Campaign(const char* name, std::uint32_t seed, long cases, const PathShares& minimum) {
  using Problem = typename Controller::Problem;
  const int entries = 2 * Problem::kNumStates + Problem::kNumPreviewed * Problem::kHorizon;
  Problem starved = Controller::problem();
  starved.max_newton_iterations = 1;
  starved.max_gradient_iterations = 3;
  auto workspace = std::make_unique<typename Controller::Workspace>();
  runtime::MpcReset(*workspace);
  CaseGenerator generator(seed);
  long failures = 0;
  std::array<long, 4> paths{};  // by StepPath
  std::array<long, 4> statuses{};  // by SolveStatus
  long normal_cases = 0, starved_cases = 0, starved_capped = 0;
  for (long k = 0; k < cases; ++k) {
    const auto& bytes = generator.Next(entries);
    const bool starve = k % 4 == 3;
    const CaseOutcome outcome = CheckStep(starve ? starved : Controller::problem(), bytes.data(), bytes.size(), *workspace);
    if (!outcome.ok && ++failures <= 5) FAIL_CHECK(name << ": contract broken at case " << k);
    if (starve) {
      ++starved_cases;
      starved_capped += outcome.status == runtime::SolveStatus::kMaxIterations ? 1 : 0;
    } else {
      ++normal_cases;
      ++paths[static_cast<std::size_t>(outcome.path)];
      ++statuses[static_cast<std::size_t>(outcome.status)];
    }
    if (k % 1000 == 999) runtime::MpcReset(*workspace);
  }
  const auto share = [&](long n, long of) { return of > 0 ? static_cast<double>(n) / static_cast<double>(of) : 0.0; };
  const double unconstrained = share(paths[static_cast<std::size_t>(runtime::StepPath::kUnconstrained)], normal_cases);
  const double minimiser = share(paths[static_cast<std::size_t>(runtime::StepPath::kMinimiser)], normal_cases);
  const double linear_term = share(paths[static_cast<std::size_t>(runtime::StepPath::kLinearTerm)], normal_cases);
  const double invalid = share(paths[static_cast<std::size_t>(runtime::StepPath::kInvalidInput)], normal_cases);
  const double capped = share(starved_capped, starved_cases);
  std::printf("fuzz %-28s %7ld cases: paths unconstrained %.3f, minimiser %.3f, linear term %.3f, invalid %.3f; "
              "status converged %.3f, max_iterations %.4f, solved_inaccurate %.4f; starved caps: max_iterations %.3f\n",
              name, cases, unconstrained, minimiser, linear_term, invalid,
              share(statuses[static_cast<std::size_t>(runtime::SolveStatus::kConverged)], normal_cases),
              share(statuses[static_cast<std::size_t>(runtime::SolveStatus::kMaxIterations)], normal_cases),
              share(statuses[static_cast<std::size_t>(runtime::SolveStatus::kSolvedInaccurate)], normal_cases), capped);
  CHECK(failures == 0);
  CHECK(unconstrained >= minimum.unconstrained);
  CHECK(minimiser >= minimum.minimiser);
  CHECK(linear_term >= minimum.linear_term);
  CHECK(invalid >= minimum.invalid);
  CHECK(capped >= minimum.capped_when_starved);
}

// Double controllers: every path. Float controllers never take the minimiser path (its a-priori
// term is not rigorous in float), so their minimum there is 0.
// Measured at 2026-12-17 (smallest over the double controllers): unconstrained 0.081, minimiser
// 0.083, linear term 0.050, invalid 0.229, capped when starved 0.451; float: 0.301, –, 0.470,
// 0.229, 0.466.
constexpr PathShares kDouble{0.04, 0.04, 0.025, 0.1, 0.2};
constexpr PathShares kFloat{0.15, 0.0, 0.2, 0.1, 0.2};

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

}  // namespace
}  // namespace holdfast::fuzz
