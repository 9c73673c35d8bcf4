#pragma once
/// @file
/// The controllers of the closed-loop validation, behind one interface so the runner treats
/// them alike. Compute() is called at every plant step; a sampled controller (the MPC)
/// recomputes only at its sampling instants t = k·Ts and holds its output in between.

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "holdfast/models/koch2017.hpp"
#include "scenario.hpp"

namespace holdfast::validation {

using Model = models::Koch2017;
using State = Model::State<double>;
using Thrust = Model::Input<double>;

/// One MPC sample, for the logs.
struct SampleRecord {
  double time = 0.0;
  int status = 0;              ///< runtime::SolveStatus as an integer
  int newton_iterations = 0;
  int gradient_iterations = 0;
  double optimality = 0.0;     ///< certified bound on |U − U*| [N]
  double solve_us = 0.0;       ///< wall time of the controller step [µs]
  double solve_cpu_us = 0.0;   ///< CPU time of this thread in the step [µs] (immune to preemption)
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual std::string name() const = 0;  ///< summary name: open_loop | pilim | mpc | mpc_offset_free
  /// Thrust to apply from time t (index `step` of the plant loop) with the measured vehicle
  /// state x and the thrust the thrusters deliver now (the last command when they have no lag).
  virtual Thrust Compute(long step, double t, const State& x, const Thrust& delivered) = 0;
  /// Samples recorded so far (empty for continuous controllers).
  virtual const std::vector<SampleRecord>& samples() const { return no_samples_; }

 private:
  std::vector<SampleRecord> no_samples_;
};

/// Trim thrust only.
std::unique_ptr<Controller> MakeOpenLoop();

/// PILIM after Koch 2017 §3.2 / Table 4.2 (docs/validation.md states every interpretation).
/// `rate_limit` > 0 [N per `sample_time`] limits PILIM's slew rate to the same average rate.
std::unique_ptr<Controller> MakePilim(const Scenario& scenario, double rate_limit = 0.0, double sample_time = 0.2);

/// The generated koch2017 MPC with the preview of eq. 4.1: at sample k it sees
/// c·w((k + j) Ts) held over prediction step j, j = 0..N−1.
std::unique_ptr<Controller> MakeMpc(const Scenario& scenario, double certainty, bool thruster_aware = false);

/// The generated offset-free koch2017 MPC (disturbance observer + target), same preview.
std::unique_ptr<Controller> MakeOffsetFreeMpc(const Scenario& scenario, double certainty, bool thruster_aware = false);

/// Rate limit and thruster time constant of the thruster-aware generated controllers
/// (specs/koch2017_lagged.toml, specs/koch2017_offset_free_lagged.toml).
inline constexpr double kGeneratedRateLimit = 25.0;     // [N per sample]
inline constexpr double kGeneratedThrusterLag = 0.1;    // [s]

}  // namespace holdfast::validation
