#pragma once
/// @file
/// The thesis vehicle (Koch 2017, Appendix A): a fictional 6-thruster torpedo-shaped AUV.
///
///   ẋ = f(x, F, w),   x = [u v w p q r x y z φ θ ψ]ᵀ,   F = [F1 … F6]ᵀ [N],   w = [w1 … w6]ᵀ
///
/// x: body velocities (surge, sway, heave [m/s]; roll, pitch, yaw rates [rad/s]) followed by the
/// NED pose (x, y, z [m]; φ, θ, ψ [rad], ZYX Euler). F: thruster forces, |Fi| ≤ 50 N.
/// w: body-frame generalised disturbance force [X Y Z K M N] in [N, N m] (the manipulator).
///
/// Eqs. (A.2)–(A.13) exactly as printed, with the two kinematic fixes required by eq. (2.5):
///   ẏ's surge term is u·sinψ·cosθ (printed: u·cosψ·cosθ), and ψ̇ = (q sinφ + r cosφ)/cosθ.
/// The appendix is the reference even where chapter 2 disagrees; docs/model.md lists every
/// typo and inconsistency found, e.g. 1/(m + A2) = 3.4e-3 implies m + A2 ≈ 294 kg, not the
/// 170.7 kg of eq. (2.17), and the Munk moments of C_A(ν) are absent from (A.6)/(A.7).
///
/// In code the SNAME letters are not identifiers (u, w, N mean input, disturbance, horizon in
/// MPC); use the index constants below.

#include <array>

#include <Eigen/Core>

#include "holdfast/models/model_info.hpp"

namespace holdfast::models {

/// Relative changes of the physical parameter groups behind the appendix's coefficients, for
/// robustness studies (all 1: the appendix exactly, bit for bit). Each velocity row of (A.2)–(A.7)
/// is one DoF's Newton–Euler equation divided by its inertia M_ii, so
/// - inertia[i] scales M_ii (body DoF order u v w p q r): every term of row i is divided by it and
///   the Coriolis terms use the perturbed inertias of the DoFs they couple;
/// - damping[i] scales the linear and quadratic damping of DoF i;
/// - buoyancy scales the net buoyancy B − W (the restoring terms of the surge, sway and heave rows);
/// - righting scales the metacentric moment z_B·B (the restoring terms of the roll and pitch rows).
struct Koch2017Perturbation {
  std::array<double, 6> inertia{1.0, 1.0, 1.0, 1.0, 1.0, 1.0};
  std::array<double, 6> damping{1.0, 1.0, 1.0, 1.0, 1.0, 1.0};
  double buoyancy = 1.0;
  double righting = 1.0;

  /// The appendix's inertias M_ii = 1/coefficient, split into the rigid body's part and the added
  /// mass: m = 100 kg (A.1) in surge, sway, heave; roll has no added mass (A4 = 0); for pitch and
  /// yaw the rigid share 19.3/(19.3 + 19.9) of eq. (2.17)'s cylinder formulas (docs/model.md §2).
  static constexpr std::array<double, 6> kInertia{1.0 / 9.1e-3, 1.0 / 3.4e-3, 1.0 / 3.4e-3, 1.0 / 0.3, 1.0 / 0.017, 1.0 / 0.017};
  static constexpr std::array<double, 6> kRigidShare{100.0 * 9.1e-3, 100.0 * 3.4e-3, 100.0 * 3.4e-3, 1.0, 19.3 / 39.2, 19.3 / 39.2};

  /// Inertia factors from a factor on the rigid-body mass/inertia and one on each added mass:
  /// M_ii' / M_ii = share_i · mass + (1 − share_i) · added_mass[i].
  static std::array<double, 6> InertiaFactors(double mass, const std::array<double, 6>& added_mass) {
    std::array<double, 6> k{};
    for (size_t i = 0; i < 6; ++i) k[i] = kRigidShare[i] * mass + (1.0 - kRigidShare[i]) * added_mass[i];
    return k;
  }
};

class Koch2017 {
 public:
  static constexpr int kNumStates = 12;
  static constexpr int kNumInputs = 6;
  static constexpr int kNumDisturbances = 6;

  // State indices.
  static constexpr int kSurge = 0, kSway = 1, kHeave = 2, kRollRate = 3, kPitchRate = 4, kYawRate = 5;
  static constexpr int kNorth = 6, kEast = 7, kDown = 8, kRoll = 9, kPitch = 10, kYaw = 11;

