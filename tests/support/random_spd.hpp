#pragma once
// A random symmetric positive definite test matrix with a chosen condition number: a random
// orthogonal Q (Householder QR of a Gaussian matrix) times eigenvalues spaced geometrically from 1
// to `condition`, symmetrised exactly.
#include <cmath>
#include <random>

#include <Eigen/Core>
#include <Eigen/QR>

namespace holdfast::testing {

inline Eigen::MatrixXd RandomSpd(std::mt19937& rng, int n, double condition) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd q(n, n);
  for (int i = 0; i < n * n; ++i) q.data()[i] = normal(rng);
  const Eigen::MatrixXd orthogonal = q.householderQr().householderQ();
  Eigen::VectorXd eigenvalues(n);
  for (int i = 0; i < n; ++i) eigenvalues(i) = std::pow(condition, n > 1 ? static_cast<double>(i) / (n - 1) : 0.0);
  const Eigen::MatrixXd h = orthogonal * eigenvalues.asDiagonal() * orthogonal.transpose();
  return 0.5 * (h + h.transpose());
}

}  // namespace holdfast::testing
