#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>

#include "holdfast/gen/generate.hpp"
#include "holdfast/gen/riccati.hpp"
#include "holdfast/gen/spec.hpp"

namespace holdfast::gen {
namespace {

TEST_CASE("SolveDiscreteRiccati: koch2017 DARE has a relative residual below 1e-10 and a stabilising gain") {
  const GeneratedController g = Generate(ParseSpecFile(HOLDFAST_SOURCE_DIR "/specs/koch2017.toml"));
  const auto& A = g.discrete.state;
  const auto& B = g.discrete.input;
  const auto& Q = g.spec.state_weight;
  const auto& R = g.spec.input_weight;
  const RiccatiSolution s = SolveDiscreteRiccati(A, B, Q, R);
  CHECK(s.relative_residual < 1e-10);
  CHECK(RiccatiResidual(A, B, Q, R, s.cost).norm() / s.cost.norm() < 1e-10);
  CHECK((s.cost - s.cost.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * s.cost.cwiseAbs().maxCoeff());
  CHECK(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(s.cost).eigenvalues().minCoeff() > -1e-9 * s.cost.norm());
  const Eigen::MatrixXd closed = A + B * s.gain;
  CHECK(Eigen::EigenSolver<Eigen::MatrixXd>(closed).eigenvalues().cwiseAbs().maxCoeff() < 1.0);
  // Eq. (3.14): Qt − (A + BK)ᵀ Qt (A + BK) = Q + KᵀRK.
  const Eigen::MatrixXd lyapunov = s.cost - closed.transpose() * s.cost * closed - Q - s.gain.transpose() * R * s.gain;
  CHECK(lyapunov.norm() / s.cost.norm() < 1e-9);
}

TEST_CASE("SolveDiscreteRiccati: a scalar DARE has its closed form") {
  // b = q = r = 1: p = a²p − a²p²/(1 + p) + 1  ⇔  p² = a²p + 1  ⇔  p = (a² + sqrt(a⁴ + 4)) / 2.
  Eigen::MatrixXd A(1, 1), B(1, 1), Q(1, 1), R(1, 1);
  A << 1.2;
  B << 1.0;
  Q << 1.0;
  R << 1.0;
  const double a2 = 1.44;
  const double p = (a2 + std::sqrt(a2 * a2 + 4.0)) / 2.0;
  CHECK(SolveDiscreteRiccati(A, B, Q, R).cost(0, 0) == doctest::Approx(p).epsilon(1e-14));
}

TEST_CASE("SolveDiscreteRiccati: an unstabilisable pair is an error that names the mode") {
  Eigen::MatrixXd A(2, 2), B(2, 1), Q = Eigen::MatrixXd::Identity(2, 2), R = Eigen::MatrixXd::Identity(1, 1);
  A << 1.0, 0.0, 0.0, 1.1;
  B << 1.0, 0.0;
  CHECK_THROWS_WITH_AS(SolveDiscreteRiccati(A, B, Q, R), doctest::Contains("not stabilisable: the mode with eigenvalue 1.1"),
                       std::invalid_argument);
}

}  // namespace
}  // namespace holdfast::gen
