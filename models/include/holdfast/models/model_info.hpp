#pragma once
/// @file
/// What every vehicle model in models/ tells the generator, the simulator and the examples,
/// so that a second vehicle can be added without touching them.
///
/// A model is a type `Model` with
///   static constexpr int kNumStates, kNumInputs, kNumDisturbances;
///   template <typename Scalar> StateVector<Scalar, ...> Derivative(x, u, w) const;   // ẋ = f(x, u, w)
///   const ModelInfo<...>& info() const;                                              // names, units, bounds
///   Eigen::Matrix<double, 6, kNumInputs> Allocation() const;                         // τ = T u
/// `Derivative` is written once, over the scalar type, so that it runs in double (simulator)
/// and in Eigen's AutoDiffScalar (generator linearisation).

#include <array>
#include <cstddef>
#include <string_view>

#include <Eigen/Core>

namespace holdfast::models {

/// One named signal: a state, an input or a disturbance channel.
struct SignalInfo {
  const char* name;         ///< short identifier, e.g. "theta" or "F5"
  const char* unit;         ///< SI unit, angles in rad, e.g. "m/s", "N m"
  const char* description;  ///< one line for a human reader
};

/// Thruster geometry in the body frame (FRD): force F·d applied at position r, so it adds
/// [d; r × d]·F to the generalised body force τ = [X Y Z K M N].
struct Thruster {
  const char* name;
  std::array<double, 3> position;   ///< r [m], body frame
  std::array<double, 3> direction;  ///< d, unit vector of positive thrust
};

/// Static description of a model with the given dimensions.
template <int Nx, int Nu, int Nw>
struct ModelInfo {
  const char* name;                       ///< registry name, e.g. "koch2017"
  const char* summary;                    ///< one line
  std::array<SignalInfo, Nx> states;
  std::array<SignalInfo, Nu> inputs;
  std::array<SignalInfo, Nw> disturbances;
  std::array<double, Nu> input_lower;     ///< actuator lower bounds [input units]
  std::array<double, Nu> input_upper;     ///< actuator upper bounds [input units]
  std::array<bool, Nx> velocity_state;    ///< rows that an equilibrium (trim) must zero by the input
  std::array<bool, Nx> angle_state;       ///< states that are angles [rad]
  std::array<Thruster, Nu> thrusters;     ///< geometry behind Allocation()
};

/// Index of a named signal, or -1.
template <std::size_t N>
constexpr int FindSignal(const std::array<SignalInfo, N>& signals, std::string_view name) {
  for (std::size_t i = 0; i < N; ++i) {
    if (name == signals[i].name) return static_cast<int>(i);
  }
  return -1;
}

/// Allocation matrix T (6 × Nu) of a thruster set: column i = [d_i; r_i × d_i].
template <int Nu>
Eigen::Matrix<double, 6, Nu> AllocationFromThrusters(const std::array<Thruster, Nu>& thrusters) {
  Eigen::Matrix<double, 6, Nu> T;
  for (int i = 0; i < Nu; ++i) {
    const Eigen::Vector3d r(thrusters[i].position[0], thrusters[i].position[1], thrusters[i].position[2]);
    const Eigen::Vector3d d(thrusters[i].direction[0], thrusters[i].direction[1], thrusters[i].direction[2]);
    T.col(i).template head<3>() = d;
    T.col(i).template tail<3>() = Eigen::Vector3d(r(1) * d(2) - r(2) * d(1), r(2) * d(0) - r(0) * d(2),
                                                  r(0) * d(1) - r(1) * d(0));  // r × d
  }
  return T;
}

}  // namespace holdfast::models
