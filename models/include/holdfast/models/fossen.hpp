#pragma once
/// @file
/// A generic 6-DoF marine craft in Fossen's vectorial form (Fossen 2011, eqs. 7.190–7.191),
/// for any fixed number of thrusters `Nu`:
///
///   M ν̇ + C(ν) ν + D(ν) ν + g(η) = τ + w,     τ = T F,     η̇ = J(η) ν
///
///   M    = M_RB + M_A                     (6 × 6, symmetric positive definite)
///   C(ν) = m2c(M, ν) = C_RB(ν) + C_A(ν)   (skew construction of Fossen 2011 eq. 6.43 / MSS m2c.m)
///   D(ν) = D_l + diag(d_q ⊙ |ν|)          (linear matrix plus quadratic diagonal)
///   g(η)                                  restoring forces of W at r_G and B at r_B (Fossen eq. 4.6)
///   J(η) = diag(R(Θ), T(Θ))               ZYX Euler angles, exactly as koch2017.hpp
///
/// State x = [ν; η] = [u v w p q r  x y z φ θ ψ] (the order of koch2017), input F the thruster
/// forces [N] along each thruster's direction, disturbance w the body wrench [X Y Z K M N] at
/// the body origin (the manipulator). Frames: body FRD, earth NED. There is no current (ν_r = ν).
///
/// The parameters are a plain aggregate (FossenParameters); a vehicle file (models/vehicles/,
/// read by the generator library, gen/vehicle_file.hpp) fills them. This header needs only Eigen
/// and the standard library. `Derivative` is branch-free in Scalar (abs only), so it runs in
/// double (simulator) and in Eigen's AutoDiffScalar (generator linearisation).

#include <array>
#include <memory>
#include <string>
#include <utility>

#include <Eigen/Core>
#include <Eigen/LU>

#include "holdfast/models/model_info.hpp"

namespace holdfast::models {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// One thruster of a FossenModel: geometry in the body frame and its force limits.
struct FossenThruster {
  std::string name;                 ///< input name, e.g. "T1"
  std::string description;          ///< one line, e.g. "T200, front starboard, horizontal"
  Eigen::Vector3d position = Eigen::Vector3d::Zero();   ///< r [m], body frame
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX(); ///< d, unit vector of positive thrust
  double lower = 0.0;               ///< thrust limits [N], lower < upper
  double upper = 0.0;
};

/// Everything FossenModel<Nu> needs. Magnitudes follow Fossen's signs: M_A = −[X_u̇ …] and
/// D_l = −[X_u …] enter with a + sign, so a physical vehicle has M_A, D_l, d_q ≥ 0.
template <int Nu>
struct FossenParameters {
  std::string name;                 ///< registry name, e.g. "bluerov2_heavy"
  std::string summary;              ///< one line
  Matrix6d rigid_body_mass = Matrix6d::Identity();  ///< M_RB [kg, kg m, kg m²] about the body origin
  Matrix6d added_mass = Matrix6d::Zero();           ///< M_A
  Matrix6d linear_damping = Matrix6d::Zero();       ///< D_l [N s/m, N m s/rad, …]
  Vector6d quadratic_damping = Vector6d::Zero();    ///< d_q: D_n(ν) = diag(d_q ⊙ |ν|) [N s²/m², N m s²/rad²]
  double weight = 0.0;              ///< W = m g [N]
  double buoyancy = 0.0;            ///< B = ρ g ∇ [N]
  Eigen::Vector3d center_of_gravity = Eigen::Vector3d::Zero();   ///< r_G [m], body
  Eigen::Vector3d center_of_buoyancy = Eigen::Vector3d::Zero();  ///< r_B [m], body
  std::array<FossenThruster, Nu> thrusters;
};

/// S(a) with S(a) b = a × b.
template <typename Scalar>
Eigen::Matrix<Scalar, 3, 3> Skew(const Eigen::Matrix<Scalar, 3, 1>& a) {
  Eigen::Matrix<Scalar, 3, 3> s;
  s << Scalar(0), -a(2), a(1),  //
      a(2), Scalar(0), -a(0),   //
      -a(1), a(0), Scalar(0);
  return s;
}

/// a × b for vectors of any scalar (Eigen's cross() needs the Geometry module).
template <typename Scalar>
Eigen::Matrix<Scalar, 3, 1> Cross(const Eigen::Matrix<Scalar, 3, 1>& a, const Eigen::Matrix<Scalar, 3, 1>& b) {
  return Eigen::Matrix<Scalar, 3, 1>(a(1) * b(2) - a(2) * b(1), a(2) * b(0) - a(0) * b(2), a(0) * b(1) - a(1) * b(0));
}

/// M_RB about the body origin of a rigid body of mass m with inertia I_G about its CG at r_G
/// (Fossen 2011 eq. 3.44): [[m I, −m S(r_G)], [m S(r_G), I_G − m S(r_G)²]].
inline Matrix6d RigidBodyMassMatrix(double mass, const Eigen::Matrix3d& inertia_at_cg,
                                    const Eigen::Vector3d& center_of_gravity) {
  const Eigen::Matrix3d s = Skew<double>(center_of_gravity);
  // −S(r)² = |r|² I − r rᵀ, written so that the block is exactly symmetric in floating point.
  const Eigen::Matrix3d parallel_axis =
      center_of_gravity.squaredNorm() * Eigen::Matrix3d::Identity() - center_of_gravity * center_of_gravity.transpose();
  Matrix6d m;
  m << mass * Eigen::Matrix3d::Identity(), -mass * s, mass * s, inertia_at_cg + mass * parallel_axis;
  return m;
}

/// y = A v for a constant double matrix and a vector of any scalar, without casting A (the
/// AutoDiff products stay double × AutoDiff).
template <typename Scalar, int Rows, int Cols>
Eigen::Matrix<Scalar, Rows, 1> MultiplyConstant(const Eigen::Matrix<double, Rows, Cols>& a,
                                                const Eigen::Matrix<Scalar, Cols, 1>& v) {
  Eigen::Matrix<Scalar, Rows, 1> y;
  for (int i = 0; i < Rows; ++i) {
    Scalar sum = Scalar(0);
    for (int j = 0; j < Cols; ++j) sum += a(i, j) * v(j);
    y(i) = sum;
  }
  return y;
}

template <int Nu>
class FossenModel {
 public:
  static constexpr int kNumStates = 12;
  static constexpr int kNumInputs = Nu;
  static constexpr int kNumDisturbances = 6;

