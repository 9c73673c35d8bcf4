#include "holdfast/gen/discretize.hpp"

#include <stdexcept>

#include <fmt/format.h>
#include <unsupported/Eigen/MatrixFunctions>

namespace holdfast::gen {

DiscreteModel DiscretizeZeroOrderHold(const Linearization& lin, double sample_time) {
  if (!(sample_time > 0.0)) {
    throw std::invalid_argument(fmt::format("DiscretizeZeroOrderHold(): sample time must be positive, got {}. Fix: set "
                                            "[horizon].sample_time",
                                            sample_time));
  }
  const Eigen::Index n = lin.state.rows(), m = lin.input.cols(), p = lin.disturbance.cols();
  const Eigen::Index size = n + m + p + 1;
  Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(size, size);
  augmented.block(0, 0, n, n) = lin.state;
  augmented.block(0, n, n, m) = lin.input;
  augmented.block(0, n + m, n, p) = lin.disturbance;
  augmented.block(0, n + m + p, n, 1) = lin.affine;
  const Eigen::MatrixXd exponential = (augmented * sample_time).exp();
  if (!exponential.allFinite()) {
    throw std::runtime_error("DiscretizeZeroOrderHold(): the matrix exponential is not finite. Fix: check the "
                             "linearisation (the model's Jacobians) and the sample time");
  }
  return DiscreteModel{exponential.block(0, 0, n, n), exponential.block(0, n, n, m), exponential.block(0, n + m, n, p),
                       exponential.block(0, n + m + p, n, 1), sample_time};
}

}  // namespace holdfast::gen
