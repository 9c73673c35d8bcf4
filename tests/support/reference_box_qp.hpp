#pragma once
// An independent reference for box QPs, for the tests only: a primal active-set method in long
// double (a different algorithm and a wider arithmetic than the onboard dual active set),
//
//   min ½ UᵀHU + fᵀU  s.t.  lb ≤ U ≤ ub,
//
// with H and the bounds taken exactly (doubles are exact in long double) and f given in long
// double, so that a test can form f = F z + f0 of a generated controller without the rounding
// the controller itself commits. From a feasible start (the projection of a guess) it solves
// the equality QP of the working set (LLT of H_FF), moves to it or to the first bound in the way
// (which joins the set), and at a stationary point drops the bound whose multiplier has the
// wrong sign, until the KKT conditions hold to long double rounding. Finite: the objective
// decreases strictly between the drops, so no working set repeats.
#include <stdexcept>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace holdfast::testing {

using LongVector = Eigen::Matrix<long double, Eigen::Dynamic, 1>;
using LongMatrix = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;

/// The exact optimum (to long double rounding) of the box QP; `guess` only picks the start.
inline LongVector ReferenceBoxQp(const Eigen::MatrixXd& hessian, const LongVector& linear, const Eigen::VectorXd& lower,
                                 const Eigen::VectorXd& upper, const Eigen::VectorXd& guess) {
  const int n = static_cast<int>(linear.size());
  const LongMatrix h = hessian.cast<long double>();
  const LongVector lb = lower.cast<long double>(), ub = upper.cast<long double>();
  LongVector x = guess.cast<long double>().cwiseMax(lb).cwiseMin(ub);
  // -1 at lb, +1 at ub, 0 free (a fixed variable, lb = ub, stays at lb).
  std::vector<int> side(static_cast<size_t>(n), 0);
  for (int i = 0; i < n; ++i) side[static_cast<size_t>(i)] = x(i) <= lb(i) ? -1 : (x(i) >= ub(i) ? 1 : 0);
  for (int iteration = 0; iteration < 50 * n; ++iteration) {
    std::vector<int> free;
    for (int i = 0; i < n; ++i) {
      if (side[static_cast<size_t>(i)] == 0) free.push_back(i);
    }
    const int m = static_cast<int>(free.size());
    LongVector g = h * x + linear;
    // Newton step on the free variables: H_FF p_F = −g_F.
    LongVector p = LongVector::Zero(n);
    if (m > 0) {
      LongMatrix hff(m, m);
      LongVector rhs(m);
      for (int a = 0; a < m; ++a) {
        rhs(a) = -g(free[static_cast<size_t>(a)]);
        for (int b = 0; b < m; ++b) hff(a, b) = h(free[static_cast<size_t>(a)], free[static_cast<size_t>(b)]);
      }
      const LongVector step = Eigen::LLT<LongMatrix>(hff).solve(rhs);
      for (int a = 0; a < m; ++a) p(free[static_cast<size_t>(a)]) = step(a);
    }
    const long double scale = 1.0L + x.cwiseAbs().maxCoeff();
    // A full Newton step leaves a remainder of about cond(H)·ε_long·|x| ≈ 1e-15·|x|: stationary below 1e-14.
    if (p.cwiseAbs().maxCoeff() > 1e-14L * scale) {
      long double alpha = 1.0L;
      int blocking = -1;
      for (int i : free) {
        if (p(i) < 0 && lb(i) - x(i) > alpha * p(i)) {
          alpha = (lb(i) - x(i)) / p(i);
          blocking = i;
        } else if (p(i) > 0 && ub(i) - x(i) < alpha * p(i)) {
          alpha = (ub(i) - x(i)) / p(i);
          blocking = i;
        }
      }
      x += alpha * p;
      if (blocking >= 0) {
        side[static_cast<size_t>(blocking)] = p(blocking) < 0 ? -1 : 1;
        x(blocking) = p(blocking) < 0 ? lb(blocking) : ub(blocking);
      }
      x = x.cwiseMax(lb).cwiseMin(ub);
      if (blocking >= 0) continue;
      // A full Newton step: x minimises the QP on this face up to rounding (cond(H)·ε_long·|x|,
      // above the test's 1e-14 for cond(H) > 1e5: another step would not get below it).
      g = h * x + linear;
    }
    // Stationary on the face: drop the most wrong-signed multiplier (g ≥ 0 at lb, ≤ 0 at ub).
    int worst = -1;
    long double worst_value = 0.0L;
    const long double g_scale = 1e-16L * (1.0L + g.cwiseAbs().maxCoeff());
    for (int i = 0; i < n; ++i) {
      const int s = side[static_cast<size_t>(i)];
      if (s == 0 || !(lb(i) < ub(i))) continue;
      const long double violation = s < 0 ? -g(i) : g(i);
      if (violation > worst_value && violation > g_scale) {
        worst_value = violation;
        worst = i;
      }
    }
    if (worst < 0) return x;
    side[static_cast<size_t>(worst)] = 0;
  }
  throw std::runtime_error("ReferenceBoxQp(): no convergence (degenerate problem?)");
}

}  // namespace holdfast::testing
