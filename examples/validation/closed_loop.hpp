#pragma once
/// @file
/// One closed-loop run: the nonlinear koch2017 plant (RK4 at the scenario's plant step, from
/// the trim equilibrium) with a controller, and the figures the summary reports. Arm scenarios
/// (Scenario::arm set) run the BlueROV2 Heavy instead (arm_scenario.hpp).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "controllers.hpp"
#include "scenario.hpp"

namespace holdfast::validation {

enum class ControllerKind { kOpenLoop, kPilim, kMpc, kMpcOffsetFree };

/// What the robustness campaign does to the loop (docs/reliability.md); the default is none.
/// The controllers are not told: they keep the nominal model and see only the measurement.
struct Faults {
  models::Koch2017Perturbation plant;  ///< perturbed parameter groups of the simulated vehicle
  int failed_thruster = -1;            ///< index of a thruster stuck at 0 N, −1: none
  double measurement_delay = 0.0;      ///< age of the measurement the controller gets [s]
  State noise_sigma = State::Zero();   ///< σ of the measurement noise per state (model units)
  double noise_period = 0.2;           ///< the noise is drawn every noise_period and held (a 5 Hz navigation solution)
  std::uint64_t noise_seed = 0;        ///< seed of the noise sequence
};

struct RunSpec {
  Scenario scenario;
  ControllerKind controller = ControllerKind::kMpc;
  double certainty = 1.0;   ///< c, MPC only
  int log_every = 10;       ///< plant steps between logged rows
  double rate_limit = 0.0;  ///< thruster rate limit [N per 0.2 s sample], 0: none (MPC: the rate-limited controller)
  double thruster_lag = 0.0;///< first-order thruster time constant in the plant [s], 0: none
  Faults faults{};          ///< campaign faults (koch2017 scenarios only)

  std::string ControllerName() const;
  /// File stem, e.g. "pitch_mpc_c080", "surge_pilim".
  std::string Id() const;
};

struct LogRow {
  double time = 0.0;
  State state;
  Eigen::VectorXd thrust;  ///< one entry per thruster (6 for koch2017, 8 for the BlueROV2 Heavy)
  Vector6 disturbance;
  const SampleRecord* sample = nullptr;  ///< latest MPC sample, or nullptr
};

struct RunMetrics {
  double peak_abs_theta_deg = 0.0, peak_abs_x_m = 0.0, peak_abs_z_m = 0.0;
  double final_theta_deg = 0.0, final_x_m = 0.0;
  double max_abs_thrust_n = 0.0;
  double max_rate_n = 0.0;   ///< largest |F(t) − F(t − 0.2 s)| of the commanded thrust [N]
  double final_pose_error = 0.0;  ///< max |η_i| at the end [m, rad]
  double peak_abs_phi_deg = 0.0, peak_abs_psi_deg = 0.0, peak_abs_y_m = 0.0;  ///< printed, not in summary.csv
  std::optional<double> solve_us_median, solve_us_max;
  std::optional<double> solve_cpu_us_max;  ///< largest thread CPU time of one step [µs]
  int invalid_samples = 0, capped_samples = 0;  ///< MPC steps with invalid-input / max-iterations status
  int max_newton_iterations = 0, max_gradient_iterations = 0;
};

struct RunResult {
  RunSpec spec;
  std::vector<std::string> thrust_names;  ///< CSV column names of LogRow::thrust
  std::vector<LogRow> rows;
  std::vector<SampleRecord> samples;
  RunMetrics metrics;
};

/// Simulates the run; rows reference `samples` (kept alive in the result).
RunResult RunClosedLoop(const RunSpec& spec);

}  // namespace holdfast::validation
