#include "holdfast/gen/estimator_design.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <fmt/format.h>

namespace holdfast::gen {
namespace {

/// The reading noise of docs/spec.md ([estimator]) for a state of this unit: a BlueROV2-class
/// navigation suite (position 2 cm, attitude 0.5°, DVL 0.02 m/s, gyro 0.002 rad/s); 0 for a
/// state no sensor reads (delivered thrust).
double ReferenceReadingStd(const std::string& unit) {
  if (unit == "m") return 0.02;
  if (unit == "rad") return 0.5 * 3.14159265358979323846 / 180.0;
  if (unit == "m/s") return 0.02;
  if (unit == "rad/s") return 0.002;
  return 0.0;
}

}  // namespace

EstimatorDesign DesignEstimator(const ControllerSpec& spec, const DiscreteModel& discrete, int num_vehicle_states,
                                const std::vector<Signal>& states, const OffsetFreeDesign* offset_free) {
  if (!spec.estimator) throw std::invalid_argument("DesignEstimator(): the spec has no [estimator] table. Fix: add one");
  if (spec.offset_free != (offset_free != nullptr)) {
    throw std::invalid_argument("DesignEstimator(): an offset-free spec needs its observer design (and only it). Fix: pass DesignOffsetFree()'s result");
  }
  const int ns = static_cast<int>(discrete.state.rows());
  const int nd = offset_free != nullptr ? static_cast<int>(offset_free->channels.size()) : 0;
  const int nx = ns + nd;
  const int nu = static_cast<int>(discrete.input.cols());
  EstimatorDesign d;
  // [δx; d]: the disturbance states are a random walk entering through W_d.
  d.state = Eigen::MatrixXd::Identity(nx, nx);
  d.state.topLeftCorner(ns, ns) = discrete.state;
  if (nd > 0) d.state.topRightCorner(ns, nd) = offset_free->disturbance_input;
  d.input = Eigen::MatrixXd::Zero(nx, nu);
  d.input.topRows(ns) = discrete.input;
  d.preview = Eigen::MatrixXd::Zero(nx, static_cast<int>(spec.previewed_channels.size()));
  for (size_t c = 0; c < spec.previewed_channels.size(); ++c) {
    d.preview.col(static_cast<int>(c)).head(ns) = discrete.disturbance.col(spec.previewed_channels[c]);
  }
  d.affine = Eigen::VectorXd::Zero(nx);
  d.affine.head(ns) = discrete.affine;
  const Eigen::VectorXd wrench_variance = spec.estimator_wrench_noise.array().square();
  d.process_noise = Eigen::MatrixXd::Zero(nx, nx);
  d.process_noise.topLeftCorner(ns, ns) = discrete.disturbance * wrench_variance.asDiagonal() * discrete.disturbance.transpose();
  d.process_noise.topLeftCorner(ns, ns).diagonal() += spec.estimator_state_noise.array().square().matrix();
  if (nd > 0) d.process_noise.bottomRightCorner(nd, nd).diagonal() = spec.disturbance_noise;
  d.process_noise = (0.5 * (d.process_noise + d.process_noise.transpose())).eval();
  d.initial_variance = Eigen::VectorXd::Zero(nx);
  d.initial_variance.head(ns) = spec.estimator_initial_std.array().square();
  // A disturbance state starts as uncertain as 100 samples of its random walk (σ 10 N for the
  // default disturbance_noise = 1 N²): the first readings, not the prior, set it.
  if (nd > 0) d.initial_variance.tail(nd) = 100.0 * spec.disturbance_noise;

  // The steady state of the filter's Riccati recursion with every vehicle state read once per
  // sample at the reference noise: P⁻ ← A P Aᵀ + Q, P ← P⁻ − P⁻Cᵀ(C P⁻Cᵀ + R)⁻¹ C P⁻.
  std::vector<int> read;
  for (int i = 0; i < num_vehicle_states; ++i) {
    if (ReferenceReadingStd(states[static_cast<size_t>(i)].unit) > 0.0) read.push_back(i);
  }
  const int m = static_cast<int>(read.size());
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(m, nx);
  Eigen::VectorXd r(m);
  for (int k = 0; k < m; ++k) {
    c(k, read[static_cast<size_t>(k)]) = 1.0;
    r(k) = std::pow(ReferenceReadingStd(states[static_cast<size_t>(read[static_cast<size_t>(k)])].unit), 2);
  }
  Eigen::MatrixXd p = d.initial_variance.asDiagonal();
  for (int iteration = 0; iteration < 20000; ++iteration) {
    const Eigen::MatrixXd prior = d.state * p * d.state.transpose() + d.process_noise;
    const Eigen::MatrixXd s = c * prior * c.transpose() + Eigen::MatrixXd(r.asDiagonal());
    Eigen::MatrixXd next = prior - prior * c.transpose() * s.llt().solve(c * prior);
    next = (0.5 * (next + next.transpose())).eval();
    const double change = (next - p).cwiseAbs().maxCoeff();
    p = next;
    if (change <= 1e-14 * p.cwiseAbs().maxCoeff()) break;
  }
  d.reference_posterior_std = p.diagonal().cwiseMax(0.0).cwiseSqrt();
  if (!d.reference_posterior_std.allFinite()) {
    throw std::invalid_argument(fmt::format("{}: [estimator]: the filter's covariance does not settle with every vehicle state "
                                            "read. Fix: check the model (it must be finite) and keep the noise values finite",
                                            spec.source_path));
  }
  return d;
}

}  // namespace holdfast::gen
