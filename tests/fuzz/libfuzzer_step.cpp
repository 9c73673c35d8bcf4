// libFuzzer target (clang -fsanitize=fuzzer,address,undefined): scripts/fuzz builds and runs it.
#include <cstdlib>
#include <memory>

#include "controllers.hpp"
#include "step_fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using holdfast::fuzz::Koch2017;
  using holdfast::fuzz::Koch2017OffsetFreeLagged;
  // One workspace per controller across inputs, so warm starts and observer state carry over
  // as they do onboard; the first byte picks the controller and whether to reset.
  static auto plain = std::make_unique<Koch2017::Workspace>();
  static auto lagged = std::make_unique<Koch2017OffsetFreeLagged::Workspace>();
  if (size == 0) return 0;
  const std::uint8_t selector = data[0];
  if (selector & 0x80) {
    holdfast::runtime::MpcReset(*plain);
    holdfast::runtime::MpcReset(*lagged);
  }
  const bool ok = (selector & 1) ? holdfast::fuzz::CheckStep<Koch2017OffsetFreeLagged>(data + 1, size - 1, *lagged)
                                 : holdfast::fuzz::CheckStep<Koch2017>(data + 1, size - 1, *plain);
  if (!ok) std::abort();
  return 0;
}
