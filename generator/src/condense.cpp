#include "holdfast/gen/condense.hpp"

#include <algorithm>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <fmt/format.h>

namespace holdfast::gen {

Eigen::VectorXd CondensedQp::LinearTerm(const Eigen::VectorXd& state_deviation, const Eigen::VectorXd& reference_deviation,
                                        const Eigen::VectorXd& preview_sequence) const {
  return state_map * state_deviation + reference_map * reference_deviation + preview_map * preview_sequence + constant_term;
}

int CondensedQp::BlockOf(int step) const {
  if (step < 0 || step >= horizon) {
    throw std::out_of_range(fmt::format("CondensedQp::BlockOf(): step {} is outside 0…{}", step, horizon - 1));
  }
  const auto after = std::upper_bound(block_start.begin(), block_start.end(), step);
  return static_cast<int>(after - block_start.begin()) - 1;
}

CondensedQp Condense(const DiscreteModel& model, const std::vector<int>& previewed, const Eigen::MatrixXd& state_weight,
                     const Eigen::MatrixXd& input_weight, const Eigen::MatrixXd& terminal_weight, int horizon,
                     const std::vector<int>& block_lengths) {
  if (horizon <= 0) {
    throw std::invalid_argument(fmt::format("Condense(): horizon must be positive, got {}. Fix: set [horizon].steps", horizon));
  }
  long block_sum = 0;
  for (int length : block_lengths) {
    if (length <= 0) {
      throw std::invalid_argument(fmt::format("Condense(): block length {} is not positive. Fix: [horizon].blocks of positive integers", length));
    }
    block_sum += length;
  }
  if (!block_lengths.empty() && block_sum != horizon) {
    throw std::invalid_argument(fmt::format("Condense(): the block lengths sum to {}, not to the horizon {}. Fix: make "
                                            "[horizon].blocks sum to [horizon].steps", block_sum, horizon));
  }
  const int nx = static_cast<int>(model.state.rows());
  const int nu = static_cast<int>(model.input.cols());
  const int np = static_cast<int>(previewed.size());
  const int N = horizon;
  Eigen::MatrixXd Wp(nx, np);
  for (int c = 0; c < np; ++c) Wp.col(c) = model.disturbance.col(previewed[static_cast<size_t>(c)]);

  CondensedQp qp;
  qp.horizon = N;
  qp.num_states = nx;
  qp.num_inputs = nu;
  qp.num_previewed = np;
  // Without blocking every step is a block of one.
  const std::vector<int> lengths = block_lengths.empty() ? std::vector<int>(static_cast<size_t>(N), 1) : block_lengths;
  qp.num_blocks = static_cast<int>(lengths.size());
  // block_of[j]: the block of step j.
  std::vector<int> block_of(static_cast<size_t>(N));
  for (int b = 0, j = 0; b < qp.num_blocks; ++b) {
    qp.block_start.push_back(j);
    for (int k = 0; k < lengths[static_cast<size_t>(b)]; ++k) block_of[static_cast<size_t>(j++)] = b;
  }
  const int B = qp.num_blocks;
  qp.terminal_weight = terminal_weight;
  qp.prediction_state = Eigen::MatrixXd::Zero(N * nx, nx);
  qp.prediction_input = Eigen::MatrixXd::Zero(N * nx, B * nu);
  qp.prediction_disturbance = Eigen::MatrixXd::Zero(N * nx, N * np);
  qp.prediction_affine = Eigen::VectorXd::Zero(N * nx);

  // powers[j] = A^j, j = 0…N.
  std::vector<Eigen::MatrixXd> powers{Eigen::MatrixXd::Identity(nx, nx)};
  for (int j = 1; j <= N; ++j) powers.push_back(model.state * powers.back());
  for (int j = 1; j <= N; ++j) {
    const int row = (j - 1) * nx;
    qp.prediction_state.block(row, 0, nx, nx) = powers[static_cast<size_t>(j)];
    Eigen::VectorXd drift = Eigen::VectorXd::Zero(nx);
    for (int i = 0; i < j; ++i) {
      const Eigen::MatrixXd& Ak = powers[static_cast<size_t>(j - 1 - i)];
      // Γ E: the steps of a block add up in its column. Without blocking the term is assigned, not
      // added to 0 (which would turn a −0 entry into +0 and change the emitted text).
      const int b = block_of[static_cast<size_t>(i)];
      if (block_lengths.empty()) {
        qp.prediction_input.block(row, i * nu, nx, nu) = Ak * model.input;
      } else {
        qp.prediction_input.block(row, b * nu, nx, nu) += Ak * model.input;
      }
      if (np > 0) qp.prediction_disturbance.block(row, i * np, nx, np) = Ak * Wp;
      drift += Ak * model.affine;
    }
    qp.prediction_affine.segment(row, nx) = drift;
  }

  Eigen::MatrixXd Qbar = Eigen::MatrixXd::Zero(N * nx, N * nx);
  Eigen::MatrixXd Rbar = Eigen::MatrixXd::Zero(B * nu, B * nu);  // Eᵀ R̄ E = blkdiag(L_b R)
  for (int j = 0; j < N; ++j) Qbar.block(j * nx, j * nx, nx, nx) = (j == N - 1) ? terminal_weight : state_weight;
  for (int b = 0; b < B; ++b) Rbar.block(b * nu, b * nu, nu, nu) = double(lengths[static_cast<size_t>(b)]) * input_weight;
  const Eigen::MatrixXd GtQ = qp.prediction_input.transpose() * Qbar;
  qp.hessian = GtQ * qp.prediction_input + Rbar;
  qp.hessian = 0.5 * (qp.hessian + qp.hessian.transpose()).eval();
  qp.state_map = GtQ * qp.prediction_state;
  qp.reference_map = Eigen::MatrixXd::Zero(B * nu, nx);
  for (int j = 0; j < N; ++j) qp.reference_map -= GtQ.middleCols(j * nx, nx);
  qp.preview_map = GtQ * qp.prediction_disturbance;
  qp.constant_term = GtQ * qp.prediction_affine;

  const Eigen::LLT<Eigen::MatrixXd> llt(qp.hessian);
  if (llt.info() != Eigen::Success) {
    throw std::invalid_argument("Condense(): the condensed Hessian is not positive definite. Fix: give every input a "
                                "positive weight in [weights].input");
  }
  qp.hessian_inverse = llt.solve(Eigen::MatrixXd::Identity(B * nu, B * nu));
  qp.hessian_inverse = 0.5 * (qp.hessian_inverse + qp.hessian_inverse.transpose()).eval();
  const Eigen::VectorXd eigenvalues =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(qp.hessian, Eigen::EigenvaluesOnly).eigenvalues();
  qp.eigenvalue_min = eigenvalues.minCoeff();
  qp.eigenvalue_max = eigenvalues.maxCoeff();
  return qp;
}

}  // namespace holdfast::gen
