#pragma once
// Seeded random strictly convex box QPs with an exactly known solution, for the runtime tests.
// Construction (independent of the solver): pick H = Q diag(λ) Qᵀ with log-spaced eigenvalues
// (cond(H) = `condition`), pick U* with `num_active` components on a bound and the others
// strictly inside, pick multipliers of the right sign on the active components, and set
// f = g − H U* with g = those multipliers (0 on the free components). Then U* satisfies the KKT
// conditions exactly (f is formed in long double), so it is the unique optimum.

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/QR>

#include "holdfast/runtime/box_qp.hpp"

namespace holdfast::test {

template <int Nz>
struct RandomBoxQp {
  using Vector = Eigen::Matrix<double, Nz, 1>;
  using Matrix = Eigen::MatrixXd;  // Nz × Nz, on the heap: fixed-size matrices would hit Eigen's stack limit at large Nz
  Matrix hessian, inverse_hessian;
  Vector linear, lower, upper, solution;
  double min_eigenvalue = 0, max_eigenvalue = 0;
  double hessian_norm = 0;  // max_i Σ_j |H_ij|, rounded up by a relative 1e-12

  runtime::BoxQpData<double, Nz> Data() const {
    return runtime::MakeBoxQpData<double, Nz>(hessian.data(), inverse_hessian.data(),
                                              min_eigenvalue * (1 - 1e-9), max_eigenvalue * (1 + 1e-9),
                                              hessian_norm);
  }
};

template <int Nz>
std::unique_ptr<RandomBoxQp<Nz>> MakeRandomBoxQp(std::mt19937& rng, double condition, int num_active) {
  using LongVector = Eigen::Matrix<long double, Nz, 1>;
  using LongMatrix = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  auto qp = std::make_unique<RandomBoxQp<Nz>>();

  Eigen::MatrixXd gaussian(Nz, Nz);
  for (int j = 0; j < Nz; ++j)
    for (int i = 0; i < Nz; ++i) gaussian(i, j) = normal(rng);
  const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(gaussian).householderQ();
  Eigen::Matrix<long double, Nz, 1> eigenvalues;
  for (int i = 0; i < Nz; ++i) {
    const double t = Nz > 1 ? double(i) / double(Nz - 1) : 0.0;
    eigenvalues(i) = std::pow(condition, -t);  // from 1 down to 1/condition
  }
  const LongMatrix ql = q.template cast<long double>();
  const LongMatrix h = ql * eigenvalues.asDiagonal() * ql.transpose();
  const LongMatrix hinv = ql * eigenvalues.cwiseInverse().asDiagonal() * ql.transpose();
  qp->hessian = (0.5L * (h + h.transpose())).template cast<double>();
  qp->inverse_hessian = (0.5L * (hinv + hinv.transpose())).template cast<double>();
  qp->max_eigenvalue = 1.0;
  qp->hessian_norm = qp->hessian.cwiseAbs().rowwise().sum().maxCoeff() * (1 + 1e-12);
  qp->min_eigenvalue = 1.0 / condition;

  // Bounds: lb ∈ [−2, −0.5], ub ∈ [0.5, 2]; free components strictly inside (10 % margin).
  std::vector<int> order(Nz);
  for (int i = 0; i < Nz; ++i) order[static_cast<std::size_t>(i)] = i;
  std::shuffle(order.begin(), order.end(), rng);
  LongVector u, g;
  for (int i = 0; i < Nz; ++i) {
    qp->lower(i) = -0.5 - 1.5 * uniform(rng);
    qp->upper(i) = 0.5 + 1.5 * uniform(rng);
    u(i) = qp->lower(i) + (0.1 + 0.8 * uniform(rng)) * (qp->upper(i) - qp->lower(i));
    g(i) = 0;
  }
  for (int k = 0; k < num_active; ++k) {
    const int i = order[static_cast<std::size_t>(k)];
    const double multiplier = (0.1 + uniform(rng)) / condition;  // scaled like the small eigenvalues
    if (uniform(rng) < 0.5) {
      u(i) = qp->lower(i);
      g(i) = multiplier;   // at lb: g ≥ 0
    } else {
      u(i) = qp->upper(i);
      g(i) = -multiplier;  // at ub: g ≤ 0
    }
  }
  qp->solution = u.template cast<double>();
  // f = g − H U*, using the rounded H so that U* is the optimum of the stored problem.
  const LongVector f = g - qp->hessian.template cast<long double>() * qp->solution.template cast<long double>();
  qp->linear = f.template cast<double>();
  return qp;
}

}  // namespace holdfast::test
