#pragma once
// One fuzz case for a generated controller's Step(): bytes → state, reference, preview and a
// possibly corrupted warm start; the step's contract is checked (docs/reliability.md):
//   - no crash, thrust finite and within the absolute bounds (and the rate limit, if any);
//   - status kInvalidInput exactly when an input entry is non-finite or above kSignalLimit in
//     magnitude, or the warm start carried in the workspace is non-finite or absurd (> 1e10).
// Shared by the libFuzzer target (clang) and the seeded random driver (any compiler).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>

#include "holdfast/runtime/mpc_step.hpp"

namespace holdfast::fuzz {

/// Reads doubles from the byte stream: each entry takes one selector byte, which picks a special
/// value (NaN, ±Inf, ±1e300, a denormal, a huge pose, ±kSignalLimit at the edge) or reads 8 raw bytes.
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
      case 7: case 8: {  // small: the operating regime
        const double unit = static_cast<double>(Byte()) / 255.0 - 0.5;
        return unit * ((selector & 0x10) ? 0.2 : 2.0);
      }
      default: {
        double value;
        std::uint8_t bytes[sizeof value];
        for (std::uint8_t& b : bytes) b = Byte();
        std::memcpy(&value, bytes, sizeof value);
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

/// Runs one case; returns false (after printing why) when the contract is broken.
template <typename Controller>
bool CheckStep(const std::uint8_t* data, std::size_t size, typename Controller::Workspace& workspace) {
  using Problem = typename Controller::Problem;
  using Scalar = typename Problem::Scalar;
  const Problem& p = Controller::problem();
  ByteReader in(data, size);
  typename Problem::StateVector x, reference;
  typename Problem::PreviewMatrix preview;
  bool expect_invalid = false;
  auto fill = [&](auto& v) {
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      const double value = in.Next();
      v(i) = static_cast<Scalar>(value);
      if (!ValidSignal(static_cast<double>(v(i)))) expect_invalid = true;
    }
  };
  fill(x);
  fill(reference);
  fill(preview);
  // The warm start lives in the workspace: corrupt it on some cases, as memory corruption or a
  // caller's bug would.
  const double warm = in.Next();
  bool warm_bad = false;
  if (workspace.has_solution && std::isfinite(warm) && std::fabs(warm) < 1.0) {
    // keep the honest warm start
  } else if (workspace.has_solution) {
    for (Eigen::Index i = 0; i < workspace.solution.size(); i += 7) workspace.solution(i) = static_cast<Scalar>(warm);
    const double stored = static_cast<double>(static_cast<Scalar>(warm));
    warm_bad = !(std::fabs(stored) <= 1e10);  // BoxQpSettings::input_limit; NaN counts as bad
  }
  const typename Problem::InputVector previous = workspace.previous_thrust;
  const bool had_previous = workspace.has_previous_thrust;
  typename Problem::InputVector thrust;
  const runtime::StepInfo info = Controller::Step(x, reference, preview, workspace, thrust);
  const bool invalid = info.status == runtime::SolveStatus::kInvalidInput;
  bool ok = true;
  for (int i = 0; i < Problem::kNumInputs; ++i) {
    const double u = static_cast<double>(thrust(i));
    if (!std::isfinite(u) || u < static_cast<double>(p.input_lower[i]) || u > static_cast<double>(p.input_upper[i])) {
      std::fprintf(stderr, "fuzz: thrust %d = %g outside [%g, %g]\n", i, u, static_cast<double>(p.input_lower[i]),
                   static_cast<double>(p.input_upper[i]));
      ok = false;
    }
    if (p.rate_limit != nullptr) {
      const double before = had_previous ? static_cast<double>(previous(i)) : static_cast<double>(p.trim_input[i]);
      if (std::fabs(u - before) > static_cast<double>(p.rate_limit[i]) * (1.0 + 1e-12) + 1e-12) {
        std::fprintf(stderr, "fuzz: thrust %d moved %g, rate limit %g\n", i, u - before, static_cast<double>(p.rate_limit[i]));
        ok = false;
      }
    }
  }
  if (invalid != (expect_invalid || warm_bad)) {
    std::fprintf(stderr, "fuzz: status %s but inputs %s, warm start %s\n", runtime::ToString(info.status),
                 expect_invalid ? "invalid" : "valid", warm_bad ? "corrupt" : "fine");
    ok = false;
  }
  return ok;
}

}  // namespace holdfast::fuzz
