#include <doctest/doctest.h>

#include <cmath>

#include "holdfast/gen/model_adapter.hpp"

namespace holdfast::gen {
namespace {

// Non-equilibrium points: every angle and velocity nonzero (φ, θ, ψ ≠ 0; ν ≠ 0).
std::vector<Eigen::VectorXd> TestStates() {
  std::vector<Eigen::VectorXd> states;
  Eigen::VectorXd x(12);
  x << 0.5, -0.2, 0.1, 0.05, -0.08, 0.12, 1.0, -2.0, 3.0, 0.2, -0.3, 0.7;
  states.push_back(x);
  x << -1.2, 0.3, -0.25, -0.3, 0.4, -0.5, 0.0, 0.0, 10.0, -0.6, 0.9, -2.5;
  states.push_back(x);
  x << 0.01, 0.02, -0.03, 0.001, 0.002, -0.003, 5.0, 5.0, 1.0, 1.0, 0.1, 3.0;
  states.push_back(x);
  return states;
}

TEST_CASE("Linearize: AD Jacobians of koch2017 match central finite differences at non-equilibrium states") {
  const ModelAdapter model = FindModel("koch2017");
  Eigen::VectorXd u(6), w(6);
  u << 10.0, -20.0, 5.0, 30.0, -40.0, 15.0;
  w << 1.0, -2.0, 3.0, -0.5, 2.0, -1.0;
  for (const Eigen::VectorXd& x : TestStates()) {
    const Linearization lin = model.linearize(x, u, w);
    CHECK((lin.affine - model.derivative(x, u, w)).cwiseAbs().maxCoeff() == 0.0);
    // Central differences with h = 1e-5: truncation O(h²·|f'''|) ≈ 1e-10 for these smooth terms
    // (|u|·u is C¹ only at 0, and no test velocity is near 0 within h), round-off
    // O(eps·|f|/h) ≈ 1e-10. 1e-7 absolute (plus relative) leaves a wide margin and still
    // catches any wrong entry, which would be off by order 1e-3 or more.
    const double h = 1e-5;
    auto check_column = [&](const Eigen::VectorXd& analytic, auto perturbed_derivative) {
      const Eigen::VectorXd numeric = (perturbed_derivative(h) - perturbed_derivative(-h)) / (2.0 * h);
      CHECK((analytic - numeric).cwiseAbs().maxCoeff() < 1e-7 * (1.0 + analytic.cwiseAbs().maxCoeff()));
    };
    for (int j = 0; j < 12; ++j) {
      CAPTURE(j);
      check_column(lin.state.col(j), [&](double d) { Eigen::VectorXd xp = x; xp(j) += d; return model.derivative(xp, u, w); });
    }
    for (int j = 0; j < 6; ++j) {
      CAPTURE(j);
      check_column(lin.input.col(j), [&](double d) { Eigen::VectorXd up = u; up(j) += d; return model.derivative(x, up, w); });
      check_column(lin.disturbance.col(j), [&](double d) { Eigen::VectorXd wp = w; wp(j) += d; return model.derivative(x, u, wp); });
    }
  }
}

TEST_CASE("Linearize: AD Jacobians of koch2017 match hand-derived entries") {
  const ModelAdapter model = FindModel("koch2017");
  const Eigen::VectorXd x = TestStates()[0];
  const Eigen::VectorXd u = Eigen::VectorXd::Zero(6), w = Eigen::VectorXd::Zero(6);
  const Linearization lin = model.linearize(x, u, w);
  const double surge = x(0), sway = x(1), heave = x(2), q = x(4), r = x(5);
  const double phi = x(9), theta = x(10), psi = x(11);
  // (A.2): ∂u̇/∂u = −9.1e-3 (2·28.3|u| + 15), ∂u̇/∂θ = 0.54 cos θ, ∂u̇/∂q = −2.6 w, ∂u̇/∂F1 = 9.1e-3.
  CHECK(lin.state(0, 0) == doctest::Approx(-9.1e-3 * (2 * 28.3 * std::abs(surge) + 15.0)).epsilon(1e-14));
  CHECK(lin.state(0, 10) == doctest::Approx(0.54 * std::cos(theta)).epsilon(1e-14));
  CHECK(lin.state(0, 4) == doctest::Approx(-2.6 * heave).epsilon(1e-14));
  CHECK(lin.input(0, 0) == doctest::Approx(9.1e-3).epsilon(1e-14));
  // (A.3): ∂v̇/∂v = −3.4e-3 (2·675|v| + 20); ∂v̇/∂r = −0.38 u.
  CHECK(lin.state(1, 1) == doctest::Approx(-3.4e-3 * (2 * 675.0 * std::abs(sway) + 20.0)).epsilon(1e-14));
  CHECK(lin.state(1, 5) == doctest::Approx(-0.38 * surge).epsilon(1e-14));
  // (A.6): ∂q̇/∂F5 = −0.01, ∂q̇/∂q = −0.017 (2·112.5|q| + 20).
  CHECK(lin.input(4, 4) == doctest::Approx(-0.01).epsilon(1e-14));
  CHECK(lin.state(4, 4) == doctest::Approx(-0.017 * (2 * 112.5 * std::abs(q) + 20.0)).epsilon(1e-14));
  // (A.8): ∂ẋ/∂u = cos ψ cos θ. (A.9) fixed: ∂ẏ/∂u = sin ψ cos θ. (A.13): ∂ψ̇/∂q = sin φ / cos θ,
  // ∂ψ̇/∂θ = (r cos φ + q sin φ) sin θ / cos² θ.
  CHECK(lin.state(6, 0) == doctest::Approx(std::cos(psi) * std::cos(theta)).epsilon(1e-14));
  CHECK(lin.state(7, 0) == doctest::Approx(std::sin(psi) * std::cos(theta)).epsilon(1e-14));
  CHECK(lin.state(11, 4) == doctest::Approx(std::sin(phi) / std::cos(theta)).epsilon(1e-14));
  CHECK(lin.state(11, 10) ==
        doctest::Approx((r * std::cos(phi) + q * std::sin(phi)) * std::sin(theta) / std::pow(std::cos(theta), 2)).epsilon(1e-13));
}

}  // namespace
}  // namespace holdfast::gen
