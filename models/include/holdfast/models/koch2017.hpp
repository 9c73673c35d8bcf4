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

    State<Scalar> xdot;
    // (A.2) surge
    xdot(kSurge) = 9.1e-3 * F(0) + 9.1e-3 * F(1) + 9.1e-3 * w(0) + 0.54 * sth - 2.6 * pitch_rate * heave +
                   2.6 * yaw_rate * sway - 9.1e-3 * surge * (28.3 * abs(surge) + 15.0);
    // (A.3) sway
    xdot(kSway) = 3.4e-3 * F(2) + 3.4e-3 * F(3) + 3.4e-3 * w(1) - 3.4e-3 * sway * (675.0 * abs(sway) + 20.0) -
                  0.2 * cth * sphi + roll_rate * heave - 0.38 * yaw_rate * surge;
    // (A.4) heave
    xdot(kHeave) = 3.4e-3 * F(4) + 3.4e-3 * F(5) + 3.4e-3 * w(2) - 0.2 * cphi * cth -
                   3.4e-3 * heave * (675.0 * abs(heave) + 20.0) - roll_rate * sway + 0.38 * pitch_rate * surge;
    // (A.5) roll rate
    xdot(kRollRate) = 0.3 * w(3) - 1.5 * roll_rate - 9.2 * cth * sphi;
    // (A.6) pitch rate
    xdot(kPitchRate) = 0.01 * F(5) - 0.01 * F(4) + 0.017 * w(4) - 0.53 * sth -
                       0.017 * pitch_rate * (112.5 * abs(pitch_rate) + 20.0) + 0.94 * roll_rate * yaw_rate;
    // (A.7) yaw rate
    xdot(kYawRate) = 3.4e-3 * F(1) - 3.4e-3 * F(0) + 0.012 * F(2) - 0.012 * F(3) + 0.017 * w(5) -
                     0.017 * yaw_rate * (112.5 * abs(yaw_rate) + 20.0) - 0.94 * roll_rate * pitch_rate;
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
