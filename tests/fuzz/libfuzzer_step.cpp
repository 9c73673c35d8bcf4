// libFuzzer target (clang -fsanitize=fuzzer,address,undefined): scripts/fuzz builds and runs it.
#include <cstdlib>
#include <memory>

#include "controllers.hpp"
#include "step_fuzz.hpp"

namespace {

template <typename Controller>
bool Run(const std::uint8_t* data, std::size_t size, bool reset, bool starved) {
  // One workspace per controller across inputs, so warm starts and observer state carry over
  // as they do onboard.
  static auto workspace = std::make_unique<typename Controller::Workspace>();
  if (reset) holdfast::runtime::MpcReset(*workspace);
  typename Controller::Problem problem = Controller::problem();
  if (starved) holdfast::fuzz::Starve(problem);  // a constrained controller's rows solver too
  // A constrained step's CaseOutcome::infeasible_unreported is a known finding (the reproducer in
  // step_fuzz_test.cpp), counted by the seeded driver, not a reason to stop here.
  return holdfast::fuzz::CheckStep(problem, data, size, *workspace).ok;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace holdfast::fuzz;
  if (size == 0) return 0;
  // The first byte picks the controller (low 4 bits, modulo the 11 controllers), a reset (0x80)
  // and starved caps (0x40).
  const std::uint8_t s = data[0];
  const bool reset = (s & 0x80) != 0, starved = (s & 0x40) != 0;
  ++data;
  --size;
  bool ok = true;
  switch ((s & 0x0F) % 11) {
    case 0: ok = Run<Koch2017>(data, size, reset, starved); break;
    case 1: ok = Run<Koch2017Float>(data, size, reset, starved); break;
    case 2: ok = Run<Koch2017Lagged>(data, size, reset, starved); break;
    case 3: ok = Run<Koch2017OffsetFree>(data, size, reset, starved); break;
    case 4: ok = Run<Koch2017OffsetFreeLagged>(data, size, reset, starved); break;
    case 5: ok = Run<Bluerov2Heavy>(data, size, reset, starved); break;
    case 6: ok = Run<Bluerov2HeavyOffsetFree>(data, size, reset, starved); break;
    case 7: ok = Run<Koch2017PitchEnvelope>(data, size, reset, starved); break;
    case 8: ok = Run<Koch2017DepthCeiling>(data, size, reset, starved); break;
    case 9: ok = Run<Bluerov2HeavyArmEnvelope>(data, size, reset, starved); break;
    default: ok = Run<Koch2017PitchEnvelopeFloat>(data, size, reset, starved); break;
  }
  if (!ok) std::abort();
  return 0;
}
