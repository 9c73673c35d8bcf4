#pragma once
/// @file
/// The closed loop's plant side, compiled once in the validation library for 6 and 8 thrusters
/// (closed_loop_plant.cpp): the plant of a controller's vehicle (its spec's [model], or the
/// scenario's [plant]), PILIM, open loop, the RK4 loop and its figures. A generated controller
/// enters as a LoopController made by its registration (closed_loop_impl.hpp), so the per-
/// controller code the CMake function writes compiles only what depends on the controller.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "closed_loop.hpp"

namespace holdfast::validation {
class Sensor;
}

namespace holdfast::validation::detail {

template <int Nu>
class LoopController {
 public:
  using Thrust = Eigen::Matrix<double, Nu, 1>;
  virtual ~LoopController() = default;
  /// Thrust to apply from plant step `step` (counted from the start of the pre-roll) at scenario
  /// time t, with the measured vehicle state (a navigation solution when the run simulates
  /// sensors), the thrust the thrusters deliver now and the sensors (whose readings a controller
  /// with an estimator takes itself).
  virtual Thrust Compute(long step, double t, const State& measured, const Thrust& delivered, Sensor& sensor) = 0;
  /// During the estimator warm-up (Scenario::estimator_warmup), once per plant step instead of
  /// Compute(): the vehicle is held at its initial state and the thrust at the initial thrust; a
  /// controller with an estimator fuses the readings and predicts, the others do nothing.
  virtual void Observe(long /*step*/, Sensor& /*sensor*/) {}
  /// Whether Compute() takes the sensors' readings (Sensor::TakeReadings()).
  virtual bool TakesReadings() const { return false; }
  virtual const std::vector<SampleRecord>& samples() const { return no_samples_; }

 private:
  std::vector<SampleRecord> no_samples_;
};

/// What the plant side needs of a generated controller with Nu inputs.
template <int Nu>
struct VehicleController {
  using Thrust = Eigen::Matrix<double, Nu, 1>;
  std::string name;           ///< the generated controller's name
  std::string spec_path;      ///< its spec: the plant's model or vehicle file
  double sample_time = 0.0;   ///< Ts [s]
  Thrust trim, lower, upper;  ///< F_trim and the absolute bounds [input units]
  std::vector<std::string> input_names;
  /// The controller for a run, starting from `initial`, `pre_roll_samples` samples before t = 0.
  std::unique_ptr<LoopController<Nu>> (*make)(const RunSpec& spec, const Thrust& initial, long pre_roll_samples) = nullptr;
};

/// Runs `spec` (open loop, PILIM or the generated controller) on the plant of `c`'s vehicle.
template <int Nu>
RunResult RunVehicle(const RunSpec& spec, const VehicleController<Nu>& c);
extern template RunResult RunVehicle<6>(const RunSpec&, const VehicleController<6>&);
extern template RunResult RunVehicle<8>(const RunSpec&, const VehicleController<8>&);

/// SingleFailureCapacity() on the plant of `c`'s vehicle (nominal parameters, the scenario's
/// plant file and scaling).
template <int Nu>
std::vector<FailureCapacity> CapacityOfVehicle(const RunSpec& spec, const VehicleController<Nu>& c);
extern template std::vector<FailureCapacity> CapacityOfVehicle<6>(const RunSpec&, const VehicleController<6>&);
extern template std::vector<FailureCapacity> CapacityOfVehicle<8>(const RunSpec&, const VehicleController<8>&);

/// CPU time of the calling thread [µs] (POSIX): a step's cost without the time it was preempted.
double ThreadCpuMicroseconds();

}  // namespace holdfast::validation::detail
