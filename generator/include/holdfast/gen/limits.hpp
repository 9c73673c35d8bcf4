#pragma once
/// @file
/// Documented size limits of the generator (docs/spec.md, "Limits").

namespace holdfast::gen {

/// Largest condensed problem nu·(number of blocks; N without move blocking). The emitted Hessian and its inverse are dense N·nu × N·nu
/// arrays: at 240 variables each takes 450 KiB in double, already more than most
/// microcontrollers' flash can spare, and the runtime's per-iteration cost grows with the square.
inline constexpr int kMaxDecisionVariables = 240;

/// Largest prediction horizon N. The preview map and the unconstrained map grow as N (one column
/// per previewed channel and step); the state prediction the generator forms as N².
inline constexpr int kMaxHorizonSteps = 1000;

/// Largest iteration cap accepted for either solver phase.
inline constexpr long kMaxSolverIterations = 100000;

}  // namespace holdfast::gen
