#pragma once
/// @file
/// Beyond the thesis: the BlueROV2 Heavy (models/vehicles/bluerov2_heavy.toml) holding station
/// at η_ref = 0 for 40 s while its Reach Alpha 5 performs a planned task (stowed until 5 s,
/// stow → reach forward → grasp pose → stow from 5 s to 25 s, stowed again), the arm's wrench
/// from RNEA (models/reach_alpha5.hpp) with the vehicle at its reference.
///
///   - plant: FossenModel<8> (RK4 at 1 ms) disturbed by τ_arm(t) with the gravity direction of
///     the vehicle's current attitude; the preview samples τ_arm with the vehicle level. Base
///     motion (the vehicle's velocity and acceleration) does not enter the arm's RNEA;
///   - start: at rest at the origin with the thrust that balances the stowed arm exactly
///     (T⁺(g(0) − τ_arm(0)); T has rank 6); then every controller runs a pre-roll of
///     kArmPreRoll seconds with the arm stowed, not recorded, so each starts the record at its
///     own steady state (the MPC without full preview at its static offset, the offset-free
///     estimate converged), as after holding station for a while;
///   - controllers: open loop (that thrust, held), PILIM re-tuned for this vehicle, and the
///     generated bluerov2_heavy / bluerov2_heavy_offset_free MPC with the preview c·τ_arm((k+j)Ts).
/// docs/vehicles.md §6 states every choice.

#include <Eigen/Core>

#include "closed_loop.hpp"
#include "holdfast/models/fossen.hpp"

namespace holdfast::validation {

using BlueRov2 = models::FossenModel<8>;

/// Length of the unrecorded pre-roll with the arm stowed [s] (a whole number of MPC samples).
inline constexpr double kArmPreRoll = 20.0;

/// The registered BlueROV2 Heavy (models::VisitModel("bluerov2_heavy", …), its vehicle file read
/// once). Throws std::invalid_argument when the file is missing or invalid.
const BlueRov2& BlueRov2Heavy();

/// The arm scenario "arm_bluerov2" (name, 40 s, 1 ms plant step, the task starting at 5 s).
Scenario ArmBlueRov2Scenario();

/// PILIM for the BlueROV2 Heavy: the koch2017 structure (Koch 2017 §3.2) with gains from the
/// vehicle's mass matrix (docs/vehicles.md §5) and roll active (the vehicle is fully actuated).
struct PilimGains {
  Vector6 pose_p;        ///< outer P on the body-frame pose error [1/s]
  Vector6 velocity_p;    ///< inner P on the velocity error [N s/m, N m s/rad]
  Vector6 velocity_i;    ///< inner I [N/m, N m/rad]
  Vector6 speed_limit;   ///< saturation of the velocity reference [m/s, rad/s]
  double thrust_limit;   ///< per thruster [N]
};
PilimGains BlueRov2PilimGains();

/// One closed-loop run of an arm scenario (spec.scenario.arm set); the rate limit and thruster
/// lag of RunSpec are not supported here (zero).
RunResult RunArmClosedLoop(const RunSpec& spec);

}  // namespace holdfast::validation