  // State indices (those of koch2017).
  static constexpr int kSurge = 0, kSway = 1, kHeave = 2, kRollRate = 3, kPitchRate = 4, kYawRate = 5;
  static constexpr int kNorth = 6, kEast = 7, kDown = 8, kRoll = 9, kPitch = 10, kYaw = 11;

  template <typename Scalar> using State = Eigen::Matrix<Scalar, kNumStates, 1>;
  template <typename Scalar> using Input = Eigen::Matrix<Scalar, kNumInputs, 1>;
  template <typename Scalar> using Disturbance = Eigen::Matrix<Scalar, kNumDisturbances, 1>;
  template <typename Scalar> using Vector6 = Eigen::Matrix<Scalar, 6, 1>;
  using Info = ModelInfo<kNumStates, kNumInputs, kNumDisturbances>;
  using Parameters = FossenParameters<Nu>;

  /// The parameters are taken as given: validate them first (gen::ReadVehicleFile does).
  explicit FossenModel(Parameters parameters) : data_(std::make_shared<const Data>(std::move(parameters))) {}

  /// C(ν) = m2c(M, ν) (Fossen 2011 eq. 6.43, MSS m2c.m) with the symmetric part of M:
  /// [[0, −S(M11 ν1 + M12 ν2)], [−S(M11 ν1 + M12 ν2), −S(M21 ν1 + M22 ν2)]]. Skew-symmetric, so νᵀCν = 0.
  template <typename Scalar>
  Eigen::Matrix<Scalar, 6, 6> CoriolisMatrix(const Vector6<Scalar>& nu) const {
    const Vector6<Scalar> momentum = MultiplyConstant<Scalar, 6, 6>(data_->symmetric_mass, nu);
    const Eigen::Matrix<Scalar, 3, 1> linear = momentum.template head<3>();
    const Eigen::Matrix<Scalar, 3, 1> angular = momentum.template tail<3>();
    Eigen::Matrix<Scalar, 6, 6> c = Eigen::Matrix<Scalar, 6, 6>::Zero();
    c.template block<3, 3>(0, 3) = -Skew<Scalar>(linear);
    c.template block<3, 3>(3, 0) = -Skew<Scalar>(linear);
    c.template block<3, 3>(3, 3) = -Skew<Scalar>(angular);
    return c;
  }

