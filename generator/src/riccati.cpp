#include "holdfast/gen/riccati.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <fmt/format.h>

namespace holdfast::gen {

int FindUnstabilisableMode(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, std::complex<double>* eigenvalue,
                           int* dominant_state) {
  const Eigen::Index n = A.rows();
  Eigen::EigenSolver<Eigen::MatrixXd> eig(A);
  const double scale = std::max(1.0, A.cwiseAbs().maxCoeff()) + B.cwiseAbs().maxCoeff();
  for (Eigen::Index k = 0; k < n; ++k) {
    const std::complex<double> lambda = eig.eigenvalues()(k);
    if (std::abs(lambda) < 1.0 - 1e-9) continue;
    // PBH: rank [A − λI, B] < n means the mode is unreachable.
    Eigen::MatrixXcd pbh(n, n + B.cols());
    pbh.leftCols(n) = A.cast<std::complex<double>>() - lambda * Eigen::MatrixXcd::Identity(n, n);
    pbh.rightCols(B.cols()) = B.cast<std::complex<double>>();
    const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(pbh, Eigen::ComputeFullU);
    if (svd.singularValues()(n - 1) <= 1e-9 * scale) {
      if (eigenvalue) *eigenvalue = lambda;
      if (dominant_state) {
        // The left singular vector z with zᴴ[A − λI, B] = 0 is the unreachable direction.
        Eigen::Index index = 0;
        svd.matrixU().col(n - 1).cwiseAbs().maxCoeff(&index);
        *dominant_state = static_cast<int>(index);
      }
      return static_cast<int>(k);
    }
  }
  return -1;
}

Eigen::MatrixXd RiccatiResidual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                                const Eigen::MatrixXd& R, const Eigen::MatrixXd& P) {
  const Eigen::MatrixXd BtPA = B.transpose() * P * A;
  const Eigen::MatrixXd S = R + B.transpose() * P * B;
  return A.transpose() * P * A - P - BtPA.transpose() * S.ldlt().solve(BtPA) + Q;
}

RiccatiSolution SolveDiscreteRiccati(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                                     const Eigen::MatrixXd& R) {
  const Eigen::Index n = A.rows();
  Eigen::LLT<Eigen::MatrixXd> r_llt(R);
  if (r_llt.info() != Eigen::Success) {
    throw std::invalid_argument("SolveDiscreteRiccati(): R is not symmetric positive definite. Fix: give every input a "
                                "positive weight in [weights].input");
  }
  std::complex<double> lambda;
  int state = -1;
  if (FindUnstabilisableMode(A, B, &lambda, &state) >= 0) {
    throw std::invalid_argument(fmt::format(
        "SolveDiscreteRiccati(): (A, B) is not stabilisable: the mode with eigenvalue {:.6g}{:+.6g}i (mostly state {}) "
        "cannot be influenced by the inputs, so no infinite-horizon cost exists. Fix: use terminal = \"Q\" or a terminal "
        "matrix instead of \"dare\", or enable an actuator that reaches that mode",
        lambda.real(), lambda.imag(), state));
  }
  // Structure-preserving doubling (Chu, Fan, Lin 2005): quadratic convergence of H_k → P.
  Eigen::MatrixXd Ak = A;
  Eigen::MatrixXd Gk = B * r_llt.solve(B.transpose());
  Eigen::MatrixXd Hk = Q;
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  for (int iteration = 0; iteration < 100; ++iteration) {
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(I + Gk * Hk);
    const Eigen::MatrixXd inv_A = lu.solve(Ak);
    const Eigen::MatrixXd inv_G = lu.solve(Gk);
    const Eigen::MatrixXd H_next = Hk + Ak.transpose() * Hk * inv_A;
    Gk = Gk + Ak * inv_G * Ak.transpose();
    Ak = Ak * inv_A;
    const double change = (H_next - Hk).norm() / std::max(1e-300, H_next.norm());
    Hk = 0.5 * (H_next + H_next.transpose());
    Gk = 0.5 * (Gk + Gk.transpose());
    if (change < 1e-15) break;
  }
  RiccatiSolution solution;
  solution.cost = Hk;
  const Eigen::MatrixXd S = R + B.transpose() * Hk * B;
  solution.gain = -S.ldlt().solve(B.transpose() * Hk * A);
  solution.relative_residual = RiccatiResidual(A, B, Q, R, Hk).norm() / std::max(1e-300, Hk.norm());
  if (!solution.cost.allFinite() || !(solution.relative_residual < 1e-10)) {
    throw std::runtime_error(fmt::format("SolveDiscreteRiccati(): the doubling iteration did not converge (relative "
                                         "residual {:.3g}). Fix: check that (Q, A) is detectable (every unweighted mode "
                                         "of A must be stable), or use terminal = \"Q\"",
                                         solution.relative_residual));
  }
  return solution;
}

}  // namespace holdfast::gen
