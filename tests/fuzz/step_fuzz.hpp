#pragma once
// One fuzz case for a generated controller's step: bytes → state, reference, preview, and the
// caller-writable memory of the workspace (a possibly corrupted warm start, a possibly absurd
// previous thrust); the step's contract is checked (runtime/include/holdfast/runtime/mpc_step.hpp,
// docs/reliability.md §1):
//   - no crash; thrust finite and within the absolute bounds;
//   - with a rate limit, |thrust − F[k−1]| ≤ Δ for F[k−1] the sanitised previous thrust (non-finite
//     → trim, clamped into the absolute bounds);
//   - status kInvalidInput (and path kInvalidInput) exactly when a state, reference or preview
//     entry is non-finite or above kSignalLimit in magnitude; never because of the workspace;
//   - a converged step's bound is within the tolerance, a capped one's is finite.
// Shared by the libFuzzer target (clang) and the seeded random driver (any compiler).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>

#include "holdfast/runtime/mpc_step.hpp"

namespace holdfast::fuzz {

/// Reads doubles from the byte stream: each entry takes one selector byte, which picks a special
/// value (NaN, ±Inf, ±1e300, a denormal, a huge pose, ±kSignalLimit at the edge), a value of the
/// operating regime or near station, or reads 8 raw bytes.
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  double Next() {
    const std::uint8_t selector = Byte();
    switch (selector % 16) {
      case 0: return std::numeric_limits<double>::quiet_NaN();
      case 1: return (selector & 0x10) ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity();
      case 2: return (selector & 0x10) ? 1e300 : -1e300;
      case 3: return (selector & 0x10) ? 4.9e-324 : -2.2e-308;  // denormals
      case 4: return (selector & 0x10) ? 9.9e5 : -9.9e5;          // huge but valid pose
      case 5: return (selector & 0x10) ? runtime::kSignalLimit : -runtime::kSignalLimit;  // at the edge: valid
      case 6: return (selector & 0x10) ? std::nextafter(runtime::kSignalLimit, 2e6) : -std::nextafter(runtime::kSignalLimit, 2e6);
      case 7: case 8: {  // the operating regime
        const double unit = static_cast<double>(Byte()) / 255.0 - 0.5;
        return unit * ((selector & 0x10) ? 0.2 : 2.0);
      }
      case 9: {  // near station
        const double unit = static_cast<double>(Byte()) / 255.0 - 0.5;
        return unit * ((selector & 0x10) ? 2e-4 : 2e-3);
      }
      default: {
        std::uint64_t bits = 0;
        for (int k = 0; k < 8; ++k) bits |= static_cast<std::uint64_t>(Byte()) << (8 * k);
        double value;
        std::memcpy(&value, &bits, sizeof value);
        return value;
      }
    }
  }

 private:
  std::uint8_t Byte() { return position_ < size_ ? data_[position_++] : 0; }
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t position_ = 0;
};

inline bool ValidSignal(double v) { return v >= -runtime::kSignalLimit && v <= runtime::kSignalLimit; }

/// What one case did, for the driver's path statistics.
struct CaseOutcome {
  bool ok = true;
  runtime::StepPath path = runtime::StepPath::kInvalidInput;
  runtime::SolveStatus status = runtime::SolveStatus::kInvalidInput;
};

