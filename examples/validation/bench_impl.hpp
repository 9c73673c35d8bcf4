#pragma once
/// @file
/// Timing a generated controller's Step on the samples a closed-loop run recorded
/// (holdfast-validate --bench): every recorded step `repetitions` times, cold (Reset before each)
/// and in the recorded order with the warm start carried from step to step, the median of each
/// step's timings kept; the unit "mv" is one Nz × Nz double mat-vec timed in the same process.
/// Included by closed_loop_impl.hpp.

#include <algorithm>
#include <chrono>
#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "holdfast/runtime/mpc_step.hpp"
#include "registry.hpp"

namespace holdfast::validation::detail {

inline double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// One Nz × Nz mat-vec in double [µs], median of `repetitions` batches.
inline double MatVecMicroseconds(int nz, int repetitions) {
  const Eigen::MatrixXd m = Eigen::MatrixXd::Random(nz, nz);
  Eigen::VectorXd v = Eigen::VectorXd::Random(nz), out(nz);
  constexpr int kBatch = 64;
  std::vector<double> times;
  for (int r = 0; r < repetitions; ++r) {
    const auto start = std::chrono::steady_clock::now();
    for (int b = 0; b < kBatch; ++b) {
      out.noalias() = m * v;
      v(b % nz) += 1e-300 * out(0);  // a dependency, so the loop is not folded
    }
    const auto stop = std::chrono::steady_clock::now();
    times.push_back(std::chrono::duration<double, std::micro>(stop - start).count() / kBatch);
  }
  return Median(times);
}

template <typename D>
BenchFigures Bench(const RunResult& run, int repetitions) {
  using Scalar = typename D::Scalar;
  struct Arguments {
    typename D::StateVector x, reference;
    typename D::PreviewMatrix preview;
  };
  std::vector<Arguments> steps;
  for (const SampleRecord& r : run.samples) {
    if (r.inputs.size() != static_cast<size_t>(2 * D::kNumStates + D::kNumPreviewed * D::kHorizon)) continue;
    Arguments a;
    size_t k = 0;
    for (int i = 0; i < D::kNumStates; ++i) a.x(i) = static_cast<Scalar>(r.inputs[k++]);
    for (int i = 0; i < D::kNumStates; ++i) a.reference(i) = static_cast<Scalar>(r.inputs[k++]);
    for (int j = 0; j < D::kHorizon; ++j) {
      for (int i = 0; i < D::kNumPreviewed; ++i) a.preview(i, j) = static_cast<Scalar>(r.inputs[k++]);
    }
    steps.push_back(a);
  }
  BenchFigures f;
  f.steps = static_cast<int>(steps.size());
  f.repetitions = repetitions;
  f.matvec_us = MatVecMicroseconds(D::kNumDecisionVariables, std::max(repetitions, 25));
  if (steps.empty()) return f;
  auto workspace = std::make_unique<typename D::Workspace>();
  typename D::InputVector thrust;
  const auto time_step = [&](const Arguments& a, runtime::StepInfo& info) {
    const auto start = std::chrono::steady_clock::now();
    info = D::Step(a.x, a.reference, a.preview, *workspace, thrust);
    const auto stop = std::chrono::steady_clock::now();
    return std::chrono::duration<double, std::micro>(stop - start).count();
  };
  std::vector<std::vector<double>> cold(steps.size()), sequence(steps.size());
  std::vector<bool> capped(steps.size(), false);
  runtime::StepInfo info;
  for (int r = 0; r < repetitions; ++r) {
    for (size_t k = 0; k < steps.size(); ++k) {
      D::Reset(*workspace);
      cold[k].push_back(time_step(steps[k], info));
    }
    D::Reset(*workspace);
    for (size_t k = 0; k < steps.size(); ++k) {
      sequence[k].push_back(time_step(steps[k], info));
      if (info.status == runtime::SolveStatus::kMaxIterations) capped[k] = true;
    }
  }
  // The worst case: a tolerance no certificate reaches runs every solve to both caps (as the
  // target images do), on the same samples in sequence.
  typename D::Problem capped_problem = D::problem();
  capped_problem.tolerance = std::numeric_limits<Scalar>::min();
  capped_problem.hessian_norm = Scalar(0);
  std::vector<std::vector<double>> at_caps(steps.size());
  for (int r = 0; r < repetitions; ++r) {
    D::Reset(*workspace);
    for (size_t k = 0; k < steps.size(); ++k) {
      const auto start = std::chrono::steady_clock::now();
      info = runtime::MpcStep(capped_problem, steps[k].x, steps[k].reference, steps[k].preview, *workspace, thrust);
      const auto stop = std::chrono::steady_clock::now();
      at_caps[k].push_back(std::chrono::duration<double, std::micro>(stop - start).count());
    }
  }
  std::vector<double> cold_medians, sequence_medians, cap_medians;
  for (const auto& t : at_caps) cap_medians.push_back(Median(t));
  f.forced_caps_median_us = Median(cap_medians);
  f.forced_caps_max_us = *std::max_element(cap_medians.begin(), cap_medians.end());
  for (size_t k = 0; k < steps.size(); ++k) {
    cold_medians.push_back(Median(cold[k]));
    sequence_medians.push_back(Median(sequence[k]));
    if (capped[k]) {
      ++f.capped_steps;
      f.capped_max_us = std::max(f.capped_max_us, sequence_medians.back());
    }
  }
  f.cold_median_us = Median(cold_medians);
  f.cold_max_us = *std::max_element(cold_medians.begin(), cold_medians.end());
  f.sequence_median_us = Median(sequence_medians);
  f.sequence_max_us = *std::max_element(sequence_medians.begin(), sequence_medians.end());
  return f;
}

}  // namespace holdfast::validation::detail
