#pragma once
// Rounding of the solver's offline numbers into the controller's scalar (private to generator/src):
// bounds outwards, matrices to nearest. Shared by solver_constants.cpp and box_qp_offline.cpp.

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>

namespace holdfast::gen {

/// The largest value of the scalar that is ≤ v (float: round down; double: v itself).
inline double RoundDownTo(double v, bool is_float) {
  if (!is_float) return v;
  float f = static_cast<float>(v);
  if (static_cast<double>(f) > v) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return static_cast<double>(f);
}

/// The smallest value of the scalar that is ≥ v.
inline double RoundUpTo(double v, bool is_float) {
  if (!is_float) return v;
  float f = static_cast<float>(v);
  if (static_cast<double>(f) < v) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return static_cast<double>(f);
}

/// m rounded to nearest in the scalar (unchanged in double).
inline Eigen::MatrixXd StoredInScalar(const Eigen::MatrixXd& m, bool is_float) {
  return is_float ? Eigen::MatrixXd(m.cast<float>().cast<double>()) : m;
}

/// An upper bound on max_i Σ_j |m_ij| representable in the scalar: long-double sums, rounded up.
inline double RowSumNormUpTo(const Eigen::MatrixXd& m, bool is_float) {
  long double largest = 0.0L;
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    long double sum = 0.0L;
    for (Eigen::Index j = 0; j < m.cols(); ++j) sum += std::fabs(static_cast<long double>(m(i, j)));
    largest = std::max(largest, sum);
  }
  double norm = static_cast<double>(largest);
  if (static_cast<long double>(norm) < largest) norm = std::nextafter(norm, std::numeric_limits<double>::infinity());
  return RoundUpTo(norm, is_float);
}

}  // namespace holdfast::gen
