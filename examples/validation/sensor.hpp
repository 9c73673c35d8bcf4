#pragma once
/// @file
/// What the controller measures in a closed-loop run: the vehicle state measurement_delay ago
/// plus noise drawn every noise_period and held in between. Without faults it returns the true
/// state unchanged.

#include <random>
#include <vector>

#include "closed_loop.hpp"

namespace holdfast::validation {

class Sensor {
 public:
  /// Throws std::invalid_argument when the delay is not a whole number of plant steps.
  Sensor(const Faults& faults, double plant_step);

  /// Called once per plant step i = 0, 1, … with the true vehicle state; before the delay has
  /// elapsed the sensor reports the initial state.
  State Measure(long i, const State& truth);

 private:
  State sigma_;
  long delay_steps_, noise_steps_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  bool noisy_;
  State noise_ = State::Zero();
  std::vector<State> history_;
};

}  // namespace holdfast::validation
