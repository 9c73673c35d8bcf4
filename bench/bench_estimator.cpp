// The multi-rate estimator (runtime/estimator.hpp) at the sizes of the generated ones: the
// thesis controller (12 states, 6 inputs, 6 previewed channels, readings up to 5 samples old)
// and the BlueROV2 with thruster lag (20 states, 8 inputs, 1 channel, up to 10). The work of a
// call depends on the sizes only, so the model is a synthetic stable one of those sizes. Each
// sample of a real loop is one EstimatorUpdate() and one EstimatorPredict(); the update costs
// one time update per sample a late reading reaches back. A 60x60 mat-vec is timed in the same
// run as the unit of docs/solver.md. Run: build/bench/holdfast-bench-estimator.
#include <cstdio>
#include <memory>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Core>

#include "holdfast/runtime/estimator.hpp"

namespace {

using holdfast::runtime::EstimatorModel;
using holdfast::runtime::EstimatorWorkspace;
using holdfast::runtime::Reading;

template <int Nx, int Nu, int Nw>
struct Synthetic {
  std::vector<double> a, b, w, e, q, p0;
  EstimatorModel<double, Nx, Nu, Nw> model;
  Synthetic() : a(Nx * Nx, 0.0), b(Nx * Nu, 0.01), w(Nx * (Nw > 0 ? Nw : 1), 0.002), e(Nx, 0.0), q(Nx * Nx, 0.0), p0(Nx, 0.01) {
    for (int i = 0; i < Nx; ++i) {
      for (int j = 0; j < Nx; ++j) a[static_cast<size_t>(i * Nx + j)] = (i == j ? 0.95 : 0.001 * ((i + 2 * j) % 7 - 3));
      q[static_cast<size_t>(i * Nx + i)] = 1e-4;
    }
    model = {a.data(), b.data(), w.data(), e.data(), q.data(), p0.data(), 0.0};
  }
};

/// One sample: six attitude/rate readings now, plus (when late > 0) two position readings taken
/// `late` samples ago; then the prediction.
template <int Nx, int Nu, int Nw, int MaxDelay>
void BM_Sample(benchmark::State& state, int late, bool predict_only) {
  const Synthetic<Nx, Nu, Nw> s;
  auto ws = std::make_unique<EstimatorWorkspace<double, Nx, Nu, Nw, MaxDelay>>();
  holdfast::runtime::EstimatorReset(s.model, EstimatorWorkspace<double, Nx, Nu, Nw, MaxDelay>::Vector::Zero(), *ws);
  const Eigen::Matrix<double, Nu, 1> u = Eigen::Matrix<double, Nu, 1>::Constant(0.5);
  const Eigen::Matrix<double, Nw, 1> w = Eigen::Matrix<double, Nw, 1>::Constant(1.0);
  for (int k = 0; k <= MaxDelay; ++k) static_cast<void>(holdfast::runtime::EstimatorPredict(s.model, u, w, *ws));  // full history
  std::vector<Reading<double>> readings;
  for (int i = 3; i < 6; ++i) readings.push_back({i, 0.001, 1e-6, 0});
  for (int i = 9; i < 12; ++i) readings.push_back({i, 0.001, 1e-6, 0});
  if (late > 0) {
    readings.push_back({6, 0.01, 4e-4, late});
    readings.push_back({7, 0.01, 4e-4, late});
  }
  int replayed = 0;
  for (auto _ : state) {
    if (!predict_only) replayed = holdfast::runtime::EstimatorUpdate(s.model, readings.data(), static_cast<int>(readings.size()), *ws).replayed_samples;
    const auto info = holdfast::runtime::EstimatorPredict(s.model, u, w, *ws);
    benchmark::DoNotOptimize(info);
    benchmark::DoNotOptimize(ws->estimate.data());
  }
  state.counters["replayed"] = replayed;
}

void BM_MatVec(benchmark::State& state) {
  Eigen::Matrix<double, 60, 60> h = Eigen::Matrix<double, 60, 60>::Identity();
  Eigen::Matrix<double, 60, 1> x = Eigen::Matrix<double, 60, 1>::Constant(0.5), y;
  for (auto _ : state) {
    y.noalias() = h * x;
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
    x(0) = y(1) * 1e-9 + 0.5;
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RegisterBenchmark("matvec/60x60", BM_MatVec);
  benchmark::RegisterBenchmark("estimator/12x6x6_d5/predict", [](benchmark::State& s) { BM_Sample<12, 6, 6, 5>(s, 0, true); });
  benchmark::RegisterBenchmark("estimator/12x6x6_d5/imu+predict", [](benchmark::State& s) { BM_Sample<12, 6, 6, 5>(s, 0, false); });
  benchmark::RegisterBenchmark("estimator/12x6x6_d5/imu+fix_3_late+predict", [](benchmark::State& s) { BM_Sample<12, 6, 6, 5>(s, 3, false); });
  benchmark::RegisterBenchmark("estimator/12x6x6_d5/imu+fix_5_late+predict", [](benchmark::State& s) { BM_Sample<12, 6, 6, 5>(s, 5, false); });
  benchmark::RegisterBenchmark("estimator/20x8x1_d10/predict", [](benchmark::State& s) { BM_Sample<20, 8, 1, 10>(s, 0, true); });
  benchmark::RegisterBenchmark("estimator/20x8x1_d10/imu+predict", [](benchmark::State& s) { BM_Sample<20, 8, 1, 10>(s, 0, false); });
  benchmark::RegisterBenchmark("estimator/20x8x1_d10/imu+fix_10_late+predict", [](benchmark::State& s) { BM_Sample<20, 8, 1, 10>(s, 10, false); });
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
