#pragma once
/// @file
/// Exact zero-order-hold discretisation (Appendix B.2, with the affine term):
///
///   exp(Ts·[[Ac Bc Wc c], [0 0 0 0]]) = [[A B W d], [0 I 0 0 …]]
///
/// so that δx[k+1] = A δx[k] + B δu[k] + W δw[k] + d for inputs and disturbances held over Ts.

#include <Eigen/Core>

#include "holdfast/gen/model_adapter.hpp"

namespace holdfast::gen {

struct DiscreteModel {
  Eigen::MatrixXd state;        ///< A = e^{Ac Ts}
  Eigen::MatrixXd input;        ///< B = ∫₀^Ts e^{Ac s} ds · Bc
  Eigen::MatrixXd disturbance;  ///< W = ∫₀^Ts e^{Ac s} ds · Wc
  Eigen::VectorXd affine;       ///< d = ∫₀^Ts e^{Ac s} ds · c
  double sample_time = 0.0;
};

DiscreteModel DiscretizeZeroOrderHold(const Linearization& lin, double sample_time);

}  // namespace holdfast::gen
