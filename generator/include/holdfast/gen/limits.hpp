#pragma once
/// @file
/// Documented size limits of the generator (docs/spec.md, "Limits").

namespace holdfast::gen {

/// Largest condensed problem N·nu. The emitted Hessian and its inverse are dense N·nu × N·nu
/// arrays: at 240 variables each takes 450 KiB in double, already more than most
/// microcontrollers' flash can spare, and the runtime's per-iteration cost grows with the square.
inline constexpr int kMaxDecisionVariables = 240;

/// Largest iteration cap accepted for either solver phase.
inline constexpr long kMaxSolverIterations = 100000;

}  // namespace holdfast::gen
