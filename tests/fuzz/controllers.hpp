#pragma once
// Every generated controller under fuzz, as (name, problem data): the driver calls
// runtime::MpcStep on the problem directly, so it can also run a copy with starved caps.
#include "bluerov2_heavy/bluerov2_heavy.hpp"
#include "bluerov2_heavy_offset_free/bluerov2_heavy_offset_free.hpp"
#include "koch2017/koch2017.hpp"
#include "koch2017_float/koch2017_float.hpp"
#include "koch2017_lagged/koch2017_lagged.hpp"
#include "koch2017_offset_free/koch2017_offset_free.hpp"
#include "koch2017_offset_free_lagged/koch2017_offset_free_lagged.hpp"

namespace holdfast::fuzz {

template <typename ProblemType, const ProblemType& (*GetProblem)() noexcept>
struct Controller {
  using Problem = ProblemType;
  using Workspace = typename Problem::Workspace;
  static const Problem& problem() noexcept { return GetProblem(); }
};

namespace g = generated;
using Koch2017 = Controller<g::koch2017::Problem, &g::koch2017::problem>;
using Koch2017Float = Controller<g::koch2017_float::Problem, &g::koch2017_float::problem>;
using Koch2017Lagged = Controller<g::koch2017_lagged::Problem, &g::koch2017_lagged::problem>;
using Koch2017OffsetFree = Controller<g::koch2017_offset_free::Problem, &g::koch2017_offset_free::problem>;
using Koch2017OffsetFreeLagged = Controller<g::koch2017_offset_free_lagged::Problem, &g::koch2017_offset_free_lagged::problem>;
using Bluerov2Heavy = Controller<g::bluerov2_heavy::Problem, &g::bluerov2_heavy::problem>;
using Bluerov2HeavyOffsetFree = Controller<g::bluerov2_heavy_offset_free::Problem, &g::bluerov2_heavy_offset_free::problem>;

}  // namespace holdfast::fuzz
