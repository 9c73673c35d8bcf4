#pragma once
/// @file
/// Vehicle files (TOML, models/vehicles/*.toml, format docs/vehicles.md §1): the parameters of a
/// models::FossenModel<Nu>. Host code: ReadVehicleFile() parses and validates everything at the
/// boundary and throws std::invalid_argument naming the file, the field, the bad value and the
/// fix. Checked on load:
///   - every number finite; mass, gravity, density, volume > 0;
///   - M = M_RB + M_A symmetric positive definite (and M_A symmetric);
///   - D_l's symmetric part positive semidefinite, d_q ≥ 0 (so νᵀD(ν)ν ≥ 0: damping dissipates);
///   - each thruster: a non-zero direction (normalised), lower < upper;
///   - rank of the allocation matrix T ≥ the number of DoFs listed in [vehicle].actuated, and
///     each listed DoF reachable (T's row space spans it).

#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "holdfast/models/fossen.hpp"

namespace holdfast::gen {

/// A validated vehicle file with the thruster count still dynamic.
struct VehicleFile {
  std::string path;                 ///< as given (used in messages only)
  std::string text;                 ///< the file's bytes
  std::string name, summary;
  models::Matrix6d rigid_body_mass = models::Matrix6d::Zero();
  models::Matrix6d added_mass = models::Matrix6d::Zero();
  models::Matrix6d linear_damping = models::Matrix6d::Zero();
  models::Vector6d quadratic_damping = models::Vector6d::Zero();
  double mass = 0.0, gravity = 0.0, density = 0.0, displaced_volume = 0.0;
  double weight = 0.0, buoyancy = 0.0;  ///< W = m g, B = ρ g ∇ [N]
  Eigen::Vector3d center_of_gravity = Eigen::Vector3d::Zero();
  Eigen::Vector3d center_of_buoyancy = Eigen::Vector3d::Zero();
  std::vector<models::FossenThruster> thrusters;
  std::vector<int> actuated_dofs;   ///< 0..5 = surge sway heave roll pitch yaw
};

/// Reads and validates the vehicle file at `path`. Throws std::invalid_argument on any error.
VehicleFile ReadVehicleFile(const std::string& path);

/// Validates vehicle-file text (as if read from `path`). Throws std::invalid_argument on any error.
VehicleFile ParseVehicleText(const std::string& text, const std::string& path);

/// The absolute path of a vehicle file registered in models/registry.hpp by its path relative
/// to the source tree (e.g. "models/vehicles/bluerov2_heavy.toml").
std::string RegisteredVehiclePath(const std::string& relative_path);

/// The FossenParameters<Nu> of a validated file. Throws std::invalid_argument when the file
/// does not have exactly Nu thrusters.
template <int Nu>
models::FossenParameters<Nu> ToFossenParameters(const VehicleFile& file) {
  if (static_cast<int>(file.thrusters.size()) != Nu) {
    throw std::invalid_argument(file.path + ": [[thruster]]: the file has " + std::to_string(file.thrusters.size()) +
                                " thrusters where " + std::to_string(Nu) +
                                " are expected. Fix: give one [[thruster]] table per thruster of the registered model");
  }
  models::FossenParameters<Nu> p;
  p.name = file.name;
  p.summary = file.summary;
  p.rigid_body_mass = file.rigid_body_mass;
  p.added_mass = file.added_mass;
  p.linear_damping = file.linear_damping;
  p.quadratic_damping = file.quadratic_damping;
  p.weight = file.weight;
  p.buoyancy = file.buoyancy;
  p.center_of_gravity = file.center_of_gravity;
  p.center_of_buoyancy = file.center_of_buoyancy;
  for (int i = 0; i < Nu; ++i) p.thrusters[static_cast<std::size_t>(i)] = file.thrusters[static_cast<std::size_t>(i)];
  return p;
}

/// ReadVehicleFile() then ToFossenParameters<Nu>().
template <int Nu>
models::FossenParameters<Nu> LoadVehicleFile(const std::string& path) {
  return ToFossenParameters<Nu>(ReadVehicleFile(path));
}

}  // namespace holdfast::gen
