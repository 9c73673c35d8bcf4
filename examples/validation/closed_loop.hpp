#pragma once
/// @file
/// One closed-loop run: a scenario (scenario.hpp) on the nonlinear plant of a generated
/// controller's vehicle (RK4 at the scenario's plant step), with that controller, PILIM or open
/// loop, and the figures the summary reports. Any generated controller registered with the tool
/// (registry.hpp, CMake holdfast_add_validation_tool) can run any scenario.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "scenario.hpp"

namespace holdfast::validation {

/// One controller sample (generated controllers), for the logs.
struct SampleRecord {
  double time = 0.0;
  int status = 0;              ///< runtime::SolveStatus as an integer
  int path = 0;                ///< runtime::StepPath as an integer
  int newton_iterations = 0;
  int face_solves = 0;
  int gradient_iterations = 0;
  int active_bounds = 0;       ///< entries of U* at a bound, over the horizon
  double optimality = 0.0;     ///< certified bound on |U − U*| [N]
  double solve_us = 0.0;       ///< wall time of the controller step [µs]
  double solve_cpu_us = 0.0;   ///< CPU time of this thread in the step [µs] (immune to preemption)
  int readings_fused = 0;      ///< controllers with an estimator: sensor readings fused in the step
  int readings_rejected = 0;   ///< and rejected (too late for max_delay, gated, invalid)
  /// The step's arguments, for re-timing it (--bench): x, x_ref (kNumStates each), then the
  /// preview column by column. Kept only when the run asks for it (RunSpec::keep_step_inputs).
  std::vector<double> inputs;
  std::vector<double> thrust;  ///< the step's output (with `inputs`)
};

/// What a campaign (or a scenario's [faults]) does to the loop (docs/reliability.md); the
/// default is none. The controllers are not told: they keep the nominal model and see only the
/// measurement.
struct Faults {
  bool perturbed = false;           ///< parameter factors below apply
  double mass = 1.0;                ///< rigid-body mass and inertia factor
  std::array<double, 6> added_mass{1.0, 1.0, 1.0, 1.0, 1.0, 1.0};
  std::array<double, 6> damping{1.0, 1.0, 1.0, 1.0, 1.0, 1.0};
  double buoyancy = 1.0, righting = 1.0;
  int failed_thruster = -1;            ///< index of a thruster stuck at 0 N, −1: none
  bool failure_known = false;          ///< generated controllers are told (their bounds on it are 0 N)
  bool computation_delay = false;      ///< generated controllers' thrust applied one sample late
  double measurement_delay = 0.0;      ///< age of the measurement the controller gets [s]
  State noise_sigma = State::Zero();   ///< σ of the measurement noise per state (model units)
  double noise_period = 0.2;           ///< the noise is drawn every noise_period and held (a 5 Hz navigation solution)
  std::uint64_t noise_seed = 0;        ///< seed of the noise sequence (and of the sensors')
  std::vector<SensorSpec> sensors;     ///< simulated sensors (sensor.hpp); empty: the state is measured
};

/// The draws of a FaultSpec with a seed (the same for every controller: common random numbers).
/// A failed thruster is drawn among, or named from, `thruster_names` (the vehicle's inputs).
Faults DrawFaults(const FaultSpec& spec, std::uint64_t seed, const std::vector<std::string>& thruster_names);

struct RunSpec {
  Scenario scenario;
  ScenarioController controller;   ///< open_loop, pilim or a generated controller, and its label
  std::string vehicle;             ///< the generated controller whose vehicle, trim and bounds the run uses
  double certainty = 1.0;          ///< c, generated controllers only
  int log_every = 10;              ///< plant steps between logged rows
  bool keep_step_inputs = false;   ///< record every step's arguments (SampleRecord::inputs)
  Faults faults{};

  bool Generated() const { return controller.name != "open_loop" && controller.name != "pilim"; }
  const std::string& ControllerName() const { return controller.label; }
  /// File stem, e.g. "pitch_mpc_c080", "surge_pilim", "pitch_pilim_rate25_lag0.1".
  std::string Id() const;
};

struct LogRow {
  double time = 0.0;
  State state;
  Eigen::VectorXd thrust;  ///< one entry per thruster
  Vector6 disturbance;
  const SampleRecord* sample = nullptr;  ///< latest controller sample, or nullptr
};

struct RunMetrics {
  double peak_abs_theta_deg = 0.0, peak_abs_x_m = 0.0, peak_abs_z_m = 0.0;
  double final_theta_deg = 0.0, final_x_m = 0.0;
  double max_abs_thrust_n = 0.0;
  double max_rate_n = 0.0;   ///< largest |F(t) − F(t − 0.2 s)| of the commanded thrust [N]
  double final_pose_error = 0.0;  ///< max |η_i| at the end [m, rad]
  double peak_abs_phi_deg = 0.0, peak_abs_psi_deg = 0.0, peak_abs_y_m = 0.0;
  /// Last time the pose was outside the scenario's settle band, 0 if never, the duration if at the end [s].
  double settle_time_s = 0.0;
  double time_at_bounds_s = 0.0;  ///< time some thruster's command sat at its bound [s]
  int max_active_bounds = 0;      ///< most entries of U* at a bound in one sample
  std::optional<double> solve_us_median, solve_us_max;
  std::optional<double> solve_cpu_us_max;  ///< largest thread CPU time of one step [µs]
  int invalid_samples = 0, capped_samples = 0;  ///< steps with invalid-input / max-iterations status
  int max_newton_iterations = 0, max_gradient_iterations = 0;
};

struct RunResult {
  RunSpec spec;
  std::vector<std::string> thrust_names;  ///< CSV column names of LogRow::thrust
  std::vector<LogRow> rows;
  std::vector<SampleRecord> samples;
  RunMetrics metrics;
};

/// One single thruster failure against a scenario's static demand (docs/reliability.md §3, the
/// capacity argument): to hold station at the reference the thrusters must produce
/// τ(t) = g(0) − w(t) (the plant's restoring wrench at rest, level at the origin, minus the
/// disturbance; for koch2017, whose model has no separate g, T F_trim − w(t)); with thruster i at
/// 0 N and the others within their bounds, the best they can do is
/// min ‖T F − τ(t)‖. Where that residual is not zero, no controller can hold station.
struct FailureCapacity {
  std::string thruster;         ///< input name
  double worst_residual = 0.0;  ///< max over the scenario (every 0.1 s) of the residual's largest entry [N, N m]
  double worst_time = 0.0;      ///< where [s]
  bool survivable = false;      ///< worst_residual ≤ kCapacityTolerance: statically possible (necessary, not sufficient)
};
inline constexpr double kCapacityTolerance = 1e-3;  ///< [N, N m]

/// For each thruster of the run's vehicle (spec.vehicle, the scenario's plant).
std::vector<FailureCapacity> SingleFailureCapacity(const RunSpec& spec);

/// Simulates the run with the registered controllers (registry.hpp); rows reference `samples`
/// (kept alive in the result). Throws std::invalid_argument naming the problem and the fix.
RunResult RunClosedLoop(const RunSpec& spec);

/// The runs of a scenario: each controller of the scenario (or of `only`, names or labels) at
/// each certainty (generated controllers) or once (open_loop, pilim). `vehicle` is the first
/// generated controller of the list unless given.
std::vector<RunSpec> ScenarioRuns(const Scenario& scenario, const std::vector<std::string>& only, int log_every);

}  // namespace holdfast::validation
