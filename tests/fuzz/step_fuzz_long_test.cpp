// The long run of the seeded fuzz driver (step_fuzz_driver.hpp): 10⁶ cases over the four
// constrained controllers, other seeds than the every-run cases of step_fuzz_test.cpp. About 4 min
// of CPU in Release on the 2-core machine (≈ 0.1 ms a case for the koch2017 ones, 0.8 ms for the
// BlueROV2 arm envelope: 80 variables, 60 rows, 30 slacks), so it is its own executable, registered
// with the ctest label "long" (ctest -LE long leaves it out) and only in full-count builds
// (tests/fuzz/CMakeLists.txt, HOLDFAST_FUZZ_LONG_TESTS).
#include <doctest/doctest.h>

#include "controllers.hpp"
#include "step_fuzz_driver.hpp"

namespace holdfast::fuzz {
namespace {

TEST_CASE("fuzz long: koch2017_pitch_envelope keeps the constrained contract on 300000 seeded cases (x HOLDFAST_FUZZ_CASES_PERCENT %)") {
  RowsCampaign<Koch2017PitchEnvelope>("koch2017_pitch_envelope", 60u, Scaled(300000), kSoftRowsMinimum, kPitchEnvelope);
}
TEST_CASE("fuzz long: koch2017_depth_ceiling keeps the constrained contract on 300000 seeded cases (x HOLDFAST_FUZZ_CASES_PERCENT %)") {
  RowsCampaign<Koch2017DepthCeiling>("koch2017_depth_ceiling", 61u, Scaled(300000), kHardRowsMinimum, kDepthCeiling);
}
TEST_CASE("fuzz long: bluerov2_heavy_arm_envelope keeps the constrained contract on 150000 seeded cases (x HOLDFAST_FUZZ_CASES_PERCENT %)") {
  RowsCampaign<Bluerov2HeavyArmEnvelope>("bluerov2_heavy_arm_envelope", 62u, Scaled(150000), kSoftRowsMinimum, kArmEnvelope);
}
TEST_CASE("fuzz long: koch2017_pitch_envelope_float keeps the constrained contract on 250000 seeded cases (x HOLDFAST_FUZZ_CASES_PERCENT %)") {
  RowsCampaign<Koch2017PitchEnvelopeFloat>("koch2017_pitch_envelope_float", 63u, Scaled(250000), kSoftRowsMinimum, kPitchEnvelope);
}

}  // namespace
}  // namespace holdfast::fuzz
