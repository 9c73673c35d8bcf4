#pragma once
/// @file
/// A type-erased view of a models/ vehicle for the host generator: its description and two
/// callables, the double dynamics and the forward-mode AD linearisation. The template
/// MakeModelAdapter() is the only place where the model's scalar-templated code is
/// instantiated with Eigen's AutoDiffScalar; everything downstream works on dense matrices.

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include "holdfast/models/thruster_lag.hpp"

namespace holdfast::gen {

/// Continuous-time first-order model about (x_p, u_p, w_p), in deviation coordinates:
///   d/dt δx ≈ Ac δx + Bc δu + Wc δw + c,   c = f(x_p, u_p, w_p) (the affine term).
struct Linearization {
  Eigen::MatrixXd state;        ///< Ac = ∂f/∂x (nx × nx)
  Eigen::MatrixXd input;        ///< Bc = ∂f/∂u (nx × nu)
  Eigen::MatrixXd disturbance;  ///< Wc = ∂f/∂w (nx × nw)
  Eigen::VectorXd affine;       ///< c = f(x_p, u_p, w_p) (nx)
};

struct Signal {
  std::string name, unit, description;
};

struct ModelAdapter {
  std::string name;
  std::string summary;
  int num_states = 0, num_inputs = 0, num_disturbances = 0;
  std::vector<Signal> states, inputs, disturbances;
  Eigen::VectorXd input_lower, input_upper;  ///< actuator limits
  std::vector<bool> velocity_state;          ///< rows an equilibrium must zero (trim)
  std::vector<bool> angle_state;
  Eigen::MatrixXd allocation;                ///< τ = T u (6 × nu)
  std::function<Eigen::VectorXd(const Eigen::VectorXd&, const Eigen::VectorXd&, const Eigen::VectorXd&)> derivative;
  std::function<Linearization(const Eigen::VectorXd&, const Eigen::VectorXd&, const Eigen::VectorXd&)> linearize;
};

/// Jacobians of model.Derivative at (x, u, w) by forward-mode AD with a compile-time
/// derivative count (nx + nu + nw), so no heap allocation happens inside the AD arithmetic.
template <typename Model>
Linearization LinearizeByAutoDiff(const Model& model, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                                  const Eigen::VectorXd& w) {
  constexpr int Nx = Model::kNumStates, Nu = Model::kNumInputs, Nw = Model::kNumDisturbances;
  constexpr int Nd = Nx + Nu + Nw;
  using Derivatives = Eigen::Matrix<double, Nd, 1>;
  using AutoDiff = Eigen::AutoDiffScalar<Derivatives>;
  typename Model::template State<AutoDiff> x_ad;
  typename Model::template Input<AutoDiff> u_ad;
  typename Model::template Disturbance<AutoDiff> w_ad;
  for (int i = 0; i < Nx; ++i) x_ad(i) = AutoDiff(x(i), Derivatives::Unit(i));
  for (int i = 0; i < Nu; ++i) u_ad(i) = AutoDiff(u(i), Derivatives::Unit(Nx + i));
  for (int i = 0; i < Nw; ++i) w_ad(i) = AutoDiff(w(i), Derivatives::Unit(Nx + Nu + i));
  const auto xdot = model.Derivative(x_ad, u_ad, w_ad);
  Linearization lin{Eigen::MatrixXd(Nx, Nx), Eigen::MatrixXd(Nx, Nu), Eigen::MatrixXd(Nx, Nw), Eigen::VectorXd(Nx)};
  for (int i = 0; i < Nx; ++i) {
    const Derivatives& d = xdot(i).derivatives();
    lin.state.row(i) = d.template head<Nx>().transpose();
    lin.input.row(i) = d.template segment<Nu>(Nx).transpose();
    lin.disturbance.row(i) = d.template tail<Nw>().transpose();
    lin.affine(i) = xdot(i).value();
  }
  return lin;
}

template <typename Model>
ModelAdapter MakeModelAdapter(const Model& model) {
  constexpr int Nx = Model::kNumStates, Nu = Model::kNumInputs, Nw = Model::kNumDisturbances;
  const auto& info = model.info();
  ModelAdapter a;
  a.name = info.name;
  a.summary = info.summary;
  a.num_states = Nx;
  a.num_inputs = Nu;
  a.num_disturbances = Nw;
  for (const auto& s : info.states) a.states.push_back({s.name, s.unit, s.description});
  for (const auto& s : info.inputs) a.inputs.push_back({s.name, s.unit, s.description});
  for (const auto& s : info.disturbances) a.disturbances.push_back({s.name, s.unit, s.description});
  a.input_lower = Eigen::Map<const Eigen::VectorXd>(info.input_lower.data(), Nu);
  a.input_upper = Eigen::Map<const Eigen::VectorXd>(info.input_upper.data(), Nu);
  a.velocity_state.assign(info.velocity_state.begin(), info.velocity_state.end());
  a.angle_state.assign(info.angle_state.begin(), info.angle_state.end());
  a.allocation = model.Allocation();
  a.derivative = [model](const Eigen::VectorXd& x, const Eigen::VectorXd& u, const Eigen::VectorXd& w) {
    const typename Model::template State<double> xs = x;
    const typename Model::template Input<double> us = u;
    const typename Model::template Disturbance<double> ws = w;
    return Eigen::VectorXd(model.Derivative(xs, us, ws));
  };
  a.linearize = [model](const Eigen::VectorXd& x, const Eigen::VectorXd& u, const Eigen::VectorXd& w) {
    return LinearizeByAutoDiff(model, x, u, w);
  };
  return a;
}

/// The model with first-order thruster dynamics in front (models/thruster_lag.hpp): states
/// [x; F_delivered], input the thrust command. The delivered-thrust states are named
/// "<input>_delivered" and count as velocity states (an equilibrium has Ḟ = 0).
template <typename Model>
ModelAdapter WithThrusterLag(const ModelAdapter& base, const Model& model, double time_constant) {
  const models::LaggedThrusters<Model> lagged(model, time_constant);
  ModelAdapter a = base;
  a.summary = base.summary + ", with first-order thruster lag";
  a.num_states = base.num_states + base.num_inputs;
  for (const Signal& input : base.inputs) {
    a.states.push_back({input.name + "_delivered", input.unit, "thrust delivered by " + input.name});
    a.velocity_state.push_back(true);
    a.angle_state.push_back(false);
  }
  a.derivative = [lagged](const Eigen::VectorXd& x, const Eigen::VectorXd& u, const Eigen::VectorXd& w) {
    using Lagged = models::LaggedThrusters<Model>;
    const typename Lagged::template State<double> xs = x;
    const typename Lagged::template Input<double> us = u;
    const typename Lagged::template Disturbance<double> ws = w;
    return Eigen::VectorXd(lagged.Derivative(xs, us, ws));
  };
  a.linearize = [lagged](const Eigen::VectorXd& x, const Eigen::VectorXd& u, const Eigen::VectorXd& w) {
    return LinearizeByAutoDiff(lagged, x, u, w);
  };
  return a;
}

/// The registered model called `name` (models/registry.hpp; vehicle-file models read their
/// file from the source tree), or with name "fossen" the FossenModel of the vehicle file at
/// `vehicle_file` (gen/vehicle_file.hpp), with a thruster lag when `thruster_time_constant` > 0.
/// Throws std::invalid_argument listing the known names, or naming the vehicle file's error.
ModelAdapter FindModel(const std::string& name, double thruster_time_constant = 0.0, const std::string& vehicle_file = "");

/// The model name of the generic vehicle-file route.
inline constexpr const char* kVehicleFileModel = "fossen";

}  // namespace holdfast::gen