  template <typename Scalar> using State = Eigen::Matrix<Scalar, kNumStates, 1>;
  template <typename Scalar> using Input = Eigen::Matrix<Scalar, kNumInputs, 1>;
  template <typename Scalar> using Disturbance = Eigen::Matrix<Scalar, kNumDisturbances, 1>;
  using Info = ModelInfo<kNumStates, kNumInputs, kNumDisturbances>;

  Koch2017() = default;
  /// The vehicle with perturbed parameter groups (robustness studies; the generator uses Koch2017()).
  explicit Koch2017(const Koch2017Perturbation& perturbation) : p_(perturbation) {}
  const Koch2017Perturbation& perturbation() const { return p_; }

  /// ẋ = f(x, F, w), eqs. (A.2)–(A.13) with the two fixes above. Branch-free in Scalar.
  template <typename Scalar>
  State<Scalar> Derivative(const State<Scalar>& x, const Input<Scalar>& F,
                           const Disturbance<Scalar>& w) const {
    using std::abs;  // ADL picks the AutoDiffScalar overloads
    using std::cos;
    using std::sin;
    using std::tan;
    const Scalar& surge = x(kSurge);
    const Scalar& sway = x(kSway);
    const Scalar& heave = x(kHeave);
    const Scalar& roll_rate = x(kRollRate);
    const Scalar& pitch_rate = x(kPitchRate);
    const Scalar& yaw_rate = x(kYawRate);
    const Scalar sphi = sin(x(kRoll)), cphi = cos(x(kRoll));
    const Scalar sth = sin(x(kPitch)), cth = cos(x(kPitch)), tth = tan(x(kPitch));
    const Scalar spsi = sin(x(kYaw)), cpsi = cos(x(kYaw));

    // Perturbation factors (all exactly 1 for the appendix, which leaves every product unchanged).
    const std::array<double, 6>& k = p_.inertia;
    const std::array<double, 6>& d = p_.damping;
    const double a0 = 1.0 / k[0], a1 = 1.0 / k[1], a2 = 1.0 / k[2], a3 = 1.0 / k[3], a4 = 1.0 / k[4], a5 = 1.0 / k[5];
    constexpr double kIx = Koch2017Perturbation::kInertia[3], kIy = Koch2017Perturbation::kInertia[4];
    constexpr double kIz = Koch2017Perturbation::kInertia[5];
    const double pitch_coriolis = 0.94 * ((kIz * k[5] - kIx * k[3]) / (kIz - kIx)) * a4;  // (I_z − I_x)/I_y
    const double yaw_coriolis = 0.94 * ((kIy * k[4] - kIx * k[3]) / (kIy - kIx)) * a5;    // (I_y − I_x)/I_z

    State<Scalar> xdot;
    // (A.2) surge
    xdot(kSurge) = (9.1e-3 * a0) * F(0) + (9.1e-3 * a0) * F(1) + (9.1e-3 * a0) * w(0) + (0.54 * p_.buoyancy * a0) * sth -
                   (2.6 * k[2] * a0) * pitch_rate * heave + (2.6 * k[1] * a0) * yaw_rate * sway -
                   (9.1e-3 * a0) * surge * ((28.3 * d[0]) * abs(surge) + 15.0 * d[0]);
    // (A.3) sway
    xdot(kSway) = (3.4e-3 * a1) * F(2) + (3.4e-3 * a1) * F(3) + (3.4e-3 * a1) * w(1) -
                  (3.4e-3 * a1) * sway * ((675.0 * d[1]) * abs(sway) + 20.0 * d[1]) - (0.2 * p_.buoyancy * a1) * cth * sphi +
                  (k[2] * a1) * roll_rate * heave - (0.38 * k[0] * a1) * yaw_rate * surge;
    // (A.4) heave
    xdot(kHeave) = (3.4e-3 * a2) * F(4) + (3.4e-3 * a2) * F(5) + (3.4e-3 * a2) * w(2) - (0.2 * p_.buoyancy * a2) * cphi * cth -
                   (3.4e-3 * a2) * heave * ((675.0 * d[2]) * abs(heave) + 20.0 * d[2]) - (k[1] * a2) * roll_rate * sway +
                   (0.38 * k[0] * a2) * pitch_rate * surge;
    // (A.5) roll rate
    xdot(kRollRate) = (0.3 * a3) * w(3) - (1.5 * d[3] * a3) * roll_rate - (9.2 * p_.righting * a3) * cth * sphi;
    // (A.6) pitch rate
    xdot(kPitchRate) = (0.01 * a4) * F(5) - (0.01 * a4) * F(4) + (0.017 * a4) * w(4) - (0.53 * p_.righting * a4) * sth -
                       (0.017 * a4) * pitch_rate * ((112.5 * d[4]) * abs(pitch_rate) + 20.0 * d[4]) +
                       pitch_coriolis * roll_rate * yaw_rate;
    // (A.7) yaw rate
    xdot(kYawRate) = (3.4e-3 * a5) * F(1) - (3.4e-3 * a5) * F(0) + (0.012 * a5) * F(2) - (0.012 * a5) * F(3) +
                     (0.017 * a5) * w(5) - (0.017 * a5) * yaw_rate * ((112.5 * d[5]) * abs(yaw_rate) + 20.0 * d[5]) -
                     yaw_coriolis * roll_rate * pitch_rate;
    // (A.8) north
    xdot(kNorth) = heave * (sphi * spsi + cphi * cpsi * sth) - sway * (cphi * spsi - cpsi * sphi * sth) +
                   surge * cpsi * cth;
    // (A.9) east, with the surge term u·sinψ·cosθ of eq. (2.5) (printed: u·cosψ·cosθ)
    xdot(kEast) = sway * (cphi * cpsi + sphi * spsi * sth) - heave * (cpsi * sphi - cphi * spsi * sth) +
                  surge * spsi * cth;
    // (A.10) down
    xdot(kDown) = heave * cphi * cth - surge * sth + sway * cth * sphi;
    // (A.11) roll
    xdot(kRoll) = roll_rate + yaw_rate * cphi * tth + pitch_rate * sphi * tth;
    // (A.12) pitch
    xdot(kPitch) = pitch_rate * cphi - yaw_rate * sphi;
    // (A.13) yaw, as (q sinφ + r cosφ)/cosθ from eq. (2.5)
    xdot(kYaw) = (yaw_rate * cphi + pitch_rate * sphi) / cth;
    return xdot;
  }

