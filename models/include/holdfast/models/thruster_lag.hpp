#pragma once
/// @file
/// A model with first-order thruster dynamics in front of it, for simulating what the thesis
/// leaves out (its section 5.1): the thrust F follows the command F_cmd with time constant τ,
///
///   Ḟ = (F_cmd − F) / τ,     ẋ = f(x, F, w),
///
/// so the plant state is [x; F] and the input is the command. Same interface as any models/
/// model, so the Simulator runs it unchanged.

#include <Eigen/Core>

#include "holdfast/models/model_info.hpp"

namespace holdfast::models {

template <typename Model>
class LaggedThrusters {
 public:
  static constexpr int kNumModelStates = Model::kNumStates;
  static constexpr int kNumStates = Model::kNumStates + Model::kNumInputs;
  static constexpr int kNumInputs = Model::kNumInputs;
  static constexpr int kNumDisturbances = Model::kNumDisturbances;
  template <typename Scalar> using State = Eigen::Matrix<Scalar, kNumStates, 1>;
  template <typename Scalar> using Input = typename Model::template Input<Scalar>;
  template <typename Scalar> using Disturbance = typename Model::template Disturbance<Scalar>;

  /// `time_constant` τ > 0 [s], the same for every thruster.
  LaggedThrusters(const Model& model, double time_constant) : model_(model), time_constant_(time_constant) {}

  template <typename Scalar>
  State<Scalar> Derivative(const State<Scalar>& x, const Input<Scalar>& command, const Disturbance<Scalar>& w) const {
    const typename Model::template State<Scalar> vehicle = x.template head<kNumModelStates>();
    const Input<Scalar> thrust = x.template tail<kNumInputs>();
    State<Scalar> xdot;
    xdot.template head<kNumModelStates>() = model_.Derivative(vehicle, thrust, w);
    xdot.template tail<kNumInputs>() = (command - thrust) / time_constant_;
    return xdot;
  }

  const Model& model() const { return model_; }
  double time_constant() const { return time_constant_; }

 private:
  Model model_;
  double time_constant_;
};

}  // namespace holdfast::models
