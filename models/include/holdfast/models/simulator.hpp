#pragma once
/// @file
/// Fixed-step RK4 plant simulator for any model of the models/ interface (see model_info.hpp).
///
///   x(t + h) = RK4(f(·, F, w(·)), x(t), h)
///
/// The input F is held over the step (zero-order hold between controller samples); the
/// disturbance w(t) is evaluated at the RK4 stage times t, t + h/2, t + h. Everything is
/// fixed-size, so a step allocates nothing.

#include "holdfast/models/model_info.hpp"

namespace holdfast::models {

/// Default plant step [s] (1 ms, as in the thesis experiments).
inline constexpr double kDefaultSimulationStep = 1e-3;

template <typename Model>
class Simulator {
 public:
  using State = typename Model::template State<double>;
  using Input = typename Model::template Input<double>;
  using Disturbance = typename Model::template Disturbance<double>;

  explicit Simulator(const Model& model, double step = kDefaultSimulationStep) : model_(model), step_(step) {}

  double step() const { return step_; }

  /// One RK4 step of length h from time t. `disturbance(t)` returns w(t) as a Disturbance.
  template <typename DisturbanceFunction>
  State Step(const State& x, const Input& thrust, DisturbanceFunction&& disturbance, double t, double h) const {
    const Disturbance w0 = disturbance(t);
    const Disturbance w_half = disturbance(t + 0.5 * h);
    const Disturbance w1 = disturbance(t + h);
    const State k1 = model_.Derivative(x, thrust, w0);
    const State k2 = model_.Derivative(State(x + 0.5 * h * k1), thrust, w_half);
    const State k3 = model_.Derivative(State(x + 0.5 * h * k2), thrust, w_half);
    const State k4 = model_.Derivative(State(x + h * k3), thrust, w1);
    return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }

  /// Advances x from t over `duration` with the input held (ZOH), in round(duration / step())
  /// steps of step() (at least one); the last step takes up the remainder (so it is at most
  /// 1.5·step() long) and the run ends exactly at t + duration. Returns the new time.
  template <typename DisturbanceFunction>
  double Advance(State& x, const Input& thrust, DisturbanceFunction&& disturbance, double t,
                 double duration) const {
    const double t_end = t + duration;
    // Step count from the duration, so floating-point drift in t never adds a sliver step.
    long steps = static_cast<long>(duration / step_ + 0.5);
    if (steps < 1 && duration > 0.0) steps = 1;
    for (long k = 0; k < steps; ++k) {
      const double t_next = (k + 1 == steps) ? t_end : t + step_;
      x = Step(x, thrust, disturbance, t, t_next - t);
      t = t_next;
    }
    return t_end;
  }

  const Model& model() const { return model_; }

 private:
  Model model_;
  double step_;
};

}  // namespace holdfast::models
