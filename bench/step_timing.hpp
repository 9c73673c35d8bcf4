#pragma once
// Timing helpers of the hand-timed benchmarks (bench_sequence.cpp, bench_horizon.cpp): the median
// of a sample and the mat-vec unit they report in, timed in the same run.
#include <algorithm>
#include <chrono>
#include <vector>

#include <Eigen/Core>

namespace holdfast::bench {

using Clock = std::chrono::steady_clock;

/// The median (the mean of the two middle values for an even count); v must not be empty.
inline double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// One 60×60 fixed-size mat-vec with `hessian` (60·60 doubles) [s], the median of 2000 blocks of 100.
inline double MatVecSeconds(const double* hessian) {
  const Eigen::Map<const Eigen::Matrix<double, 60, 60>> h(hessian);
  Eigen::Matrix<double, 60, 1> x = Eigen::Matrix<double, 60, 1>::Constant(0.5), y;
  std::vector<double> blocks;
  for (int b = 0; b < 2000; ++b) {
    const auto t0 = Clock::now();
    for (int i = 0; i < 100; ++i) {
      y.noalias() = h * x;
      x(0) = y(1) * 1e-9 + 0.5;
    }
    blocks.push_back(std::chrono::duration<double>(Clock::now() - t0).count() / 100.0);
  }
  volatile double sink = x(0);
  (void)sink;
  return Median(blocks);
}

}  // namespace holdfast::bench
