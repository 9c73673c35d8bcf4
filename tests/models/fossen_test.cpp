// The generic Fossen model: the identities of its terms (νᵀC(ν)ν = 0, νᵀD(ν)ν ≥ 0, g(η) = 0
// upright with W = B and the CG under the CB), M_RB against Newton–Euler about the origin, the
// kinematic rows, and double vs AutoDiff. Parameters are built here (the vehicle-file loader is
// host code, tested in tests/generator/vehicle_file_test.cpp).

#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <string_view>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <unsupported/Eigen/AutoDiff>
#include <doctest/doctest.h>

#include "holdfast/models/fossen.hpp"

namespace {

using holdfast::models::FossenModel;
using holdfast::models::FossenParameters;
using holdfast::models::Matrix6d;
using holdfast::models::Vector6d;
using Model = FossenModel<4>;
using State = Model::State<double>;
using Input = Model::Input<double>;
using Disturbance = Model::Disturbance<double>;

// A deliberately general vehicle: CG off the origin in all three axes (so M_RB has every
// coupling block), a full symmetric positive definite added mass, a non-diagonal dissipative
// linear damping, CB not above CG, four skewed thrusters.
FossenParameters<4> GeneralVehicle() {
  FossenParameters<4> p;
  p.name = "general";
  p.summary = "test vehicle";
  Eigen::Matrix3d inertia;
  inertia << 0.8, 0.05, -0.02, 0.05, 1.1, 0.03, -0.02, 0.03, 1.4;
  p.center_of_gravity = Eigen::Vector3d(0.02, -0.01, 0.05);
  p.rigid_body_mass = holdfast::models::RigidBodyMassMatrix(20.0, inertia, p.center_of_gravity);
  Matrix6d a = Matrix6d::Zero();
  a.diagonal() << 5.0, 9.0, 12.0, 0.2, 0.4, 0.3;
  a(0, 4) = a(4, 0) = 0.3;
  a(1, 5) = a(5, 1) = -0.2;
  a(2, 4) = a(4, 2) = 0.1;
  p.added_mass = a;
  Matrix6d d = Matrix6d::Zero();
  d.diagonal() << 10.0, 15.0, 20.0, 1.0, 1.5, 1.2;
  d(0, 5) = 0.5;  // non-symmetric, with a positive definite symmetric part
  d(5, 0) = -0.3;
  p.linear_damping = d;
  p.quadratic_damping << 50.0, 80.0, 90.0, 0.8, 0.6, 0.9;
  p.weight = 196.2;
  p.buoyancy = 199.0;
  p.center_of_buoyancy = Eigen::Vector3d(-0.01, 0.02, -0.03);
  const std::array<Eigen::Vector3d, 4> positions{Eigen::Vector3d(0.3, 0.2, 0.05), Eigen::Vector3d(0.3, -0.2, -0.05),
                                                 Eigen::Vector3d(-0.3, 0.2, 0.1), Eigen::Vector3d(-0.3, -0.2, 0.0)};
  const std::array<Eigen::Vector3d, 4> directions{Eigen::Vector3d(1, -1, 0.2), Eigen::Vector3d(1, 1, -0.3),
                                                  Eigen::Vector3d(0.1, 0.2, 1), Eigen::Vector3d(-0.2, 0.1, 1)};
  for (int i = 0; i < 4; ++i) {
    auto& t = p.thrusters[static_cast<size_t>(i)];
    t.name = "T" + std::to_string(i + 1);
    t.description = "test thruster";
    t.position = positions[static_cast<size_t>(i)];
    t.direction = directions[static_cast<size_t>(i)].normalized();
    t.lower = -40.0;
    t.upper = 50.0;
  }
  return p;
}

Vector6d RandomVector(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Vector6d v;
  for (int i = 0; i < 6; ++i) v(i) = u(rng);
  return v;
}

Eigen::Matrix3d RotationBodyToNed(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace

TEST_CASE("models/fossen: M = M_RB + M_A is symmetric positive definite and M_RB is Fossen's eq. 3.44") {
  const Model model(GeneralVehicle());
  const Matrix6d& m = model.MassMatrix();
  CHECK((m - m.transpose()).cwiseAbs().maxCoeff() == 0.0);
  CHECK(Eigen::SelfAdjointEigenSolver<Matrix6d>(m).eigenvalues().minCoeff() > 0.0);
  // Blocks of M_RB: m I, −m S(r_G), m S(r_G), I_G − m S(r_G)².
  const Matrix6d& rb = model.parameters().rigid_body_mass;
  const Eigen::Vector3d rg = model.parameters().center_of_gravity;
  CHECK(rb(0, 0) == 20.0);
  CHECK(rb(0, 4) == doctest::Approx(20.0 * rg(2)));   // −m S(r_G) row x, column q: m z_G
  CHECK(rb(1, 3) == doctest::Approx(-20.0 * rg(2)));  // row y, column p: −m z_G
  CHECK(rb(3, 3) == doctest::Approx(0.8 + 20.0 * (rg(1) * rg(1) + rg(2) * rg(2))));  // parallel axis
}

TEST_CASE("models/fossen: nu^T C(nu) nu = 0 and C(nu) is skew-symmetric (m2c)") {
  const Model model(GeneralVehicle());
  std::mt19937 rng(20240601);
  for (int k = 0; k < 50; ++k) {
    const Vector6d nu = RandomVector(rng, 2.0);
    const Matrix6d c = model.CoriolisMatrix<double>(nu);
    CHECK((c + c.transpose()).cwiseAbs().maxCoeff() == 0.0);
    const Vector6d cnu = model.CoriolisTimesVelocity<double>(nu);
    // Both forms are the same vector; nu^T C nu vanishes to rounding of |nu| |M nu| |nu|.
    CHECK((c * nu - cnu).cwiseAbs().maxCoeff() <= 1e-12 * (1.0 + cnu.cwiseAbs().maxCoeff()));
    const double scale = nu.norm() * (model.MassMatrix() * nu).norm() * nu.norm();
    CHECK(std::abs(nu.dot(cnu)) <= 1e-14 * scale);
  }
}

TEST_CASE("models/fossen: C_RB(nu) nu of a rigid body is Newton-Euler about the body origin") {
  // Rigid body alone (M_A = 0), CG at r_G: force m(ω × v + ω × (ω × r_G)), moment about the
  // origin ω × I_O ω + m r_G × (ω × v) (Fossen 2011 eqs. 3.19, 3.30 with ν̇ = 0).
  FossenParameters<4> p = GeneralVehicle();
  p.added_mass.setZero();
  const Model model(p);
  const Eigen::Vector3d rg = p.center_of_gravity;
  const Eigen::Matrix3d inertia_origin = p.rigid_body_mass.bottomRightCorner<3, 3>();
  std::mt19937 rng(7);
  for (int k = 0; k < 20; ++k) {
    const Vector6d nu = RandomVector(rng, 1.5);
    const Eigen::Vector3d v = nu.head<3>(), w = nu.tail<3>();
    Vector6d expected;
    expected << 20.0 * (w.cross(v) + w.cross(w.cross(rg))), w.cross(inertia_origin * w) + 20.0 * rg.cross(w.cross(v));
    CHECK((model.CoriolisTimesVelocity<double>(nu) - expected).cwiseAbs().maxCoeff() <= 1e-12);
  }
}

TEST_CASE("models/fossen: nu^T D(nu) nu >= 0 (damping dissipates)") {
  const FossenParameters<4> p = GeneralVehicle();
  const Model model(p);
  // sym(D_l): diagonal 10 15 20 1 1.5 1.2, (0, 5) = 0.1: smallest eigenvalue 1 (roll, uncoupled).
  const double lambda_min =
      Eigen::SelfAdjointEigenSolver<Matrix6d>(0.5 * (p.linear_damping + p.linear_damping.transpose())).eigenvalues().minCoeff();
  REQUIRE(lambda_min == doctest::Approx(1.0).epsilon(1e-12));
  std::mt19937 rng(11);
  for (int k = 0; k < 200; ++k) {
    const Vector6d nu = RandomVector(rng, 3.0);
    // At least the linear part's: nu^T D_l nu >= lambda_min(sym D_l) |nu|^2 (the quadratic part adds
    // sum d_q |nu_i|^3 >= 0); sums of six O(100) products, so 1e-12 relative covers the rounding.
    CHECK(nu.dot(model.DampingMatrix<double>(nu) * nu) >= (1.0 - 1e-12) * lambda_min * nu.squaredNorm());
    // D(nu) nu entry by entry: D_l nu + d_q |nu| nu (the form Derivative uses).
    const Vector6d expected = p.linear_damping * nu + p.quadratic_damping.cwiseProduct(nu.cwiseAbs()).cwiseProduct(nu);
    CHECK((model.DampingMatrix<double>(nu) * nu - expected).cwiseAbs().maxCoeff() <= 1e-12 * (1.0 + expected.cwiseAbs().maxCoeff()));
  }
  // By hand at nu = (1, 0, 0, 0, 0, -1): nu^T D_l nu = D00 + D55 - D05 - D50 = 10 + 1.2 - 0.5 + 0.3 = 11,
  // plus d_q,u + d_q,r = 50 + 0.9; decimal inputs, a handful of roundings: 1e-14 relative.
  Vector6d surge_yaw;
  surge_yaw << 1, 0, 0, 0, 0, -1;
  CHECK(surge_yaw.dot(model.DampingMatrix<double>(surge_yaw) * surge_yaw) == doctest::Approx(61.9).epsilon(1e-14));
}

TEST_CASE("models/fossen: g(eta) = 0 upright when W = B and the CG is directly under the CB") {
  FossenParameters<4> p = GeneralVehicle();
  p.weight = p.buoyancy = 150.0;
  p.center_of_gravity = Eigen::Vector3d(0.03, -0.02, 0.04);
  p.center_of_buoyancy = Eigen::Vector3d(0.03, -0.02, -0.01);  // 5 cm above the CG
  const Model model(p);
  CHECK(model.Restoring<double>(0.0, 0.0).cwiseAbs().maxCoeff() == 0.0);
  // Tilted, it restores: the moment −g opposes the angle (BG = 0.05 m).
  const double angle = 0.2;
  CHECK(model.Restoring<double>(angle, 0.0)(3) == doctest::Approx(0.05 * 150.0 * std::sin(angle)));
  CHECK(model.Restoring<double>(0.0, angle)(4) == doctest::Approx(0.05 * 150.0 * std::sin(angle)));
  CHECK(model.Restoring<double>(angle, 0.0).head<3>().cwiseAbs().maxCoeff() == 0.0);
  // With the CB off the vertical through the CG there is a moment upright: not an equilibrium.
  p.center_of_buoyancy = Eigen::Vector3d(0.05, -0.02, -0.01);
  CHECK(Model(p).Restoring<double>(0.0, 0.0)(4) == doctest::Approx((0.03 - 0.05) * 150.0));  // x_G W − x_B B
}

TEST_CASE("models/fossen: the position and angle rows are R(Theta) nu1 and T(Theta) nu2") {
  const Model model(GeneralVehicle());
  State x;
  x << 0.4, -0.3, 0.2, 0.1, -0.2, 0.3, 1.0, 2.0, 3.0, 0.3, -0.4, 2.0;
  const State xdot = model.Derivative<double>(x, Input::Zero(), Disturbance::Zero());
  const double phi = x(9), theta = x(10);
  const Eigen::Vector3d position_rate = RotationBodyToNed(phi, theta, x(11)) * x.head<3>();
  CHECK((xdot.segment<3>(6) - position_rate).cwiseAbs().maxCoeff() <= 1e-15);
  Eigen::Matrix3d t;
  t << 1, std::sin(phi) * std::tan(theta), std::cos(phi) * std::tan(theta), 0, std::cos(phi), -std::sin(phi), 0,
      std::sin(phi) / std::cos(theta), std::cos(phi) / std::cos(theta);
  CHECK((xdot.tail<3>() - t * x.segment<3>(3)).cwiseAbs().maxCoeff() <= 1e-15);
}

TEST_CASE("models/fossen: the velocity rows solve M nu_dot = T F + w - C(nu) nu - D(nu) nu - g(eta)") {
  const Model model(GeneralVehicle());
  State x;
  x << -0.5, 0.2, 0.3, -0.2, 0.1, 0.25, 0, 0, 0, -0.2, 0.3, 1.0;
  Input thrust;
  thrust << 10, -20, 30, 5;
  Disturbance w;
  w << 1, -2, 3, 0.4, -0.5, 0.6;
  const State xdot = model.Derivative<double>(x, thrust, w);
  const Vector6d nu = x.head<6>();
  const Vector6d rhs = model.Allocation() * thrust + w - model.CoriolisMatrix<double>(nu) * nu -
                       model.DampingMatrix<double>(nu) * nu - model.Restoring<double>(x(9), x(10));
  CHECK((model.MassMatrix() * xdot.head<6>() - rhs).cwiseAbs().maxCoeff() <= 1e-12);
  // Allocation column i = [d_i; r_i × d_i].
  const auto& t0 = model.parameters().thrusters[0];
  CHECK((model.Allocation().col(0).head<3>() - t0.direction).cwiseAbs().maxCoeff() == 0.0);
  CHECK((model.Allocation().col(0).tail<3>() - t0.position.cross(t0.direction)).cwiseAbs().maxCoeff() <= 1e-16);
}

TEST_CASE("models/fossen: double and AutoDiff evaluations of Derivative agree to a few ulp, with the FD Jacobian") {
  constexpr int kArguments = Model::kNumStates + Model::kNumInputs + Model::kNumDisturbances;
  using Ad = Eigen::AutoDiffScalar<Eigen::Matrix<double, kArguments, 1>>;
  const Model model(GeneralVehicle());
  State x;
  x << 0.8, -0.2, 0.1, 0.3, -0.25, 0.4, 1.0, -2.0, 3.0, 0.2, -0.3, 0.7;
  Input thrust;
  thrust << 20, -10, 35, -5;
  Disturbance w;
  w << 3, -4, 5, 0.5, -1.5, 2;
  Model::State<Ad> x_ad;
  Model::Input<Ad> thrust_ad;
  Model::Disturbance<Ad> w_ad;
  int seed = 0;
  for (int i = 0; i < Model::kNumStates; ++i) x_ad(i) = Ad(x(i), kArguments, seed++);
  for (int i = 0; i < Model::kNumInputs; ++i) thrust_ad(i) = Ad(thrust(i), kArguments, seed++);
  for (int i = 0; i < Model::kNumDisturbances; ++i) w_ad(i) = Ad(w(i), kArguments, seed++);
  const auto xdot_ad = model.Derivative<Ad>(x_ad, thrust_ad, w_ad);
  const State xdot = model.Derivative<double>(x, thrust, w);
  const double eps = std::numeric_limits<double>::epsilon();
  for (int i = 0; i < Model::kNumStates; ++i) {
    CAPTURE(i);
    CHECK(std::abs(xdot_ad(i).value() - xdot(i)) <= 4.0 * eps * std::max(1.0, std::abs(xdot(i))));
  }
  // Central differences on the states: error O(h²) ≈ 1e-10 with h = 1e-5, plus rounding ε/h.
  const double h = 1e-5;
  for (int j = 0; j < Model::kNumStates; ++j) {
    State plus = x, minus = x;
    plus(j) += h;
    minus(j) -= h;
    const State fd = (model.Derivative<double>(plus, thrust, w) - model.Derivative<double>(minus, thrust, w)) / (2.0 * h);
    for (int i = 0; i < Model::kNumStates; ++i) {
      CAPTURE(i);
      CAPTURE(j);
      CHECK(xdot_ad(i).derivatives()(j) == doctest::Approx(fd(i)).epsilon(1e-6).scale(1.0));
    }
  }
}

TEST_CASE("models/fossen: info() names the signals like koch2017 and carries the thrusters' limits") {
  const Model model(GeneralVehicle());
  const Model copy = model;  // copies share the strings info() points into
  CHECK(std::string_view(copy.info().name) == "general");
  CHECK(std::string_view(copy.info().states[10].name) == "theta");
  CHECK(std::string_view(copy.info().inputs[2].name) == "T3");
  CHECK(copy.info().input_lower[1] == -40.0);
  CHECK(copy.info().input_upper[3] == 50.0);
  CHECK(copy.info().velocity_state[5]);
  CHECK_FALSE(copy.info().velocity_state[6]);
  CHECK(copy.info().angle_state[11]);
}
