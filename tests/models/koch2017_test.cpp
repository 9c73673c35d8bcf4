// koch2017: trim, thruster allocation against the printed coefficients of (A.2)–(A.7), the
// kinematic rows against eq. (2.5), and double vs AutoDiff evaluation.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/LU>
#include <unsupported/Eigen/AutoDiff>
#include <doctest/doctest.h>

#include "holdfast/models/koch2017.hpp"
#include "holdfast/models/registry.hpp"

namespace {

using holdfast::models::Koch2017;
using State = Koch2017::State<double>;
using Input = Koch2017::Input<double>;
using Disturbance = Koch2017::Disturbance<double>;

constexpr int kNumArguments = Koch2017::kNumStates + Koch2017::kNumInputs + Koch2017::kNumDisturbances;
using Ad = Eigen::AutoDiffScalar<Eigen::Matrix<double, kNumArguments, 1>>;

// f and its Jacobians at (x, F, w), by forward AD over all 24 arguments.
struct Linearisation {
  State value;
  Eigen::Matrix<double, Koch2017::kNumStates, Koch2017::kNumStates> by_state;
  Eigen::Matrix<double, Koch2017::kNumStates, Koch2017::kNumInputs> by_input;
  Eigen::Matrix<double, Koch2017::kNumStates, Koch2017::kNumDisturbances> by_disturbance;
};

Linearisation Linearise(const State& x, const Input& thrust, const Disturbance& w) {
  Koch2017::State<Ad> x_ad;
  Koch2017::Input<Ad> thrust_ad;
  Koch2017::Disturbance<Ad> w_ad;
  int seed = 0;
  for (int i = 0; i < Koch2017::kNumStates; ++i) x_ad(i) = Ad(x(i), kNumArguments, seed++);
  for (int i = 0; i < Koch2017::kNumInputs; ++i) thrust_ad(i) = Ad(thrust(i), kNumArguments, seed++);
  for (int i = 0; i < Koch2017::kNumDisturbances; ++i) w_ad(i) = Ad(w(i), kNumArguments, seed++);
  const Koch2017::State<Ad> xdot = Koch2017{}.Derivative(x_ad, thrust_ad, w_ad);
  Linearisation result;
  for (int i = 0; i < Koch2017::kNumStates; ++i) {
    result.value(i) = xdot(i).value();
    const auto& d = xdot(i).derivatives();
    result.by_state.row(i) = d.segment<Koch2017::kNumStates>(0).transpose();
    result.by_input.row(i) = d.segment<Koch2017::kNumInputs>(Koch2017::kNumStates).transpose();
    result.by_disturbance.row(i) =
        d.segment<Koch2017::kNumDisturbances>(Koch2017::kNumStates + Koch2017::kNumInputs).transpose();
  }
  return result;
}

// Non-equilibrium test points: every velocity, angle and input non-zero, signs mixed, angles away
// from the θ = ±90° singularity of the Euler kinematics.
struct Point {
  State x;
  Input thrust;
  Disturbance w;
};

std::array<Point, 3> TestPoints() {
  std::array<Point, 3> points;
  points[0].x << 0.8, -0.2, 0.1, 0.3, -0.25, 0.4, 1.0, -2.0, 3.0, 0.2, -0.3, 0.7;
  points[0].thrust << 20, -10, 35, -5, 29, 31;
  points[0].w << 3, -4, 5, 0.5, -1.5, 2;
  points[1].x << -1.2, 0.35, -0.4, -0.6, 0.5, -0.9, -5.0, 0.5, 0.2, -0.9, 1.1, -2.5;
  points[1].thrust << -50, 50, 50, -50, -50, 50;
  points[1].w << -10, 0, 7, -1, 2, -3;
  points[2].x << 2.1, 0.0, 2.1, 0.05, 0.27, -0.01, 0.0, 0.0, 1.5, 0.01, -0.785, 3.0;
  points[2].thrust << 1, 2, 3, 4, 5, 6;
  points[2].w << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  return points;
}

// Z-Y-X rotation body → NED, R = Rz(ψ)·Ry(θ)·Rx(φ), built from elementary rotations so that it
// is independent of the expanded entries of eq. (2.5) and (A.8)–(A.10).
Eigen::Matrix3d RotationBodyToNed(double roll, double pitch, double yaw) {
  Eigen::Matrix3d rx, ry, rz;
  rx << 1, 0, 0, 0, std::cos(roll), -std::sin(roll), 0, std::sin(roll), std::cos(roll);
  ry << std::cos(pitch), 0, std::sin(pitch), 0, 1, 0, -std::sin(pitch), 0, std::cos(pitch);
  rz << std::cos(yaw), -std::sin(yaw), 0, std::sin(yaw), std::cos(yaw), 0, 0, 0, 1;
  return rz * ry * rx;
}

}  // namespace

