#pragma once
/// @file
/// What the controllers measure in a closed-loop run. Two models:
/// - the measured state (no sensors declared): the vehicle state measurement_delay ago plus
///   noise drawn every noise_period and held in between; without faults the true state;
/// - simulated sensors (FaultSpec::sensors, docs/scenarios.md): each sensor reads its states at
///   its rate with its noise, and each reading arrives after its latency (plus the case's
///   measurement_delay) or is lost. Controllers with an estimator take the readings themselves
///   (TakeReadings()); the others get a navigation solution: every state's newest reading, held.

#include <cstdint>
#include <random>
#include <vector>

#include "closed_loop.hpp"

namespace holdfast::validation {

/// One reading of one state entry, as it arrives.
struct SensorReading {
  int state = 0;         ///< index into the vehicle state
  double value = 0.0;    ///< model units
  double variance = 0.0; ///< σ² of its noise
  long taken_step = 0;   ///< plant step at which it was taken
};

class Sensor {
 public:
  /// Throws std::invalid_argument when the delay, a sensor's period or latency is not a whole
  /// number of plant steps, or a sensor reads no state or one outside the 12 vehicle states.
  Sensor(const Faults& faults, double plant_step);

  /// Called once per plant step i = 0, 1, … with the true vehicle state: what a controller
  /// without an estimator measures. Before the delay has elapsed (or before a state's first
  /// reading has arrived) it reports the initial state.
  State Measure(long i, const State& truth);

  /// Whether TakeReadings() will be called: otherwise the simulated readings are not kept.
  void KeepReadings(bool keep) { keep_ = keep; }

  /// Whether the run simulates sensors.
  bool Simulated() const { return !sensors_.empty(); }

  /// The readings that arrived since the last call, oldest first. Without simulated sensors: the
  /// measurement of this plant step, one reading per state with variance σ² (the noise's, or
  /// (1e-6)² for an exact measurement) taken measurement_delay ago.
  std::vector<SensorReading> TakeReadings();

 private:
  struct SimulatedSensor {
    SensorSpec spec;
    long period_steps, latency_steps;
    std::mt19937_64 rng;
    std::normal_distribution<double> normal{0.0, 1.0};  ///< its own: a shared one would carry a cached draw across sensors
  };
  struct InFlight {
    long arrives;
    SensorReading reading;
  };

  State sigma_;
  long delay_steps_, noise_steps_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  bool noisy_;
  State noise_ = State::Zero();
  std::vector<State> history_;
  long step_ = -1;           ///< the last plant step measured
  State last_measured_ = State::Zero();

  std::vector<SimulatedSensor> sensors_;
  std::vector<InFlight> in_flight_;
  std::vector<SensorReading> arrived_;
  State navigation_ = State::Zero();
  bool keep_ = false;
};

}  // namespace holdfast::validation
