#pragma once
// An independent reference for QPs with general rows: a dense primal-dual interior-point method
// (Mehrotra predictor-corrector) for min ½xᵀHx + fᵀx s.t. A x ≤ b, host code for the tests only.
// A different algorithm from the solver under test (no active sets, no factor updates): it
// reaches the optimum from the interior, so agreement of the two is evidence for both.

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Core>
#include <Eigen/LU>

namespace holdfast::test {

struct InteriorPointResult {
  Eigen::VectorXd x, multipliers;
  int iterations = 0;
  bool converged = false;
};

/// Solves min ½xᵀHx + fᵀx s.t. A x ≤ b to a relative residual of 1e-12 (throws if the
/// iteration does not settle in 200 steps: an infeasible or badly scaled instance).
inline InteriorPointResult SolveInteriorPoint(const Eigen::MatrixXd& H, const Eigen::VectorXd& f, const Eigen::MatrixXd& A,
                                              const Eigen::VectorXd& b) {
  const int n = static_cast<int>(H.rows());
  const int m = static_cast<int>(A.rows());
  InteriorPointResult out;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd s = (b - A * x).cwiseMax(1.0);
  Eigen::VectorXd lambda = Eigen::VectorXd::Ones(m);
  const double scale = 1.0 + std::max(f.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff());
  for (int it = 0; it < 200; ++it) {
    const Eigen::VectorXd rd = H * x + f + A.transpose() * lambda;
    const Eigen::VectorXd rp = A * x + s - b;
    const double mu = s.dot(lambda) / m;
    if (rd.lpNorm<Eigen::Infinity>() <= 1e-12 * scale && rp.lpNorm<Eigen::Infinity>() <= 1e-12 * scale && mu <= 1e-14 * scale) {
      out.converged = true;
      out.iterations = it;
      break;
    }
    // The full Newton system of the perturbed KKT conditions, by LU with partial pivoting (no
    // reduction to H + AᵀS⁻¹ΛA, which loses definiteness in rounding as s → 0):
    //   [H 0 Aᵀ; A I 0; 0 Λ S] [Δx; Δs; Δλ] = −[rd; rp; rc].
    Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(n + 2 * m, n + 2 * m);
    kkt.topLeftCorner(n, n) = H;
    kkt.block(0, n + m, n, m) = A.transpose();
    kkt.block(n, 0, m, n) = A;
    kkt.block(n, n, m, m).setIdentity();
    kkt.block(n + m, n, m, m) = lambda.asDiagonal();
    kkt.block(n + m, n + m, m, m) = s.asDiagonal();
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(kkt);
    const auto direction = [&](const Eigen::VectorXd& rc, Eigen::VectorXd& dx, Eigen::VectorXd& dl, Eigen::VectorXd& ds) {
      Eigen::VectorXd rhs(n + 2 * m);
      rhs << -rd, -rp, -rc;
      const Eigen::VectorXd step = lu.solve(rhs);
      dx = step.head(n);
      ds = step.segment(n, m);
      dl = step.tail(m);
    };
    const auto step_to_boundary = [](const Eigen::VectorXd& v, const Eigen::VectorXd& dv) {
      double alpha = 1.0;
      for (int i = 0; i < v.size(); ++i) {
        if (dv(i) < 0) alpha = std::min(alpha, -v(i) / dv(i));
      }
      return alpha;
    };
    Eigen::VectorXd dx, dl, ds;
    direction(s.cwiseProduct(lambda), dx, dl, ds);  // affine scaling
    const double alpha_aff = std::min(step_to_boundary(s, ds), step_to_boundary(lambda, dl));
    const double mu_aff = (s + alpha_aff * ds).dot(lambda + alpha_aff * dl) / m;
    const double sigma = std::pow(mu_aff / mu, 3);
    const Eigen::VectorXd rc = s.cwiseProduct(lambda) + ds.cwiseProduct(dl) - Eigen::VectorXd::Constant(m, sigma * mu);
    direction(rc, dx, dl, ds);
    const double alpha = std::min(1.0, 0.995 * std::min(step_to_boundary(s, ds), step_to_boundary(lambda, dl)));
    x += alpha * dx;
    s += alpha * ds;
    lambda += alpha * dl;
    s = s.cwiseMax(std::numeric_limits<double>::min());
    lambda = lambda.cwiseMax(std::numeric_limits<double>::min());
  }
  if (!out.converged) throw std::runtime_error("SolveInteriorPoint: no convergence in 200 iterations");
  out.x = x;
  out.multipliers = lambda;
  return out;
}

}  // namespace holdfast::test