TEST_CASE("models/koch2017: the trim thrust F5 = F6 = 0.2/(2*3.4e-3) holds the level vehicle still") {
  // (A.4) at rest and level: dw/dt = 3.4e-3 (F5 + F6) - 0.2 cosφ cosθ; (A.6): F5 = F6 gives no
  // pitch moment. The model's heave row with F5 = F6 = t is affine in t: its value at t = 0 and its
  // slope from t = 0 to 1 must be the printed -0.2 and 2 * 3.4e-3, and its root the trim. Rounding:
  // a few ulp of the 0.2 term (3e-17 each), 1e-14 of the 6.8e-3 slope; tolerance 1e-12 relative.
  const double trim = 0.2 / (2.0 * 3.4e-3);
  const auto heave_rate = [](double t) {
    Input f = Input::Zero();
    f(4) = t;
    f(5) = t;
    return Koch2017{}.Derivative(State::Zero().eval(), f, Disturbance::Zero().eval())(Koch2017::kHeave);
  };
  const double intercept = heave_rate(0.0), slope = heave_rate(1.0) - intercept;
  CHECK(intercept == doctest::Approx(-0.2).epsilon(1e-12));
  CHECK(slope == doctest::Approx(2.0 * 3.4e-3).epsilon(1e-12));
  CHECK(-intercept / slope == doctest::Approx(trim).epsilon(1e-12));
  Input thrust = Input::Zero();
  thrust(4) = trim;
  thrust(5) = trim;
  // Any position and heading: the dynamics do not depend on x, y, z or ψ.
  for (const double yaw : {0.0, 0.7, -2.9}) {
    State x = State::Zero();
    x(Koch2017::kNorth) = 1.0;
    x(Koch2017::kEast) = -2.0;
    x(Koch2017::kDown) = 3.0;
    x(Koch2017::kYaw) = yaw;
    const State xdot = Koch2017{}.Derivative(x, thrust, Disturbance::Zero().eval());
    // Only the heave row is non-zero in exact arithmetic; it cancels to a few ulp of 0.2.
    CHECK(xdot.cwiseAbs().maxCoeff() < 1e-12);
  }
}

TEST_CASE("models/koch2017: the allocation matrix has the hand-derived entries of Appendix A.1") {
  // Rows X Y Z K M N, columns F1…F6; moments r × d with r_T from A.1 (see model_info.hpp).
  Eigen::Matrix<double, 6, 6> expected;
  expected << 1, 1, 0, 0, 0, 0,      //
      0, 0, 1, 1, 0, 0,              //
      0, 0, 0, 0, 1, 1,              //
      0, 0, 0, 0, 0, 0,              //
      0, 0, 0, 0, -0.6, 0.6,         //
      -0.2, 0.2, 0.7, -0.7, 0, 0;
  // Each entry is a single product of a position component and 0 or 1: exact.
  CHECK(Koch2017{}.Allocation() == expected);
  // The roll row is zero, so T is singular (rank 5) and eq. (2.36)'s u = T⁻¹τ does not exist.
  CHECK(Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>>(Koch2017{}.Allocation()).rank() == 5);
}

TEST_CASE("models/koch2017: the disturbance enters the velocity rows through diag(9.1e-3, 3.4e-3, 3.4e-3, 0.3, 0.017, 0.017)") {
  // f is linear in w, so ∂f/∂w is the printed coefficient exactly, at any point.
  for (const Point& point : TestPoints()) {
    const Linearisation lin = Linearise(point.x, point.thrust, point.w);
    Eigen::Matrix<double, 12, 6> expected = Eigen::Matrix<double, 12, 6>::Zero();
    expected.topRows<6>().diagonal() << 9.1e-3, 3.4e-3, 3.4e-3, 0.3, 0.017, 0.017;
    CHECK(lin.by_disturbance == expected);
  }
}

