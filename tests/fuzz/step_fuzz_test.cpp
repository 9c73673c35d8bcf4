// Seeded random driver for the step fuzz cases (runs under g++ in every test run; the libFuzzer
// target libfuzzer_step.cpp explores the same cases coverage-guided, scripts/fuzz).
#include <doctest/doctest.h>

#include <memory>
#include <random>
#include <vector>

#include "controllers.hpp"
#include "step_fuzz.hpp"

namespace holdfast::fuzz {
namespace {

/// Byte buffers biased towards cases the solver must really work on: mostly every entry in the
/// operating regime (selector 7/8) or huge-but-valid (4/5), sometimes one special value among
/// them, sometimes fully random bytes.
class CaseGenerator {
 public:
  explicit CaseGenerator(std::uint32_t seed) : rng_(seed) {}
  const std::vector<std::uint8_t>& Next(int entries) {
    bytes_.clear();
    const int regime = static_cast<int>(rng_() % 100);
    const int special_at = regime < 80 ? -1 : static_cast<int>(rng_() % static_cast<unsigned>(entries + 1));
    for (int e = 0; e <= entries; ++e) {  // + 1 for the warm-start selector
      if (regime >= 95) {
        for (int k = 0; k < 9; ++k) bytes_.push_back(static_cast<std::uint8_t>(rng_()));
        continue;
      }
      std::uint8_t selector;
      if (e == special_at) {
        selector = static_cast<std::uint8_t>(rng_() % 7);                  // NaN, Inf, 1e300, denormal, huge, edges
      } else if (e == entries) {
        selector = static_cast<std::uint8_t>(rng_() % 8 == 0 ? 0 : 7);      // warm start: mostly honest
      } else {
        selector = static_cast<std::uint8_t>(regime < 3 ? 4 + rng_() % 2 : 7 + rng_() % 2);
      }
      selector = static_cast<std::uint8_t>(selector | (rng_() & 0x10));
      bytes_.push_back(selector);
      bytes_.push_back(static_cast<std::uint8_t>(rng_()));
      if (selector % 16 >= 9) {
        for (int k = 0; k < 7; ++k) bytes_.push_back(static_cast<std::uint8_t>(rng_()));
      }
    }
    return bytes_;
  }

 private:
  std::mt19937 rng_;
  std::vector<std::uint8_t> bytes_;
};

template <typename Controller>
void Campaign(std::uint32_t seed, long cases) {
  using Problem = typename Controller::Problem;
  const int entries = 2 * Problem::kNumStates + Problem::kNumPreviewed * Problem::kHorizon;
  auto workspace = std::make_unique<typename Controller::Workspace>();
  runtime::MpcReset(*workspace);
  CaseGenerator generator(seed);
  long failures = 0;
  for (long k = 0; k < cases; ++k) {
    const auto& bytes = generator.Next(entries);
    if (!CheckStep<Controller>(bytes.data(), bytes.size(), *workspace)) {
      if (++failures <= 5) FAIL_CHECK("contract broken at case " << k);
    }
    if (k % 1000 == 999) runtime::MpcReset(*workspace);
  }
  CHECK(failures == 0);
}

// 10⁶ cases in total (docs/reliability.md: the command for a longer run). The sanitizer build
// (scripts/test, stage 1) runs a tenth of them: instrumented code is about 10× slower there, and
// the full count runs uninstrumented in stage 2.
#ifndef HOLDFAST_FUZZ_CASES_PERCENT
#define HOLDFAST_FUZZ_CASES_PERCENT 100
#endif
constexpr long Scaled(long cases) { return cases * HOLDFAST_FUZZ_CASES_PERCENT / 100; }

TEST_CASE("fuzz: the koch2017 step keeps its contract on 600000 seeded random cases (x HOLDFAST_FUZZ_CASES_PERCENT %)") {
  Campaign<Koch2017>(2017u, Scaled(600000));
}

TEST_CASE("fuzz: the offset-free thruster-aware step keeps its contract on 400000 seeded random cases (x HOLDFAST_FUZZ_CASES_PERCENT %)") {
  Campaign<Koch2017OffsetFreeLagged>(5u, Scaled(400000));
}

}  // namespace
}  // namespace holdfast::fuzz
