#include "sensor.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace holdfast::validation {

Sensor::Sensor(const Faults& faults, double plant_step)
    : sigma_(faults.noise_sigma), delay_steps_(std::lround(faults.measurement_delay / plant_step)),
      noise_steps_(std::max(1L, std::lround(faults.noise_period / plant_step))), rng_(faults.noise_seed),
      noisy_(faults.noise_sigma.cwiseAbs().maxCoeff() > 0.0) {
  if (delay_steps_ < 0 || std::abs(static_cast<double>(delay_steps_) * plant_step - faults.measurement_delay) > 1e-9) {
    throw std::invalid_argument(fmt::format("Sensor(): measurement delay {} s is not a non-negative multiple of the plant "
                                            "step {} s. Fix: use a multiple of the plant step",
                                            faults.measurement_delay, plant_step));
  }
  history_.resize(static_cast<size_t>(delay_steps_ + 1), State::Zero());
}

State Sensor::Measure(long i, const State& truth) {
  const size_t n = history_.size();
  if (i == 0) std::fill(history_.begin(), history_.end(), truth);
  history_[static_cast<size_t>(i) % n] = truth;
  State measured = history_[static_cast<size_t>(i + 1) % n];  // the state delay_steps_ ago
  if (!noisy_) return measured;
  if (i % noise_steps_ == 0) {
    for (int k = 0; k < measured.size(); ++k) noise_(k) = sigma_(k) * normal_(rng_);
  }
  return measured + noise_;
}

}  // namespace holdfast::validation
