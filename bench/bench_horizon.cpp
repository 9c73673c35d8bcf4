// holdfast-bench-horizon: the cost of the dense condensed formulation against the horizon. The
// generated koch2017 (6 inputs) and BlueROV2 Heavy (8 inputs) controllers at N = 10 (checked in)
// and at N = 20, 40 (bench/horizon/*.toml, generated at build time; N = 40 for the BlueROV2 and
// N = 80 for either are refused by the generator's 240-variable limit), and at N = 80 with move
// blocking (10 blocks: specs/bluerov2_heavy_long.toml, bench/horizon/koch2017_n80_blocked.toml,
// as many variables as at N = 10): the cold step over 40
// seeded recovery states (±1.5 m, ±20° in every pose coordinate, no disturbance), the median of
// 30 repetitions each; the median and worst over the states, in µs and in units of one 60×60
// fixed-size mat-vec timed in the same run; how many steps ended at an iteration cap and how many
// as solved-inaccurate (the data's rounding alone above the tolerance: cond(H) grows with long blocks).
// Usage: holdfast-bench-horizon [results.csv]   (pin it: taskset -c 1 …); the CSV is what
// bench/plot_horizon.py draws (docs/horizon_cost.svg). docs/solver.md §4b.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include "bluerov2_heavy/bluerov2_heavy.hpp"
#include "bluerov2_heavy_long/bluerov2_heavy_long.hpp"
#include "bluerov2_heavy_n20/bluerov2_heavy_n20.hpp"
#include "koch2017/koch2017.hpp"
#include "koch2017_n20/koch2017_n20.hpp"
#include "koch2017_n40/koch2017_n40.hpp"
#include "koch2017_n80_blocked/koch2017_n80_blocked.hpp"
#include "step_timing.hpp"

namespace {

using holdfast::bench::Clock;
using holdfast::bench::Median;

template <typename Controller>
void Measure(double mv, std::FILE* csv) {
  using State = typename Controller::StateVector;
  auto workspace = std::make_unique<typename Controller::Workspace>();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> position(-1.5, 1.5), angle(-0.35, 0.35);
  std::vector<double> medians;
  int capped = 0, inaccurate = 0;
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
    inaccurate += info.status == holdfast::runtime::SolveStatus::kSolvedInaccurate ? 1 : 0;
  }
  const double median = Median(medians), worst = *std::max_element(medians.begin(), medians.end());
  std::printf("%-20s %3d %3d %4d %9zu | %9.1f %9.1f | %8.0f %8.0f | %2d/40 %2d/40\n", Controller::kName, Controller::kHorizon,
              Controller::Problem::kNumBlocks, Controller::kNumDecisionVariables, sizeof(typename Controller::Workspace),
              median * 1e6, worst * 1e6, median / mv, worst / mv, capped, inaccurate);
  if (csv != nullptr) {
    std::fprintf(csv, "%s,%d,%d,%d,%zu,%.3f,%.3f,%.1f,%.1f,%d,%d\n", Controller::kName, Controller::kHorizon,
                 Controller::Problem::kNumBlocks, Controller::kNumDecisionVariables, sizeof(typename Controller::Workspace),
                 median * 1e6, worst * 1e6, median / mv, worst / mv, capped, inaccurate);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::FILE* csv = argc > 1 ? std::fopen(argv[1], "w") : nullptr;
  if (argc > 1 && csv == nullptr) {
    std::fprintf(stderr, "holdfast-bench-horizon: cannot write %s\n", argv[1]);
    return 1;
  }
  if (csv != nullptr) std::fprintf(csv, "controller,N,blocks,Nz,workspace_bytes,median_us,worst_us,median_mv,worst_mv,capped,inaccurate\n");
  const double mv = holdfast::bench::MatVecSeconds(holdfast::generated::koch2017::problem().hessian);
  std::printf("holdfast-bench-horizon: cold step over 40 seeded recovery states; mv = one 60x60 mat-vec (%.3f us)\n\n",
              mv * 1e6);
  std::printf("%-20s %3s %3s %4s %9s | %9s %9s | %8s %8s | %s %s\n", "controller", "N", "Nb", "Nz", "RAM B", "median us",
              "worst us", "med mv", "worst mv", "capped", "inaccurate");
  Measure<holdfast::generated::koch2017::Descriptor>(mv, csv);
  Measure<holdfast::generated::koch2017_n20::Descriptor>(mv, csv);
  Measure<holdfast::generated::koch2017_n40::Descriptor>(mv, csv);
  Measure<holdfast::generated::koch2017_n80_blocked::Descriptor>(mv, csv);
  Measure<holdfast::generated::bluerov2_heavy::Descriptor>(mv, csv);
  Measure<holdfast::generated::bluerov2_heavy_n20::Descriptor>(mv, csv);
  Measure<holdfast::generated::bluerov2_heavy_long::Descriptor>(mv, csv);
  if (csv != nullptr) std::fclose(csv);
  return 0;
}
