#pragma once
/// @file
/// The behaviour analysis of Koch (KTH 2017), Appendix A.2, on the koch2017 model.
///
/// Every experiment is an open-loop run of ẋ = f(x, F, 0) with the thrust F [N] held and no
/// disturbance, integrated by models::Simulator (RK4, h = 1 ms) from the initial state the
/// thesis describes. The run is recorded at every step. Velocities are body-frame (surge, sway,
/// heave [m/s]; roll, pitch, yaw rate [rad/s]), positions NED [m], angles ZYX Euler [rad];
/// the table converts to the units the thesis prints (deg, deg/s).
///
/// Two words the thesis uses without a definition get one here:
///   "at rest"      |velocity| ≤ kRestSpeed = 1e-3 (m/s, or rad/s for yaw), first time;
///   "max velocity  reached" (acceleration time)  |velocity| ≥ (1 − kReachedFraction)·|terminal|,
///                  first time, with kReachedFraction = 0.5 % and the terminal velocity taken at
///                  the end of a 30 s run (settled to better than 1e-9 relative).
/// docs/model.md explains both choices and how the thesis figures depend on them.

#include <filesystem>
#include <string>
#include <vector>

#include "holdfast/models/koch2017.hpp"

namespace holdfast::examples::appendix_a2 {

using Model = models::Koch2017;
using State = Model::State<double>;
using Input = Model::Input<double>;

inline constexpr double kStep = 1e-3;              ///< RK4 step [s], as in the thesis
inline constexpr double kRestSpeed = 1e-3;         ///< "at rest" threshold [m/s or rad/s]
inline constexpr double kReachedFraction = 0.005;  ///< acceleration time: within 0.5 % of terminal
inline constexpr double kMaxThrust = 50.0;         ///< one thruster at full force [N]

/// One recorded point of a run.
struct Sample {
  double time;  ///< [s]
  State state;
};
using Trajectory = std::vector<Sample>;

/// Runs the model from `initial` for `duration` [s] with `thrust` [N] held and no disturbance.
/// Returns one sample per RK4 step, t = 0 included (duration / kStep + 1 samples).
Trajectory Simulate(const State& initial, const Input& thrust, double duration);

/// The thrust patterns of A.2.2, every thruster involved at ±kMaxThrust.
enum class Motion {
  kSurge,      ///< F1 = F2 = 50
  kSway,       ///< F3 = F4 = 50
  kHeaveDown,  ///< F5 = F6 = 50 (positive heave: sinking)
  kHeaveUp,    ///< F5 = F6 = −50 (rising, helped by buoyancy)
  kPitch,      ///< F5 = −50, F6 = 50 (nose up, positive pitch rate)
  kYaw,        ///< F1 = −50, F2 = 50, F3 = 50, F4 = −50 (all four horizontal thrusters)
};

Input MaxThrust(Motion motion);
/// State index of the velocity that `motion` drives (e.g. Model::kSurge).
int VelocityIndex(Motion motion);

// ---- A.2.1 Restoring forces -------------------------------------------------------------

struct FreeRise {
  double rising_speed;          ///< −heave velocity after 10 s [m/s]
  double height_risen;          ///< −depth after 10 s [m]
  double largest_other_state;   ///< max |x_i| over the run and every state but heave, depth
};
/// From rest at the surface, no thrust, 10 s (Fig. A.1).
FreeRise RunFreeRise();

struct Release {
  double minimum_angle;   ///< most negative angle of the run [rad]
  double settling_time;   ///< first time after which |angle| ≤ 2 % of the initial 45° [s]
};
/// Roll released from 45° (10 s) and pitch released from 45° (30 s), no thrust (Fig. A.2).
Release RunRollRelease();
Release RunPitchRelease();

// ---- A.2.2 Maximum velocity ------------------------------------------------------------

struct MaxVelocity {
  double terminal_velocity;   ///< velocity after 30 s under MaxThrust(motion) (signed)
  double acceleration_time;   ///< first time within kReachedFraction of terminal [s]
};
/// From rest under MaxThrust(motion), 30 s. Not meaningful for kPitch (see RunPitchRateRange).
MaxVelocity RunMaxVelocity(Motion motion);

struct PitchRateRange {
  double minimum;   ///< smallest pitch rate after its first local maximum [rad/s]
  double maximum;   ///< largest pitch rate after its first local maximum [rad/s]
};
/// From rest under MaxThrust(kPitch), 20 s (Fig. A.7): the vehicle loops, the buoyancy moment
/// alternately brakes and helps, and the rate oscillates between the two values.
PitchRateRange RunPitchRateRange();

/// From rest under MaxThrust(kYaw): first time the yaw angle reaches 90° [s].
double RunYawQuarterTurn();

// ---- A.2.3 Deceleration, A.2.4 active braking ------------------------------------------

struct CoastDown {
  double time_to_rest;   ///< first time |velocity| ≤ kRestSpeed [s]
  double distance;       ///< position (x, y or ψ) at the end of the run [m or rad]
};
/// Starts with only `motion`'s velocity set, to its RunMaxVelocity terminal value, no thrust,
/// over the thesis's plot window: surge 50 s (Fig. A.9), sway 60 s (A.10), yaw 20 s (A.13).
/// Only kSurge, kSway and kYaw.
CoastDown RunCoastDown(Motion motion);

struct ActiveBraking {
  double time_to_rest;   ///< first time |surge| ≤ kRestSpeed [s]
  double distance;       ///< north position at that time [m]
};
/// From the terminal surge velocity with F1 = F2 = −50, 4 s (Fig. A.14).
ActiveBraking RunActiveBraking();

// ---- A.2.5 Drop-dive --------------------------------------------------------------------

/// 3 m/s straight down in the earth frame with θ = −45°: body surge = heave = 3/√2 m/s.
State DropDiveInitialState();

struct DropDive {
  double max_depth;        ///< [m]
  double max_depth_time;   ///< [s]
  double surfacing_time;   ///< first time after the deepest point with depth ≤ 0 [s]
  double surfacing_north;  ///< north position at surfacing [m]
};
/// From DropDiveInitialState(), no thrust, 12 s (Fig. A.15).
DropDive RunDropDive();

// ---- The table ---------------------------------------------------------------------------

/// One thesis figure against holdfast, accepted when lower ≤ value ≤ upper.
struct Row {
  std::string section;     ///< "A.2.1", …
  std::string quantity;
  std::string unit;
  std::string thesis;      ///< as the thesis states it
  double value;            ///< holdfast, in `unit`
  double lower;
  double upper;
  std::string tolerance;   ///< the band and its reason, short
  bool ok() const { return lower <= value && value <= upper; }
};

/// Runs every experiment above and returns the A.2 table, in thesis order.
std::vector<Row> BuildTable();

/// CSV with header section,quantity,unit,thesis,holdfast,lower,upper,tolerance,ok.
void WriteTableCsv(const std::vector<Row>& rows, const std::filesystem::path& file);

/// CSV with header t,u,v,w,p,q,r,x,y,z,phi,theta,psi (SI, angles in rad), one line every
/// `interval` [s] (a multiple of kStep).
void WriteTrajectoryCsv(const Trajectory& trajectory, const std::filesystem::path& file, double interval);

}  // namespace holdfast::examples::appendix_a2
