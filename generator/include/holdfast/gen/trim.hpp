#pragma once
/// @file
/// Trim: the equilibrium input at an operating point.
///
///   F_trim = argmin ½‖F‖²  s.t.  f_ν(x_p, F, 0) = 0,  lower ≤ F ≤ upper
///
/// where f_ν are the model's velocity rows (ModelAdapter::velocity_state). Existence is
/// decided first by the bounded least squares min ‖f_ν(x_p, F, 0)‖² (NLopt); among the
/// equilibria the minimum-norm thrust is taken (NLopt SLSQP), then polished by Gauss–Newton
/// steps to machine precision.

#include <Eigen/Core>

#include "holdfast/gen/model_adapter.hpp"

namespace holdfast::gen {

struct Trim {
  Eigen::VectorXd input;   ///< F_trim [input units]
  double residual = 0.0;   ///< ‖f_ν(x_p, F_trim, 0)‖∞ after polishing
};

/// Largest ‖f_ν‖∞ accepted as an equilibrium.
inline constexpr double kTrimTolerance = 1e-12;

/// Throws std::invalid_argument when no input within the bounds makes x_p an equilibrium.
Trim FindTrim(const ModelAdapter& model, const Eigen::VectorXd& operating_state, const Eigen::VectorXd& lower,
              const Eigen::VectorXd& upper);

}  // namespace holdfast::gen
