#include "sensor.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace holdfast::validation {
namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;

long WholeSteps(double seconds, double plant_step, const char* what, const std::string& sensor) {
  const long steps = std::lround(seconds / plant_step);
  if (steps < 0 || std::abs(static_cast<double>(steps) * plant_step - seconds) > 1e-9) {
    throw std::invalid_argument(fmt::format("Sensor(): {}{}{} {} s is not a non-negative multiple of the plant step {} s. Fix: use a "
                                            "multiple of the plant step",
                                            sensor, sensor.empty() ? "" : ": ", what, seconds, plant_step));
  }
  return steps;
}

}  // namespace

SensorSpec DefaultSensor(const std::string& name) {
  SensorSpec s;
  s.name = name;
  if (name == "imu") {
    s.states = {9, 10, 11, 3, 4, 5};
    s.sigma = {0.5 * kDegree, 0.5 * kDegree, 0.5 * kDegree, 0.002, 0.002, 0.002};
    s.rate_hz = 100.0;
  } else if (name == "depth") {
    s.states = {8};
    s.sigma = {0.02};
    s.rate_hz = 10.0;
  } else if (name == "dvl") {
    s.states = {0, 1, 2};
    s.sigma = {0.02, 0.02, 0.02};
    s.rate_hz = 5.0;
    s.dropout = 0.1;
  } else if (name == "fix") {
    s.states = {6, 7};
    s.sigma = {0.02, 0.02};
    s.rate_hz = 1.0;
    s.latency_s = 0.4;
  } else {
    throw std::invalid_argument(fmt::format("DefaultSensor(): unknown sensor \"{}\". Fix: use imu, depth, dvl or fix", name));
  }
  return s;
}

std::vector<SensorSpec> DefaultSensors() { return {DefaultSensor("imu"), DefaultSensor("depth"), DefaultSensor("dvl"), DefaultSensor("fix")}; }

Sensor::Sensor(const Faults& faults, double plant_step)
    : sigma_(faults.noise_sigma), delay_steps_(WholeSteps(faults.measurement_delay, plant_step, "measurement delay", "")),
      noise_steps_(std::max(1L, std::lround(faults.noise_period / plant_step))), rng_(faults.noise_seed),
      noisy_(faults.noise_sigma.cwiseAbs().maxCoeff() > 0.0) {
  history_.resize(static_cast<size_t>(delay_steps_ + 1), State::Zero());
  std::uint64_t k = 0;
  for (const SensorSpec& s : faults.sensors) {
    if (s.states.size() != s.sigma.size() || s.states.empty() || !(s.rate_hz > 0.0)) {
      throw std::invalid_argument(fmt::format("Sensor(): sensor {} needs one σ per state and a positive rate. Fix: use DefaultSensor()", s.name));
    }
    for (const int state : s.states) {
      if (state < 0 || state >= 12) {
        throw std::invalid_argument(fmt::format("Sensor(): sensor {} reads state {}, not one of the 12 vehicle states [u v w p q r x y z "
                                                "phi theta psi]. Fix: use indices 0 to 11",
                                                s.name, state));
      }
    }
    const long period = WholeSteps(1.0 / s.rate_hz, plant_step, "period", s.name);
    // Each sensor has its own stream, so adding or retuning one sensor leaves the others' draws.
    sensors_.push_back({s, std::max(1L, period), WholeSteps(s.latency_s + faults.measurement_delay, plant_step, "latency", s.name),
                        std::mt19937_64(faults.noise_seed ^ (0x9e3779b97f4a7c15ULL * ++k)), std::normal_distribution<double>(0.0, 1.0)});
  }
}

State Sensor::Measure(long i, const State& truth) {
  step_ = i;
  if (!sensors_.empty()) {
    if (i == 0) navigation_ = truth;
    for (SimulatedSensor& s : sensors_) {
      if (i % s.period_steps != 0) continue;
      // The dropout draw first, then one noise draw per state, whether lost or not: the sequence
      // of a sensor does not depend on its dropout rate.
      const bool lost = std::uniform_real_distribution<double>(0.0, 1.0)(s.rng) < s.spec.dropout;
      for (size_t j = 0; j < s.spec.states.size(); ++j) {
        const int state = s.spec.states[j];
        const double value = truth(state) + s.spec.sigma[j] * s.normal(s.rng);
        if (!lost) in_flight_.push_back({i + s.latency_steps, {state, value, s.spec.sigma[j] * s.spec.sigma[j], i}});
      }
    }
    // Deliver what arrives now, in the order taken; the navigation solution keeps the newest.
    std::vector<SensorReading> now;
    for (const InFlight& r : in_flight_) {
      if (r.arrives <= i) now.push_back(r.reading);
    }
    in_flight_.erase(std::remove_if(in_flight_.begin(), in_flight_.end(), [i](const InFlight& r) { return r.arrives <= i; }),
                     in_flight_.end());
    std::stable_sort(now.begin(), now.end(), [](const SensorReading& a, const SensorReading& b) { return a.taken_step < b.taken_step; });
    for (const SensorReading& r : now) {
      navigation_(r.state) = r.value;
      if (keep_) arrived_.push_back(r);
    }
    return navigation_;
  }
  const size_t n = history_.size();
  if (i == 0) std::fill(history_.begin(), history_.end(), truth);
  history_[static_cast<size_t>(i) % n] = truth;
  State measured = history_[static_cast<size_t>(i + 1) % n];  // the state delay_steps_ ago
  if (noisy_) {
    if (i % noise_steps_ == 0) {
      for (int k = 0; k < measured.size(); ++k) noise_(k) = sigma_(k) * normal_(rng_);
    }
    measured += noise_;
  }
  last_measured_ = measured;
  return measured;
}

std::vector<SensorReading> Sensor::TakeReadings() {
  if (!sensors_.empty()) {
    std::vector<SensorReading> out;
    out.swap(arrived_);
    return out;
  }
  std::vector<SensorReading> out;
  const long taken = std::max(0L, step_ - delay_steps_);
  for (int k = 0; k < last_measured_.size(); ++k) {
    const double sigma = sigma_(k) > 0.0 ? sigma_(k) : 1e-6;
    out.push_back({k, last_measured_(k), sigma * sigma, taken});
  }
  return out;
}

}  // namespace holdfast::validation
