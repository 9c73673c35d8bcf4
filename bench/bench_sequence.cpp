// holdfast-bench-sequence: the generated koch2017 step in sequence on the recorded closed-loop
// runs (bench/closed_loop_sequences.hpp, tests/data/qp_sequences): every sample's step timed on
// its own, either cold (Reset() before each step: no warm start, no hot start) or in sequence
// (one workspace across the samples, as onboard: the shifted warm start and the solver's hot
// start), the two modes interleaved repetition by repetition; in units of one 60×60 fixed-size
// mat-vec timed in the same run. Stateful sequences are timed with steady_clock per step rather
// than with Google Benchmark, whose loop would repeat one sample from one state.
// Usage: holdfast-bench-sequence [repetitions, default 300]   (pin it: taskset -c 1 …)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "closed_loop_sequences.hpp"
#include "step_timing.hpp"

namespace {

namespace koch = holdfast::generated::koch2017;
using holdfast::bench::Clock;
using holdfast::bench::Median;

struct Sample {
  koch::StateVector state;
  koch::PreviewMatrix preview;
};

int ActiveBounds(const koch::Workspace& w) {
  int active = 0;
  for (int i = 0; i < 60; ++i) active += (w.solution(i) <= w.lower(i) || w.solution(i) >= w.upper(i)) ? 1 : 0;
  return active;
}

}  // namespace

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::atoi(argv[1]) : 300;
  if (repetitions < 1) {
    std::fprintf(stderr, "holdfast-bench-sequence: repetitions must be a positive integer (got '%s')\n", argv[1]);
    return 2;
  }
  const double mv = holdfast::bench::MatVecSeconds(koch::problem().hessian);
  std::printf("holdfast-bench-sequence: koch2017 step per sample, median of %d repetitions, in mv = one 60x60 "
              "mat-vec of this run (%.3f us)\n\n", repetitions, mv * 1e6);
  std::printf("%-18s %3s %6s | %8s %8s %6s | %s\n", "sample", "k", "active", "cold mv", "seq mv", "ratio",
              "in sequence: hot start, dual active-set iterations (cold)");
  std::vector<double> band_cold, band_sequence;
  std::vector<std::string> summary;
  auto workspace = std::make_unique<koch::Workspace>();
  koch::InputVector thrust;
  for (const auto& s : holdfast::bench::RecordedSequences()) {
    std::vector<Sample> samples;
    holdfast::bench::RunClosedLoopSequence(
        s, [&](int, double, const auto& x, const auto& preview, const auto&) { samples.push_back({x, preview}); });
    const std::size_t n = samples.size();
    std::vector<std::vector<double>> cold(n), sequence(n);
    std::vector<int> active(n), hot(n), iterations_sequence(n), iterations_cold(n);
    for (int r = 0; r < repetitions; ++r) {
      for (int mode = 0; mode < 2; ++mode) {
        koch::Reset(*workspace);
        for (std::size_t k = 0; k < n; ++k) {
          if (mode == 0) koch::Reset(*workspace);
          const auto t0 = Clock::now();
          const auto info = koch::Step(samples[k].state, koch::StateVector::Zero(), samples[k].preview, *workspace, thrust);
          const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
          (mode == 0 ? cold : sequence)[k].push_back(seconds / mv);
          if (r == 0 && mode == 0) {
            active[k] = ActiveBounds(*workspace);
            iterations_cold[k] = info.newton_iterations;
          }
          if (r == 0 && mode == 1) {
            hot[k] = info.hot_start_accepted ? 1 : 0;
            iterations_sequence[k] = info.newton_iterations;
          }
        }
      }
    }
    std::vector<double> cold_medians, sequence_medians, ratios;
    for (std::size_t k = 0; k < n; ++k) {
      const double c = Median(cold[k]), q = Median(sequence[k]);
      cold_medians.push_back(c);
      sequence_medians.push_back(q);
      ratios.push_back(q / c);
      if (active[k] >= 20 && active[k] <= 50) {
        band_cold.push_back(c);
        band_sequence.push_back(q);
      }
      std::printf("%-18s %3zu %6d | %8.1f %8.1f %6.2f | %s %2d (%2d)\n", s.name.c_str(), k, active[k], c, q, q / c,
                  hot[k] ? "hot " : "cold", iterations_sequence[k], iterations_cold[k]);
    }
    char line[256];
    std::snprintf(line, sizeof line, "%-16s %3zu | %8.1f %8.1f %6.2f | %8.1f %8.1f | %6.2f",
                  s.name.c_str(), n, Median(cold_medians), Median(sequence_medians),
                  Median(sequence_medians) / Median(cold_medians),
                  *std::max_element(cold_medians.begin(), cold_medians.end()),
                  *std::max_element(sequence_medians.begin(), sequence_medians.end()), Median(ratios));
    summary.push_back(line);
  }
  std::printf("\n%-16s %3s | %8s %8s %6s | %8s %8s | %6s\n", "sequence", "n", "cold", "seq", "ratio", "cold max",
              "seq max", "median of ratios");
  std::printf("%-16s %3s | %8s %8s %6s | %8s %8s |\n", "", "", "median", "median", "", "mv", "mv");
  for (const auto& line : summary) std::printf("%s\n", line.c_str());
  if (!band_cold.empty()) {
    std::printf("\nsamples with 20-50 active bounds (%zu): cold median %.1f worst %.1f mv; in sequence median %.1f "
                "worst %.1f mv\n", band_cold.size(), Median(band_cold),
                *std::max_element(band_cold.begin(), band_cold.end()), Median(band_sequence),
                *std::max_element(band_sequence.begin(), band_sequence.end()));
  }
  return 0;
}