TEST_CASE("models/koch2017: diag(df/dw) * T reproduces the printed thrust coefficients of (A.2)-(A.7)") {
  // (A.2)–(A.7) are M⁻¹(T F + w) + …: the disturbance coefficients are the effective inverse
  // inertia, and times T they must give the thrust coefficients. The thesis rounds every product
  // to two significant digits (0.6·0.017 = 0.0102 → 0.01, 0.7·0.017 = 0.0119 → 0.012), so a
  // printed coefficient c is within half a unit of its second digit of the product: ≤ 5 % of c.
  const Point point = TestPoints()[0];
  const Linearisation lin = Linearise(point.x, point.thrust, point.w);
  const Eigen::Matrix<double, 6, 6> inverse_inertia = lin.by_disturbance.topRows<6>();
  const Eigen::Matrix<double, 6, 6> predicted = inverse_inertia * Koch2017{}.Allocation();
  const Eigen::Matrix<double, 6, 6> printed = lin.by_input.topRows<6>();
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      CAPTURE(i);
      CAPTURE(j);
      if (predicted(i, j) == 0.0) {
        CHECK(printed(i, j) == 0.0);  // same zero pattern: no thruster acts where T says it cannot
      } else {
        CHECK(std::abs(printed(i, j) - predicted(i, j)) <= 0.05 * std::abs(printed(i, j)));
        CHECK(std::signbit(printed(i, j)) == std::signbit(predicted(i, j)));
      }
    }
  }
  // The pose rows do not see the thrust.
  CHECK(lin.by_input.bottomRows<6>().isZero(0.0));
}

TEST_CASE("models/koch2017: the position rows are R(phi, theta, psi) times the body velocity (eq. 2.5, y row fixed)") {
  // Checks the fix of (A.9): the printed u·cosψ·cosθ would fail this at ψ ≠ ±45°.
  for (const Point& point : TestPoints()) {
    const State xdot = Koch2017{}.Derivative(point.x, point.thrust, point.w);
    const Eigen::Matrix3d rotation =
        RotationBodyToNed(point.x(Koch2017::kRoll), point.x(Koch2017::kPitch), point.x(Koch2017::kYaw));
    const Eigen::Vector3d expected = rotation * point.x.segment<3>(Koch2017::kSurge);
    // Both sides sum three products of O(1) terms: 1e-14 is about 50 ulp of the largest.
    CHECK((xdot.segment<3>(Koch2017::kNorth) - expected).cwiseAbs().maxCoeff() < 1e-14);
  }
}

TEST_CASE("models/koch2017: the angle rows are the Euler-rate map of eq. (2.5) applied to the body rates") {
  for (const Point& point : TestPoints()) {
    const State xdot = Koch2017{}.Derivative(point.x, point.thrust, point.w);
    const double roll = point.x(Koch2017::kRoll), pitch = point.x(Koch2017::kPitch);
    Eigen::Matrix3d euler_rate_map;
    euler_rate_map << 1, std::sin(roll) * std::tan(pitch), std::cos(roll) * std::tan(pitch),  //
        0, std::cos(roll), -std::sin(roll),                                                   //
        0, std::sin(roll) / std::cos(pitch), std::cos(roll) / std::cos(pitch);
    const Eigen::Vector3d expected = euler_rate_map * point.x.segment<3>(Koch2017::kRollRate);
    // 1/cosθ ≤ 2.2 at the test points: 1e-14 is still tens of ulp.
    CHECK((xdot.segment<3>(Koch2017::kRoll) - expected).cwiseAbs().maxCoeff() < 1e-14);
  }
}

TEST_CASE("models/koch2017: double and AutoDiff evaluations of Derivative agree to a few ulp") {
  // The same expressions in the same order: bitwise equal unless the compiler contracts a·b + c
  // into an FMA in one instantiation and not the other. 4 ulp of max(1, |ẋ_i|) covers that.
  const double eps = std::numeric_limits<double>::epsilon();
  for (const Point& point : TestPoints()) {
    const State xdot = Koch2017{}.Derivative(point.x, point.thrust, point.w);
    const Linearisation lin = Linearise(point.x, point.thrust, point.w);
    for (int i = 0; i < Koch2017::kNumStates; ++i) {
      CAPTURE(i);
      CHECK(std::abs(lin.value(i) - xdot(i)) <= 4.0 * eps * std::max(1.0, std::abs(xdot(i))));
    }
  }
}

TEST_CASE("models/koch2017: the registry finds the model by name and nothing else") {
  bool found = false;
  CHECK(holdfast::models::VisitModel("koch2017", [&found](const auto& model) {
    found = std::string_view(model.info().name) == "koch2017";
  }));
  CHECK(found);
  CHECK_FALSE(holdfast::models::VisitModel("koch2018", [](const auto&) {}));
}
