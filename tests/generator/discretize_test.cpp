#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>

#include "holdfast/gen/discretize.hpp"
#include "holdfast/gen/model_adapter.hpp"

namespace holdfast::gen {
namespace {

// Integrates the continuous affine system with constant u, w by fine RK4.
Eigen::VectorXd IntegrateLinear(const Linearization& lin, const Eigen::VectorXd& x0, const Eigen::VectorXd& u,
                                const Eigen::VectorXd& w, double duration, int steps) {
  const double h = duration / steps;
  const Eigen::VectorXd forcing = lin.input * u + lin.disturbance * w + lin.affine;
  auto f = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return lin.state * x + forcing; };
  Eigen::VectorXd x = x0;
  for (int k = 0; k < steps; ++k) {
    const Eigen::VectorXd k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
    x += (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return x;
}

TEST_CASE("DiscretizeZeroOrderHold: one sample equals fine RK4 integration of the continuous linear system") {
  const ModelAdapter model = FindModel("koch2017");
  Eigen::VectorXd xp(12), up(6);
  xp << 0.4, 0.1, -0.05, 0.02, 0.03, -0.04, 1.0, 2.0, 3.0, 0.1, 0.2, 0.3;  // non-equilibrium: c ≠ 0
  up << 5.0, 5.0, 0.0, 0.0, 29.0, 30.0;
  const Linearization lin = model.linearize(xp, up, Eigen::VectorXd::Zero(6));
  REQUIRE(lin.affine.norm() > 0.1);
  const DiscreteModel d = DiscretizeZeroOrderHold(lin, 0.2);
  Eigen::VectorXd x0(12), u(6), w(6);
  x0 << 0.1, -0.1, 0.05, 0.01, -0.02, 0.03, 0.5, -0.5, 0.2, 0.05, -0.05, 0.1;
  u << 3.0, -2.0, 10.0, -10.0, 4.0, -4.0;
  w << 2.0, 0.0, -1.0, 0.5, 20.0, -3.0;
  const Eigen::VectorXd exact = d.state * x0 + d.input * u + d.disturbance * w + d.affine;
  // RK4 with h = 1e-4 s: global error O(h⁴ ‖Ac‖⁵ Ts) ≈ 1e-16·…, far below 1e-12.
  const Eigen::VectorXd numeric = IntegrateLinear(lin, x0, u, w, 0.2, 2000);
  CHECK((exact - numeric).cwiseAbs().maxCoeff() < 1e-12 * (1.0 + numeric.cwiseAbs().maxCoeff()));
}

TEST_CASE("DiscretizeZeroOrderHold: the double integrator has its closed form") {
  Linearization lin{Eigen::MatrixXd(2, 2), Eigen::MatrixXd(2, 1), Eigen::MatrixXd(2, 1), Eigen::VectorXd(2)};
  lin.state << 0, 1, 0, 0;
  lin.input << 0, 1;
  lin.disturbance << 0, 2;
  lin.affine << 0, 3;
  const double T = 0.7;
  const DiscreteModel d = DiscretizeZeroOrderHold(lin, T);
  CHECK(d.state(0, 1) == doctest::Approx(T).epsilon(1e-15));
  CHECK(d.input(0, 0) == doctest::Approx(T * T / 2).epsilon(1e-15));
  CHECK(d.input(1, 0) == doctest::Approx(T).epsilon(1e-15));
  CHECK(d.disturbance(0, 0) == doctest::Approx(T * T).epsilon(1e-15));
  CHECK(d.affine(0) == doctest::Approx(1.5 * T * T).epsilon(1e-15));
  CHECK(d.affine(1) == doctest::Approx(3 * T).epsilon(1e-15));
}

}  // namespace
}  // namespace holdfast::gen