  /// τ = T F: the thruster geometry of Appendix A.1, moments r × f. Row order [X Y Z K M N].
  Eigen::Matrix<double, 6, kNumInputs> Allocation() const { return AllocationFromThrusters<kNumInputs>(info().thrusters); }

  const Info& info() const { return kInfo; }

 private:
  Koch2017Perturbation p_;

  // Appendix A.1. The thesis prints every position as r_T1; the order below is the one of the
  // list (surge port/starboard, sway bow/stern, heave bow/stern). "Port" at y = +0.2 m is the
  // starboard side in the FRD frame; the sign follows the printed coefficients of (A.7).
  static constexpr Info kInfo{
      "koch2017",
      "Koch (KTH 2017) fictional 6-thruster AUV, Appendix A, eqs. (A.2)-(A.13) with the eq. (2.5) fixes",
      {{{"u", "m/s", "surge velocity (body)"},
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
        {"psi", "rad", "yaw angle"}}},
      {{{"F1", "N", "surge thruster, r = (0, 0.2, 0) m"},
        {"F2", "N", "surge thruster, r = (0, -0.2, 0) m"},
        {"F3", "N", "sway thruster, bow, r = (0.7, 0, 0) m"},
        {"F4", "N", "sway thruster, stern, r = (-0.7, 0, 0) m"},
        {"F5", "N", "heave thruster, bow, r = (0.6, 0, 0) m"},
        {"F6", "N", "heave thruster, stern, r = (-0.6, 0, 0) m"}}},
      {{{"w1", "N", "surge force (body)"},
        {"w2", "N", "sway force (body)"},
        {"w3", "N", "heave force (body)"},
        {"w4", "N m", "roll moment (body)"},
        {"w5", "N m", "pitch moment (body)"},
        {"w6", "N m", "yaw moment (body)"}}},
      {-50.0, -50.0, -50.0, -50.0, -50.0, -50.0},
      {50.0, 50.0, 50.0, 50.0, 50.0, 50.0},
      {true, true, true, true, true, true, false, false, false, false, false, false},
      {false, false, false, false, false, false, false, false, false, true, true, true},
      {{{"F1", {0.0, 0.2, 0.0}, {1.0, 0.0, 0.0}},
        {"F2", {0.0, -0.2, 0.0}, {1.0, 0.0, 0.0}},
        {"F3", {0.7, 0.0, 0.0}, {0.0, 1.0, 0.0}},
        {"F4", {-0.7, 0.0, 0.0}, {0.0, 1.0, 0.0}},
        {"F5", {0.6, 0.0, 0.0}, {0.0, 0.0, 1.0}},
        {"F6", {-0.6, 0.0, 0.0}, {0.0, 0.0, 1.0}}}}};
};

}  // namespace holdfast::models
