#pragma once
/// @file
/// Outcome of one onboard solve or controller step: a status value (never an exception) and the
/// solver's counters.

#include <cstdint>

namespace holdfast::runtime {

/// What a solve or a step returned. The output is within its bounds and finite in every case.
enum class SolveStatus : std::uint8_t {
  kConverged,         ///< certified error bound (SolveInfo::optimality) ≤ the tolerance (box QPs; SolveRowsQp and
                      ///< the constrained step: no row violated beyond its relative tolerance, the bound an estimate)
  kMaxIterations,     ///< an iteration cap was hit; output is the feasible iterate with the smallest
                      ///< bound seen, safe to apply; SolveInfo::optimality bounds its error
  kInvalidInput,      ///< non-finite or too large input, lb > ub, or invalid data/settings;
                      ///< output is the documented safe value
  kSolvedInaccurate,  ///< solved as far as the arithmetic can certify, but the rounding at this input
                      ///< size (of the gradient in the solver, of the data K z + k0 or f in a step)
                      ///< alone keeps the bound above the tolerance; SolveInfo::optimality includes
                      ///< it and bounds the error; safe to apply (SolveBoxQp: double only);
                      ///< SolveRowsQp: its clamped output violates a row by more than the
                      ///< feasibility tolerance (rows_qp.hpp)
  kInfeasible,        ///< hard constraint rows with no point in common with the input bounds
                      ///< (rows_qp.hpp); output within the input bounds, rows possibly violated
};

/// Short name for logs (no std::string, no allocation).
[[nodiscard]] constexpr const char* ToString(SolveStatus status) noexcept {
  switch (status) {
    case SolveStatus::kConverged: return "converged";
    case SolveStatus::kMaxIterations: return "max_iterations";
    case SolveStatus::kInvalidInput: return "invalid_input";
    case SolveStatus::kSolvedInaccurate: return "solved_inaccurate";
    case SolveStatus::kInfeasible: return "infeasible";
  }
  return "unknown";
}

/// The phase of the box-QP solver (box_qp.hpp) that ended the solve: the last one that ran.
enum class SolvePhase : std::uint8_t {
  kNone,           ///< no phase ran (kInvalidInput), or a rows solve (SolveRowsQp) ended the step
  kUnconstrained,  ///< Phase 1: −M f was inside the box (with its refinements)
  kWarmFace,       ///< Phase 2a: the warm start's face was optimal (SolveInfo::warm_face_accepted)
  kDualActiveSet,  ///< Phase 2b: the dual active set finished
  kFaceAfterCap,   ///< Phase 2b ran out of max_newton_iterations; the face of its last point was solved
  kProjection,     ///< Phase 2 did not run (a Newton cap of 0) or broke down: the projection of a start point
  kFastGradient,   ///< Phase 3: the accelerated projected gradient with its face solves
};

/// Short name for logs (no std::string, no allocation).
[[nodiscard]] constexpr const char* ToString(SolvePhase phase) noexcept {
  switch (phase) {
    case SolvePhase::kNone: return "none";
    case SolvePhase::kUnconstrained: return "unconstrained";
    case SolvePhase::kWarmFace: return "warm_face";
    case SolvePhase::kDualActiveSet: return "dual_active_set";
    case SolvePhase::kFaceAfterCap: return "face_after_cap";
    case SolvePhase::kProjection: return "projection";
    case SolvePhase::kFastGradient: return "fast_gradient";
  }
  return "unknown";
}

/// Counters and the certified accuracy of one solve.
struct SolveInfo {
  SolveStatus status{SolveStatus::kInvalidInput};
  /// Dual active-set iterations (Phase 2): each adds or drops one bound; capped by
  /// BoxQpSettings::max_newton_iterations. 0 when Phase 1 or the warm face finished. A hot start's
  /// kept bounds cost none (their factors carry over); its one test is not an iteration.
  int newton_iterations{0};
  /// Equality-QP solves on a face: Phase 1 refinements, the warm start's face, the face after a
  /// Phase 2 cap, and Phase 3's attempts (each bounded on its own, docs/solver.md §5).
  int face_solves{0};
  int gradient_iterations{0};  ///< fast-gradient iterations (Phase 3)
  /// Bound on ‖U − U*‖₂ in input units (here newtons) at the returned point: in double rigorous
  /// for the stored data, including the rounding of the computations (docs/solver.md §2); in
  /// float an estimate that leaves the rounding of the gradient out. +infinity on kInvalidInput.
  double optimality{0.0};
  /// The phase that ended the solve (the last one that ran).
  SolvePhase phase{SolvePhase::kNone};
  /// A warm start was given and its face was the optimal one (Phase 2a certified it): the solve
  /// cost one face solve. False without a warm start, or when the guess's face was wrong (then it
  /// cost about three mat-vecs, and Phase 2b started from the empty set).
  bool warm_face_accepted{false};
  /// Phase 2b started from a leading part of the previous solve's working set
  /// (BoxQpSettings::hot_start). False when none was available, or none of its leading parts had
  /// multipliers of the right sign (then Phase 2b started from the empty set; the warm face is
  /// not tried after a refused hot start).
  bool hot_start_accepted{false};
};

}  // namespace holdfast::runtime
