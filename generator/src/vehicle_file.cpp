#include "holdfast/gen/vehicle_file.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string_view>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <toml++/toml.h>

#ifndef HOLDFAST_SOURCE_DIR
#error "HOLDFAST_SOURCE_DIR must name the source tree (generator/CMakeLists.txt sets it)"
#endif

namespace holdfast::gen {
namespace {

constexpr std::array<std::string_view, 6> kDofNames{"surge", "sway", "heave", "roll", "pitch", "yaw"};

/// "<file>: <field>: <problem>. Fix: <fix>"
[[noreturn]] void Fail(const std::string& path, std::string_view field, const std::string& problem, const std::string& fix) {
  throw std::invalid_argument(fmt::format("{}: {}: {}. Fix: {}", path, field, problem, fix));
}

std::string Describe(const toml::node& node) {
  if (node.is_table()) return "a table";
  std::ostringstream out;
  out << toml::toml_formatter(node);
  std::string text = out.str();
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return text;
}

class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}

  void RejectUnknownKeys(const toml::table& table, const std::string& table_name,
                         std::initializer_list<std::string_view> allowed) const {
    for (const auto& [key, node] : table) {
      if (std::find(allowed.begin(), allowed.end(), key.str()) == allowed.end()) {
        const std::vector<std::string_view> names(allowed.begin(), allowed.end());
        Fail(path_, table_name.empty() ? fmt::format("[{}]", key.str()) : fmt::format("{}.{}", table_name, key.str()),
             fmt::format("unknown {} (line {})", table_name.empty() ? "table" : "key", node.source().begin.line),
             fmt::format("remove it or use one of: {}", fmt::join(names, ", ")));
      }
    }
  }

  const toml::table& Table(const toml::table& root, const std::string& name, bool required) const {
    static const toml::table empty;
    const toml::node* node = root.get(name);
    if (node == nullptr) {
      if (required) Fail(path_, fmt::format("[{}]", name), "missing table", fmt::format("add a [{}] table (docs/vehicles.md §1)", name));
      return empty;
    }
    if (!node->is_table()) Fail(path_, fmt::format("[{}]", name), fmt::format("expected a table, got {}", Describe(*node)),
                                fmt::format("write it as a [{}] section", name));
    return *node->as_table();
  }

  const toml::node& Required(const toml::table& table, const std::string& field, const std::string& key,
                             const std::string& fix) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) Fail(path_, field, "missing field", fix);
    return *node;
  }

  std::string String(const toml::node& node, const std::string& field) const {
    if (!node.is_string()) Fail(path_, field, fmt::format("expected a string, got {}", Describe(node)), "quote the value");
    return std::string(*node.value<std::string_view>());
  }

  double Number(const toml::node& node, const std::string& field, const std::string& fix) const {
    if (!node.is_number()) Fail(path_, field, fmt::format("expected a number, got {}", Describe(node)), fix);
    const double value = *node.value<double>();
    if (!std::isfinite(value)) Fail(path_, field, fmt::format("expected a finite number, got {}", value), fix);
    return value;
  }

  double Positive(const toml::node& node, const std::string& field, const std::string& fix) const {
    const double value = Number(node, field, fix);
    if (!(value > 0.0)) Fail(path_, field, fmt::format("must be positive, got {}", value), fix);
    return value;
  }

  template <int N>
  Eigen::Matrix<double, N, 1> Vector(const toml::node& node, const std::string& field, const std::string& unit) const {
    const toml::array* array = node.as_array();
    if (array == nullptr || static_cast<int>(array->size()) != N) {
      Fail(path_, field, fmt::format("expected an array of {} numbers, got {}", N, Describe(node)),
           fmt::format("give {} values [{}]", N, unit));
    }
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v(i) = Number(*array->get(static_cast<size_t>(i)), fmt::format("{}[{}]", field, i), "use a finite number");
    return v;
  }

  /// A square matrix given as its diagonal (array of N numbers) or in full (N rows of N numbers).
  template <int N>
  Eigen::Matrix<double, N, N> Matrix(const toml::node& node, const std::string& field, const std::string& unit) const {
    const toml::array* array = node.as_array();
    if (array != nullptr && !array->empty() && array->get(0)->is_array()) {
      if (static_cast<int>(array->size()) != N) {
        Fail(path_, field, fmt::format("a full matrix needs {} rows, got {}", N, array->size()),
             fmt::format("give {} rows of {} numbers, or the diagonal", N, N));
      }
      Eigen::Matrix<double, N, N> m;
      for (int i = 0; i < N; ++i) m.row(i) = Vector<N>(*array->get(static_cast<size_t>(i)), fmt::format("{}[{}]", field, i), unit).transpose();
      return m;
    }
    return Vector<N>(node, field, unit).asDiagonal();
  }

  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// Smallest eigenvalue of the symmetric part, and the symmetry defect relative to the largest entry.
