// koch2017 with perturbed parameter groups (robustness campaign): the identity perturbation is the
// appendix bit for bit, and each factor acts on exactly the terms docs/model.md says it does.

#include <array>
#include <cmath>
#include <random>

#include <Eigen/Core>
#include <doctest/doctest.h>

#include "holdfast/models/koch2017.hpp"

namespace {

using holdfast::models::Koch2017;
using holdfast::models::Koch2017Perturbation;
using State = Koch2017::State<double>;
using Input = Koch2017::Input<double>;
using Disturbance = Koch2017::Disturbance<double>;

struct Point {
  State x;
  Input thrust;
  Disturbance w;
};

// Seeded points in the operating regime: |velocities| ≤ 1, |angles| ≤ 1 rad, |F| ≤ 50 N, |w| ≤ 20.
std::array<Point, 50> Points() {
  std::mt19937_64 rng(2017);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::array<Point, 50> points{};
  for (Point& p : points) {
    for (int i = 0; i < 12; ++i) p.x(i) = unit(rng);
    for (int i = 0; i < 6; ++i) p.thrust(i) = 50.0 * unit(rng);
    for (int i = 0; i < 6; ++i) p.w(i) = 20.0 * unit(rng);
  }
  return points;
}

State Rate(const Koch2017& model, const Point& p) { return model.Derivative(p.x, p.thrust, p.w); }

TEST_CASE("models/koch2017 perturbation: the identity perturbation is the appendix bit for bit") {
  const Koch2017 nominal, identity{Koch2017Perturbation{}};
  for (const Point& p : Points()) CHECK(Rate(identity, p) == Rate(nominal, p));
  const std::array<double, 6> ones{1.0, 1.0, 1.0, 1.0, 1.0, 1.0};
  CHECK(Koch2017Perturbation::InertiaFactors(1.0, ones) == ones);
}

TEST_CASE("models/koch2017 perturbation: a uniform inertia factor s divides the force terms of every velocity row by s") {
  // Without angular rates the Coriolis terms (ratios M_jj/M_ii of accelerations, unchanged by a
  // common factor) vanish and every remaining term is a generalised force over M_ii. The
  // kinematic rows do not involve the inertia.
  Koch2017Perturbation p;
  p.inertia = {1.25, 1.25, 1.25, 1.25, 1.25, 1.25};
  const Koch2017 nominal, heavy{p};
  for (Point point : Points()) {
    point.x.segment<3>(Koch2017::kRollRate).setZero();
    const State a = Rate(nominal, point), b = Rate(heavy, point);
    for (int i = 0; i < 6; ++i) CHECK(b(i) == doctest::Approx(a(i) / 1.25).epsilon(1e-13).scale(1e-12));
    CHECK(b.tail<6>() == a.tail<6>());
  }
}

TEST_CASE("models/koch2017 perturbation: damping, buoyancy, righting and Coriolis factors act on their own terms") {
  const Point point = Points()[7];
  const double u = point.x(Koch2017::kSurge), q = point.x(Koch2017::kPitchRate), w = point.x(Koch2017::kHeave);
  const Koch2017 nominal;
  {
    Koch2017Perturbation p;
    p.damping[0] = 1.5;  // surge damping 9.1e-3·u·(28.3|u| + 15), half again
    const double change = Rate(Koch2017{p}, point)(Koch2017::kSurge) - Rate(nominal, point)(Koch2017::kSurge);
    CHECK(change == doctest::Approx(-0.5 * 9.1e-3 * u * (28.3 * std::abs(u) + 15.0)).epsilon(1e-12));
    State others = Rate(Koch2017{p}, point);
    others(Koch2017::kSurge) = Rate(nominal, point)(Koch2017::kSurge);
    CHECK(others == Rate(nominal, point));
  }
  {
    // Net buoyancy −10 %: the heave thrust that holds depth at rest drops by 10 %:
    // 3.4e-3·(F5 + F6) = 0.2·0.9  →  F5 = F6 = 0.9·0.2/(2·3.4e-3).
    Koch2017Perturbation p;
    p.buoyancy = 0.9;
    Input thrust = Input::Zero();
    thrust(4) = thrust(5) = 0.9 * 0.2 / (2.0 * 3.4e-3);
    const State rest = Koch2017{p}.Derivative(State::Zero().eval(), thrust, Disturbance::Zero().eval());
    CHECK(std::abs(rest(Koch2017::kHeave)) < 1e-15);
    CHECK(std::abs(rest(Koch2017::kPitchRate)) < 1e-15);
  }
  {
    // Righting moment +10 %: ∂q̇/∂θ at rest = −0.53·1.1 (central difference, exact for sin to O(h²)).
    Koch2017Perturbation p;
    p.righting = 1.1;
    const double h = 1e-6;
    State plus = State::Zero(), minus = State::Zero();
    plus(Koch2017::kPitch) = h;
    minus(Koch2017::kPitch) = -h;
    const Koch2017 model{p};
    const double slope = (model.Derivative(plus, Input::Zero().eval(), Disturbance::Zero().eval())(Koch2017::kPitchRate) -
                          model.Derivative(minus, Input::Zero().eval(), Disturbance::Zero().eval())(Koch2017::kPitchRate)) /
                         (2.0 * h);
    CHECK(slope == doctest::Approx(-0.53 * 1.1).epsilon(1e-8));
  }
  {
    // Heave inertia +20 % only: the surge row's Coriolis term −(M33/M11)·q·w = −2.6·q·w grows by 20 %,
    // and nothing else in the surge row changes.
    Koch2017Perturbation p;
    p.inertia[2] = 1.2;
    const double change = Rate(Koch2017{p}, point)(Koch2017::kSurge) - Rate(nominal, point)(Koch2017::kSurge);
    CHECK(change == doctest::Approx(-0.2 * 2.6 * q * w).epsilon(1e-12));
  }
}

TEST_CASE("models/koch2017 perturbation: inertia factors split rigid-body mass from added mass") {
  const std::array<double, 6> added_unchanged{1.0, 1.0, 1.0, 1.0, 1.0, 1.0};
  const std::array<double, 6> k = Koch2017Perturbation::InertiaFactors(1.2, added_unchanged);
  CHECK(k[0] == doctest::Approx(0.91 * 1.2 + 0.09));   // m = 100 kg of M11 = 109.9 kg
  CHECK(k[1] == doctest::Approx(0.34 * 1.2 + 0.66));   // m = 100 kg of M22 = 294.1 kg
  CHECK(k[3] == doctest::Approx(1.2));                 // roll: no added inertia (A4 = 0)
  CHECK(k[4] == doctest::Approx(19.3 / 39.2 * 1.2 + 19.9 / 39.2));
  const std::array<double, 6> added_up{1.2, 1.2, 1.2, 1.2, 1.2, 1.2};
  const std::array<double, 6> k_added = Koch2017Perturbation::InertiaFactors(1.0, added_up);
  CHECK(k_added[3] == doctest::Approx(1.0));
  CHECK(k_added[2] == doctest::Approx(0.34 + 0.66 * 1.2));
}

}  // namespace
