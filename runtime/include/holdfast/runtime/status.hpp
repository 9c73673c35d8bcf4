#pragma once
/// @file
/// Outcome of one onboard solve: a status value (never an exception) and the solver's counters.

#include <cstdint>

namespace holdfast::runtime {

/// What a solve returned. The output vector is within [lb, ub] and finite in every case.
enum class SolveStatus : std::uint8_t {
  kConverged,      ///< error bound ‖U − U*‖₂ ≤ settings.tolerance (see SolveInfo::optimality)
  kMaxIterations,  ///< an iteration cap was hit; output is the feasible iterate with the smallest
                   ///< error bound seen, safe to apply; SolveInfo::optimality bounds its error
  kInvalidInput,   ///< non-finite or too large input, lb > ub, or invalid data/settings;
                   ///< output is the documented safe value (box projection of 0)
};

/// Short name for logs (no std::string, no allocation).
[[nodiscard]] constexpr const char* ToString(SolveStatus status) noexcept {
  switch (status) {
    case SolveStatus::kConverged: return "converged";
    case SolveStatus::kMaxIterations: return "max_iterations";
    case SolveStatus::kInvalidInput: return "invalid_input";
  }
  return "unknown";
}

/// Counters and the certified accuracy of one solve.
struct SolveInfo {
  SolveStatus status{SolveStatus::kInvalidInput};
  int newton_iterations{0};    ///< equality-QP (face) solves, all phases; 0 when Phase 1 finished
  int gradient_iterations{0};  ///< fast-gradient iterations (Phase 3)
  /// Computed bound on ‖U − U*‖₂ in input units (here newtons), rigorous up to the rounding of
  /// the gradient HU + f (docs/solver.md §2). +infinity on kInvalidInput.
  double optimality{0.0};
};

}  // namespace holdfast::runtime
