// holdfast-bench-horizon: the cost of the dense condensed formulation against the horizon. The
// generated koch2017 (6 inputs) and BlueROV2 Heavy (8 inputs) controllers at N = 10 (checked in)
// and at N = 20, 40 (bench/horizon/*.toml, generated at build time; N = 40 for the BlueROV2 and
// N = 80 for either are refused by the generator's 240-variable limit): the cold step over 40
// seeded recovery states (±1.5 m, ±20° in every pose coordinate, no disturbance), the median of
// 30 repetitions each; the median and worst over the states, in µs and in units of one 60×60
// fixed-size mat-vec timed in the same run; how many steps ended at an iteration cap.
// Usage: holdfast-bench-horizon   (pin it: taskset -c 1 …). docs/solver.md §4b.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include "bluerov2_heavy/bluerov2_heavy.hpp"
#include "bluerov2_heavy_n20/bluerov2_heavy_n20.hpp"
#include "koch2017/koch2017.hpp"
#include "koch2017_n20/koch2017_n20.hpp"
#include "koch2017_n40/koch2017_n40.hpp"
#include "step_timing.hpp"

namespace {

using holdfast::bench::Clock;
using holdfast::bench::Median;

template <typename Controller>
void Measure(double mv) {
  using State = typename Controller::StateVector;
  auto workspace = std::make_unique<typename Controller::Workspace>();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> position(-1.5, 1.5), angle(-0.35, 0.35);
  std::vector<double> medians;
  int capped = 0;
  for (int s = 0; s < 40; ++s) {
    State x = State::Zero();
    for (int i = 6; i < 9; ++i) x(i) = position(rng);  // x, y, z
    for (int i = 9; i < 12; ++i) x(i) = angle(rng);    // φ, θ, ψ
    const typename Controller::PreviewMatrix preview = Controller::PreviewMatrix::Zero();
    typename Controller::InputVector thrust;
    holdfast::runtime::StepInfo info;
    std::vector<double> times;
    for (int r = 0; r < 30; ++r) {
      Controller::Reset(*workspace);
      const auto t0 = Clock::now();
      info = Controller::Step(x, State::Zero(), preview, *workspace, thrust);
      times.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    }
    medians.push_back(Median(times));
    capped += info.status == holdfast::runtime::SolveStatus::kMaxIterations ? 1 : 0;
  }
  const double median = Median(medians), worst = *std::max_element(medians.begin(), medians.end());
  std::printf("%-20s %3d %4d %9zu | %9.1f %9.1f | %8.0f %8.0f | %2d/40\n", Controller::kName, Controller::kHorizon,
              Controller::kNumDecisionVariables, sizeof(typename Controller::Workspace), median * 1e6, worst * 1e6,
              median / mv, worst / mv, capped);
}

}  // namespace

int main() {
  const double mv = holdfast::bench::MatVecSeconds(holdfast::generated::koch2017::problem().hessian);
  std::printf("holdfast-bench-horizon: cold step over 40 seeded recovery states; mv = one 60x60 mat-vec (%.3f us)\n\n",
              mv * 1e6);
  std::printf("%-20s %3s %4s %9s | %9s %9s | %8s %8s | %s\n", "controller", "N", "Nz", "RAM B", "median us", "worst us",
              "med mv", "worst mv", "capped");
  Measure<holdfast::generated::koch2017::Descriptor>(mv);
  Measure<holdfast::generated::koch2017_n20::Descriptor>(mv);
  Measure<holdfast::generated::koch2017_n40::Descriptor>(mv);
  Measure<holdfast::generated::bluerov2_heavy::Descriptor>(mv);
  Measure<holdfast::generated::bluerov2_heavy_n20::Descriptor>(mv);
  return 0;
}