  /// C(ν) ν = [ν2 × p1; ν1 × p1 + ν2 × p2] with [p1; p2] = M ν: the same vector as
  /// CoriolisMatrix(ν) ν, without forming the matrix.
  template <typename Scalar>
  Vector6<Scalar> CoriolisTimesVelocity(const Vector6<Scalar>& nu) const {
    const Vector6<Scalar> p = MultiplyConstant<Scalar, 6, 6>(data_->symmetric_mass, nu);
    const Eigen::Matrix<Scalar, 3, 1> v = nu.template head<3>(), omega = nu.template tail<3>();
    const Eigen::Matrix<Scalar, 3, 1> p1 = p.template head<3>(), p2 = p.template tail<3>();
    Vector6<Scalar> c;
    c.template head<3>() = Cross<Scalar>(omega, p1);
    c.template tail<3>() = Cross<Scalar>(v, p1) + Cross<Scalar>(omega, p2);
    return c;
  }

  /// D(ν) = D_l + diag(d_q ⊙ |ν|).
  template <typename Scalar>
  Eigen::Matrix<Scalar, 6, 6> DampingMatrix(const Vector6<Scalar>& nu) const {
    using std::abs;
    Eigen::Matrix<Scalar, 6, 6> d = data_->parameters.linear_damping.template cast<Scalar>();
    for (int i = 0; i < 6; ++i) d(i, i) += data_->parameters.quadratic_damping(i) * abs(nu(i));
    return d;
  }

  /// g(η) of Fossen 2011 eq. (4.6): W at r_G, B at r_B, for roll φ and pitch θ (yaw and position
  /// do not enter).
  template <typename Scalar>
  Vector6<Scalar> Restoring(const Scalar& roll, const Scalar& pitch) const {
    using std::cos;
    using std::sin;
    const Parameters& p = data_->parameters;
    const double w = p.weight, b = p.buoyancy;
    const Eigen::Vector3d& rg = p.center_of_gravity;
    const Eigen::Vector3d& rb = p.center_of_buoyancy;
    const Scalar sphi = sin(roll), cphi = cos(roll), sth = sin(pitch), cth = cos(pitch);
    const double x_moment = rg(0) * w - rb(0) * b, y_moment = rg(1) * w - rb(1) * b, z_moment = rg(2) * w - rb(2) * b;
    Vector6<Scalar> g;
    g(0) = (w - b) * sth;
    g(1) = -(w - b) * cth * sphi;
    g(2) = -(w - b) * cth * cphi;
    g(3) = -y_moment * cth * cphi + z_moment * cth * sphi;
    g(4) = z_moment * sth + x_moment * cth * cphi;
    g(5) = -x_moment * cth * sphi - y_moment * sth;
    return g;
  }

  /// ẋ = [M⁻¹ (T F + w − C(ν)ν − D(ν)ν − g(η)); J(η) ν].
  template <typename Scalar>
  State<Scalar> Derivative(const State<Scalar>& x, const Input<Scalar>& thrust, const Disturbance<Scalar>& w) const {
    using std::abs;
    using std::cos;
    using std::sin;
    using std::tan;
    const Vector6<Scalar> nu = x.template head<6>();
    const Scalar sphi = sin(x(kRoll)), cphi = cos(x(kRoll));
    const Scalar sth = sin(x(kPitch)), cth = cos(x(kPitch)), tth = tan(x(kPitch));
    const Scalar spsi = sin(x(kYaw)), cpsi = cos(x(kYaw));

    Vector6<Scalar> force = MultiplyConstant<Scalar, 6, Nu>(data_->allocation, thrust) + w;
    force -= CoriolisTimesVelocity<Scalar>(nu);
    force -= MultiplyConstant<Scalar, 6, 6>(data_->parameters.linear_damping, nu);
    for (int i = 0; i < 6; ++i) force(i) -= data_->parameters.quadratic_damping(i) * abs(nu(i)) * nu(i);
    force -= Restoring<Scalar>(x(kRoll), x(kPitch));

    State<Scalar> xdot;
    xdot.template head<6>() = MultiplyConstant<Scalar, 6, 6>(data_->mass_inverse, force);
    const Scalar& u = x(kSurge);
    const Scalar& v = x(kSway);
    const Scalar& heave = x(kHeave);
    const Scalar& p = x(kRollRate);
    const Scalar& q = x(kPitchRate);
    const Scalar& r = x(kYawRate);
    // Position: R(Θ) = Rz(ψ) Ry(θ) Rx(φ) (Fossen eq. 2.18), the rows of koch2017 (A.8)–(A.10).
    xdot(kNorth) = cpsi * cth * u + (cpsi * sth * sphi - spsi * cphi) * v + (spsi * sphi + cpsi * cphi * sth) * heave;
    xdot(kEast) = spsi * cth * u + (cpsi * cphi + sphi * sth * spsi) * v + (spsi * sth * cphi - cpsi * sphi) * heave;
    xdot(kDown) = -sth * u + cth * sphi * v + cth * cphi * heave;
    // Angles: T(Θ) (Fossen eq. 2.28), singular at θ = ±90°.
    xdot(kRoll) = p + sphi * tth * q + cphi * tth * r;
    xdot(kPitch) = cphi * q - sphi * r;
    xdot(kYaw) = (sphi * q + cphi * r) / cth;
    return xdot;
  }