/// Runs one case on `problem` (a generated controller's, or a copy with other caps) with the
/// entries in the order state, reference, preview, warm start, previous thrust; returns whether
/// the contract held (after printing why not) and the path and status.
template <typename Problem>
CaseOutcome CheckStep(const Problem& problem, const std::uint8_t* data, std::size_t size,
                      typename Problem::Workspace& workspace) {
  using Scalar = typename Problem::Scalar;
  const Problem& p = problem;
  ByteReader in(data, size);
  typename Problem::StateVector x, reference;
  typename Problem::PreviewMatrix preview;
  bool expect_invalid = false;
  // States and references are drawn around the operating point (near station means near x_p; a
  // lagged model's delivered thrusts sit at the trim there).
  auto fill = [&](auto& v, bool around_operating_point) {
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      const double offset = around_operating_point ? static_cast<double>(p.operating_state[i]) : 0.0;
      v(i) = static_cast<Scalar>(in.Next() + offset);
      if (!ValidSignal(static_cast<double>(v(i)))) expect_invalid = true;
    }
  };
  fill(x, true);
  fill(reference, true);
  fill(preview, false);
  // The caller-writable memory, corrupted on some cases as memory corruption or a caller's bug
  // would: the warm start (every 7th entry) and the previous thrust (every entry).
  const double warm = in.Next();
  if (workspace.has_solution && !(std::isfinite(warm) && std::fabs(warm) < 1.0)) {
    for (Eigen::Index i = 0; i < workspace.solution.size(); i += 7) workspace.solution(i) = static_cast<Scalar>(warm);
  }
  const double previous_value = in.Next();
  if (!(std::isfinite(previous_value) && std::fabs(previous_value) < 1.0)) {
    workspace.previous_thrust.setConstant(static_cast<Scalar>(previous_value));
    workspace.has_previous_thrust = true;
  }
  // F[k−1] as the contract defines it.
  double previous[Problem::kNumInputs];
  for (int i = 0; i < Problem::kNumInputs; ++i) {
    const double stored = static_cast<double>(workspace.previous_thrust(i));
    const double trim = static_cast<double>(p.trim_input[i]);
    const double value = workspace.has_previous_thrust && std::isfinite(stored) ? stored : trim;
    previous[i] = std::min(static_cast<double>(p.input_upper[i]), std::max(static_cast<double>(p.input_lower[i]), value));
  }
  typename Problem::InputVector thrust;
  const runtime::StepInfo info = runtime::MpcStep(p, x, reference, preview, workspace, thrust);
  CaseOutcome outcome;
  outcome.path = info.path;
  outcome.status = info.status;
  const bool invalid = info.status == runtime::SolveStatus::kInvalidInput;
  bool& ok = outcome.ok;
  for (int i = 0; i < Problem::kNumInputs; ++i) {
    const double u = static_cast<double>(thrust(i));
    if (!std::isfinite(u) || u < static_cast<double>(p.input_lower[i]) || u > static_cast<double>(p.input_upper[i])) {
      std::fprintf(stderr, "fuzz: thrust %d = %g outside [%g, %g]\n", i, u, static_cast<double>(p.input_lower[i]),
                   static_cast<double>(p.input_upper[i]));
      ok = false;
    }
    if (p.rate_limit != nullptr) {
      const double limit = static_cast<double>(p.rate_limit[i]);
      if (std::fabs(u - previous[i]) > limit * (1.0 + 1e-6) + 1e-6 * (1.0 + std::fabs(previous[i]))) {
        std::fprintf(stderr, "fuzz: thrust %d moved %g from %g, rate limit %g\n", i, u - previous[i], previous[i], limit);
        ok = false;
      }
    }
  }
  if (invalid != expect_invalid || invalid != (info.path == runtime::StepPath::kInvalidInput)) {
    std::fprintf(stderr, "fuzz: status %s, path %s, but the inputs are %s\n", runtime::ToString(info.status),
                 runtime::ToString(info.path), expect_invalid ? "invalid" : "valid");
    ok = false;
  }
  if (info.status == runtime::SolveStatus::kConverged && !(info.optimality <= static_cast<double>(p.tolerance))) {
    std::fprintf(stderr, "fuzz: converged with bound %g above the tolerance %g\n", info.optimality,
                 static_cast<double>(p.tolerance));
    ok = false;
  }
  if (!invalid && !std::isfinite(info.optimality)) {
    std::fprintf(stderr, "fuzz: status %s with a non-finite bound\n", runtime::ToString(info.status));
    ok = false;
  }
  return outcome;
}

}  // namespace holdfast::fuzz
