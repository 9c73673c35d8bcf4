#pragma once
// The generated controllers under fuzz, behind one adapter shape for step_fuzz.hpp.
#include "koch2017/koch2017.hpp"
#include "koch2017_offset_free_lagged/koch2017_offset_free_lagged.hpp"

namespace holdfast::fuzz {

#define HOLDFAST_FUZZ_ADAPTER(Adapter, controller)                                                            \
  struct Adapter {                                                                                            \
    using Problem = generated::controller::Problem;                                                           \
    using Workspace = generated::controller::Workspace;                                                       \
    static const Problem& problem() { return generated::controller::problem(); }                              \
    static runtime::StepInfo Step(const Problem::StateVector& x, const Problem::StateVector& r,               \
                                  const Problem::PreviewMatrix& p, Workspace& w, Problem::InputVector& u) {   \
      return generated::controller::Step(x, r, p, w, u);                                                      \
    }                                                                                                         \
  }
HOLDFAST_FUZZ_ADAPTER(Koch2017, koch2017);
HOLDFAST_FUZZ_ADAPTER(Koch2017OffsetFreeLagged, koch2017_offset_free_lagged);
#undef HOLDFAST_FUZZ_ADAPTER

}  // namespace holdfast::fuzz
