#pragma once
/// @file
/// Documented size limits of the generator (docs/spec.md, "Limits").

namespace holdfast::gen {

/// Largest condensed problem Nz = nu·(number of blocks; N without move blocking), also for a
/// constrained controller's QP in [U; slacks]. The emitted Hessians and inverses are dense Nz × Nz
/// arrays: at 240 variables each takes 450 KiB in double, already more than most
/// microcontrollers' flash can spare, and the runtime's per-iteration cost grows with the square.
inline constexpr int kMaxDecisionVariables = 240;

/// Largest prediction horizon N (with move blocking; without it N·nu ≤ kMaxDecisionVariables
/// binds first). The emitted preview and unconstrained maps grow as N (one column per previewed
/// channel and step), the generator's dense state prediction and weights as N²: the BlueROV2 at
/// N = 400 in 10 blocks generates in 1.3 s with 290 MB of memory and emits 8 MB of source.
inline constexpr int kMaxHorizonSteps = 400;

/// Largest iteration cap accepted for either solver phase.
inline constexpr long kMaxSolverIterations = 100000;

}  // namespace holdfast::gen