double SmallestEigenvalue(const models::Matrix6d& m) {
  return Eigen::SelfAdjointEigenSolver<models::Matrix6d>(0.5 * (m + m.transpose()), Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
}

bool IsSymmetric(const models::Matrix6d& m) {
  const double scale = std::max(1.0, m.cwiseAbs().maxCoeff());
  return (m - m.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * scale;
}

std::string FirstAsymmetry(const models::Matrix6d& m) {
  for (int i = 0; i < 6; ++i) {
    for (int j = i + 1; j < 6; ++j) {
      if (m(i, j) != m(j, i)) return fmt::format("entry ({}, {}) = {} but ({}, {}) = {}", i, j, m(i, j), j, i, m(j, i));
    }
  }
  return "";
}

}  // namespace

VehicleFile ParseVehicleText(const std::string& text, const std::string& path) {
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw std::invalid_argument(fmt::format("{}:{}:{}: TOML syntax error: {}. Fix: correct the file (duplicate keys and "
                                            "tables are not allowed)",
                                            path, e.source().begin.line, e.source().begin.column, e.description()));
  }
  Reader r(path);
  r.RejectUnknownKeys(root, "", {"vehicle", "environment", "rigid_body", "hydrostatics", "added_mass", "damping", "thruster"});
  VehicleFile v;
  v.path = path;
  v.text = text;

  // [vehicle]
  const toml::table& vehicle = r.Table(root, "vehicle", true);
  r.RejectUnknownKeys(vehicle, "[vehicle]", {"name", "summary", "actuated"});
  v.name = r.String(r.Required(vehicle, "[vehicle].name", "name", "add name = \"…\", the model's name"), "[vehicle].name");
  if (v.name.empty()) Fail(path, "[vehicle].name", "is empty", "give the model's name, e.g. \"bluerov2_heavy\"");
  v.summary = vehicle.get("summary") ? r.String(*vehicle.get("summary"), "[vehicle].summary") : v.name;
  const toml::node& actuated = r.Required(vehicle, "[vehicle].actuated", "actuated",
                                          "list the DoFs the thrusters actuate, e.g. actuated = [\"surge\", \"heave\"]");
  const toml::array* dofs = actuated.as_array();
  if (dofs == nullptr) Fail(path, "[vehicle].actuated", fmt::format("expected an array of DoF names, got {}", Describe(actuated)),
                            "write e.g. actuated = [\"surge\", \"sway\", \"heave\", \"roll\", \"pitch\", \"yaw\"]");
  for (size_t i = 0; i < dofs->size(); ++i) {
    const std::string field = fmt::format("[vehicle].actuated[{}]", i);
    const std::string name = r.String(*dofs->get(i), field);
    const auto it = std::find(kDofNames.begin(), kDofNames.end(), name);
    if (it == kDofNames.end()) Fail(path, field, fmt::format("unknown DoF \"{}\"", name), fmt::format("use one of: {}", fmt::join(kDofNames, ", ")));
    const int dof = static_cast<int>(it - kDofNames.begin());
    if (std::find(v.actuated_dofs.begin(), v.actuated_dofs.end(), dof) != v.actuated_dofs.end()) {
      Fail(path, field, fmt::format("\"{}\" is listed twice", name), "list each DoF once");
    }
    v.actuated_dofs.push_back(dof);
  }

  // [environment]
  const toml::table& environment = r.Table(root, "environment", true);
  r.RejectUnknownKeys(environment, "[environment]", {"gravity", "density"});
  v.gravity = r.Positive(r.Required(environment, "[environment].gravity", "gravity", "add gravity = 9.81 [m/s²]"),
                         "[environment].gravity", "give g in m/s², e.g. 9.81");
  v.density = r.Positive(r.Required(environment, "[environment].density", "density", "add density = 1000.0 [kg/m³]"),
                         "[environment].density", "give the water density in kg/m³, e.g. 1000 (fresh) or 1025 (sea)");

  // [rigid_body]
  const toml::table& body = r.Table(root, "rigid_body", true);
  r.RejectUnknownKeys(body, "[rigid_body]", {"mass", "inertia", "center_of_gravity"});
  v.mass = r.Positive(r.Required(body, "[rigid_body].mass", "mass", "add mass = … [kg]"), "[rigid_body].mass", "give the dry mass in kg");
  const Eigen::Matrix3d inertia = r.Matrix<3>(r.Required(body, "[rigid_body].inertia", "inertia", "add inertia = [I_x, I_y, I_z] [kg m²]"),
                                              "[rigid_body].inertia", "kg m², about the CG");
  const double inertia_scale = std::max(1.0, inertia.cwiseAbs().maxCoeff());
  if ((inertia - inertia.transpose()).cwiseAbs().maxCoeff() > 1e-12 * inertia_scale) {
    Fail(path, "[rigid_body].inertia", "the inertia matrix is not symmetric", "make entry (i, j) equal to entry (j, i)");
  }
  const double inertia_min = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
  if (!(inertia_min > 0.0)) {
    Fail(path, "[rigid_body].inertia", fmt::format("the inertia matrix is not positive definite (smallest eigenvalue {})", inertia_min),
         "give the principal moments of inertia about the CG, all positive");
  }
  v.center_of_gravity = r.Vector<3>(r.Required(body, "[rigid_body].center_of_gravity", "center_of_gravity", "add center_of_gravity = [x, y, z] [m]"),
                                    "[rigid_body].center_of_gravity", "m, body frame");
  v.rigid_body_mass = models::RigidBodyMassMatrix(v.mass, inertia, v.center_of_gravity);

  // [hydrostatics]
  const toml::table& hydrostatics = r.Table(root, "hydrostatics", true);
  r.RejectUnknownKeys(hydrostatics, "[hydrostatics]", {"displaced_volume", "center_of_buoyancy"});
  v.displaced_volume = r.Positive(r.Required(hydrostatics, "[hydrostatics].displaced_volume", "displaced_volume", "add displaced_volume = … [m³]"),
                                  "[hydrostatics].displaced_volume", "give the displaced volume ∇ in m³");
  v.center_of_buoyancy = r.Vector<3>(r.Required(hydrostatics, "[hydrostatics].center_of_buoyancy", "center_of_buoyancy",
                                                "add center_of_buoyancy = [x, y, z] [m]"),
                                     "[hydrostatics].center_of_buoyancy", "m, body frame");
  v.weight = v.mass * v.gravity;
  v.buoyancy = v.density * v.gravity * v.displaced_volume;

  // [added_mass]
  const toml::table& added = r.Table(root, "added_mass", true);
  r.RejectUnknownKeys(added, "[added_mass]", {"diagonal", "matrix"});
  if (added.get("diagonal") && added.get("matrix")) {
    Fail(path, "[added_mass]", "both diagonal and matrix are given", "keep one of them");
  } else if (const toml::node* diagonal = added.get("diagonal")) {
    v.added_mass = r.Vector<6>(*diagonal, "[added_mass].diagonal", "kg, kg m², as positive magnitudes").asDiagonal();
  } else if (const toml::node* matrix = added.get("matrix")) {
    v.added_mass = r.Matrix<6>(*matrix, "[added_mass].matrix", "kg, kg m, kg m²");
    if (!IsSymmetric(v.added_mass)) {
      Fail(path, "[added_mass].matrix", fmt::format("M_A is not symmetric: {}", FirstAsymmetry(v.added_mass)),
           "an ideal-fluid added mass is symmetric: make entry (i, j) equal to entry (j, i)");
    }
  } else {
    Fail(path, "[added_mass]", "missing diagonal or matrix", "add diagonal = [-X_u̇, -Y_v̇, -Z_ẇ, -K_ṗ, -M_q̇, -N_ṙ] (positive magnitudes)");
  }
  const models::Matrix6d mass = v.rigid_body_mass + v.added_mass;
  const double mass_min = SmallestEigenvalue(mass);
  if (!(mass_min > 0.0)) {
    Fail(path, "[added_mass]",
         fmt::format("M = M_RB + M_A is not positive definite (smallest eigenvalue {:.6g}; diagonal [{}])", mass_min,
                     fmt::join(mass.diagonal(), ", ")),
         "give the added masses as positive magnitudes (-X_u̇ > 0, …), not Fossen's negative derivatives");
  }

  // [damping]
  const toml::table& damping = r.Table(root, "damping", true);
  r.RejectUnknownKeys(damping, "[damping]", {"linear", "quadratic"});
  v.linear_damping = r.Matrix<6>(r.Required(damping, "[damping].linear", "linear", "add linear = [-X_u, -Y_v, -Z_w, -K_p, -M_q, -N_r]"),
                                 "[damping].linear", "N s/m, N m s/rad, as positive magnitudes");
  const double damping_min = SmallestEigenvalue(v.linear_damping);
  if (damping_min < -1e-12 * std::max(1.0, v.linear_damping.cwiseAbs().maxCoeff())) {
    Fail(path, "[damping].linear", fmt::format("D_l would add energy: its symmetric part has the eigenvalue {:.6g} < 0", damping_min),
         "give the damping as positive magnitudes (-X_u ≥ 0, …)");
  }
  v.quadratic_damping = r.Vector<6>(r.Required(damping, "[damping].quadratic", "quadratic",
                                               "add quadratic = [-X_u|u|, -Y_v|v|, -Z_w|w|, -K_p|p|, -M_q|q|, -N_r|r|]"),
                                    "[damping].quadratic", "N s²/m², N m s²/rad², as positive magnitudes");
  for (int i = 0; i < 6; ++i) {
    if (v.quadratic_damping(i) < 0.0) {
      Fail(path, fmt::format("[damping].quadratic[{}]", i), fmt::format("{} damping {} is negative (it would add energy)", kDofNames[static_cast<size_t>(i)], v.quadratic_damping(i)),
           "give the magnitude, e.g. 141.0 for X_u|u| = -141.0");
    }
  }

  // [[thruster]]
  const toml::node* thruster_node = root.get("thruster");
  const toml::array* thrusters = thruster_node ? thruster_node->as_array() : nullptr;
  if (thruster_node == nullptr) Fail(path, "[[thruster]]", "no thruster", "add one [[thruster]] table per thruster");
  if (thrusters == nullptr || !thrusters->is_array_of_tables()) {
    Fail(path, "[[thruster]]", fmt::format("expected an array of tables, got {}", Describe(*thruster_node)), "write each thruster as a [[thruster]] table");
  }
  for (size_t i = 0; i < thrusters->size(); ++i) {
    const toml::table& t = *thrusters->get(i)->as_table();
    const std::string field = fmt::format("[[thruster]] {}", i + 1);
    r.RejectUnknownKeys(t, field, {"name", "description", "position", "direction", "lower", "upper"});
    models::FossenThruster thruster;
    thruster.name = r.String(r.Required(t, field + ".name", "name", "add name = \"T1\""), field + ".name");
    const std::string label = fmt::format("{} ({})", field, thruster.name);
    for (const models::FossenThruster& other : v.thrusters) {
      if (other.name == thruster.name) Fail(path, label + ".name", fmt::format("\"{}\" is used twice", thruster.name), "give every thruster its own name");
    }
    thruster.description = t.get("description") ? r.String(*t.get("description"), label + ".description") : thruster.name;
    thruster.position = r.Vector<3>(r.Required(t, label + ".position", "position", "add position = [x, y, z] [m]"), label + ".position", "m, body frame");
    const Eigen::Vector3d direction = r.Vector<3>(r.Required(t, label + ".direction", "direction", "add direction = [dx, dy, dz]"),
                                                  label + ".direction", "the direction of positive thrust, body frame");
    if (!(direction.norm() > 1e-9)) {
      Fail(path, label + ".direction", "is the zero vector", "give the direction in which a positive command pushes the vehicle");
    }
    thruster.direction = direction.normalized();
    thruster.lower = r.Number(r.Required(t, label + ".lower", "lower", "add lower = … [N]"), label + ".lower", "give the thrust limit in N");
    thruster.upper = r.Number(r.Required(t, label + ".upper", "upper", "add upper = … [N]"), label + ".upper", "give the thrust limit in N");
    if (!(thruster.lower < thruster.upper)) {
      Fail(path, label, fmt::format("the lower limit {} is not below the upper limit {}", thruster.lower, thruster.upper),
           "swap or correct lower and upper (lower < upper, in N)");
    }
    v.thrusters.push_back(thruster);
  }

  // Allocation rank against the DoFs the file says are actuated.
  Eigen::MatrixXd allocation(6, static_cast<Eigen::Index>(v.thrusters.size()));
  for (size_t i = 0; i < v.thrusters.size(); ++i) {
    const models::FossenThruster& t = v.thrusters[i];
    allocation.col(static_cast<Eigen::Index>(i)) << t.direction, t.position.cross(t.direction);
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(allocation);
  qr.setThreshold(1e-9);
  const int rank = static_cast<int>(qr.rank());
  const int wanted = static_cast<int>(v.actuated_dofs.size());
  std::vector<std::string_view> listed;
  for (int dof : v.actuated_dofs) listed.push_back(kDofNames[static_cast<size_t>(dof)]);
  if (rank < wanted) {
    Fail(path, "[[thruster]]",
         fmt::format("the allocation matrix T ({} thrusters) has rank {}, fewer than the {} DoFs [vehicle].actuated lists ({})",
                     v.thrusters.size(), rank, wanted, fmt::join(listed, ", ")),
         "add or re-orient thrusters, or list only the DoFs the thrusters can actuate");
  }
  // Each listed DoF must be reachable: the unit wrench e_dof lies in T's column space.
  for (int dof : v.actuated_dofs) {
    const Eigen::VectorXd e = Eigen::VectorXd::Unit(6, dof);
    const Eigen::VectorXd residual = e - allocation * qr.solve(e);
    if (residual.norm() > 1e-6) {
      Fail(path, "[vehicle].actuated",
           fmt::format("\"{}\" is listed, but no thrust combination produces a pure {} {} (residual {:.3g})",
                       kDofNames[static_cast<size_t>(dof)], kDofNames[static_cast<size_t>(dof)], dof < 3 ? "force" : "moment",
                       residual.norm()),
           "remove it from actuated or add a thruster that acts on it");
    }
  }
  return v;
}

VehicleFile ReadVehicleFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::invalid_argument(fmt::format("ReadVehicleFile(): cannot read vehicle file \"{}\". Fix: check the path "
                                            "([model].vehicle is relative to the spec file's folder)",
                                            path));
  }
  std::ostringstream text;
  text << in.rdbuf();
  return ParseVehicleText(text.str(), path);
}

std::string RegisteredVehiclePath(const std::string& relative_path) {
  return (std::filesystem::path(HOLDFAST_SOURCE_DIR) / relative_path).string();
}

}  // namespace holdfast::gen