  /// τ = T F, column i = [d_i; r_i × d_i]. Row order [X Y Z K M N].
  const Eigen::Matrix<double, 6, Nu>& Allocation() const { return data_->allocation; }

  /// M = M_RB + M_A.
  const Matrix6d& MassMatrix() const { return data_->mass; }

  const Info& info() const { return data_->info; }
  const Parameters& parameters() const { return data_->parameters; }

 private:
  // Shared and immutable: copies of the model (the generator's adapters hold several) share the
  // strings that info() points into.
  struct Data {
    explicit Data(Parameters p) : parameters(std::move(p)) {
      mass = parameters.rigid_body_mass + parameters.added_mass;
      symmetric_mass = 0.5 * (mass + mass.transpose());
      mass_inverse = mass.inverse();
      info.name = parameters.name.c_str();
      info.summary = parameters.summary.c_str();
      info.states = {{{"u", "m/s", "surge velocity (body)"},
                      {"v", "m/s", "sway velocity (body)"},
                      {"w", "m/s", "heave velocity (body)"},
                      {"p", "rad/s", "roll rate (body)"},
                      {"q", "rad/s", "pitch rate (body)"},
                      {"r", "rad/s", "yaw rate (body)"},
                      {"x", "m", "north position (NED)"},
                      {"y", "m", "east position (NED)"},
                      {"z", "m", "depth (NED, down positive)"},
                      {"phi", "rad", "roll angle"},
                      {"theta", "rad", "pitch angle"},
                      {"psi", "rad", "yaw angle"}}};
      info.disturbances = {{{"w1", "N", "surge force (body)"},
                            {"w2", "N", "sway force (body)"},
                            {"w3", "N", "heave force (body)"},
                            {"w4", "N m", "roll moment (body)"},
                            {"w5", "N m", "pitch moment (body)"},
                            {"w6", "N m", "yaw moment (body)"}}};
      for (int i = 0; i < Nu; ++i) {
        const FossenThruster& t = parameters.thrusters[static_cast<std::size_t>(i)];
        info.inputs[static_cast<std::size_t>(i)] = {t.name.c_str(), "N", t.description.c_str()};
        info.input_lower[static_cast<std::size_t>(i)] = t.lower;
        info.input_upper[static_cast<std::size_t>(i)] = t.upper;
        info.thrusters[static_cast<std::size_t>(i)] = {t.name.c_str(),
                                                       {t.position(0), t.position(1), t.position(2)},
                                                       {t.direction(0), t.direction(1), t.direction(2)}};
      }
      for (int i = 0; i < 12; ++i) {
        info.velocity_state[static_cast<std::size_t>(i)] = i < 6;
        info.angle_state[static_cast<std::size_t>(i)] = i >= 9;
      }
      allocation = AllocationFromThrusters<Nu>(info.thrusters);
    }
    Data(const Data&) = delete;
    Data& operator=(const Data&) = delete;

    Parameters parameters;
    Matrix6d mass, symmetric_mass, mass_inverse;
    Eigen::Matrix<double, 6, Nu> allocation;
    Info info{};
  };

  std::shared_ptr<const Data> data_;
};

}  // namespace holdfast::models
