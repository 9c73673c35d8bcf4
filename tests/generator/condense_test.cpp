#include <doctest/doctest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <stdexcept>
#include <string>
#include <vector>

#include "holdfast/gen/condense.hpp"
#include "holdfast/gen/generate.hpp"
#include "holdfast/gen/spec.hpp"
#include "support/qp_instance.hpp"

namespace holdfast::gen {
namespace {

const GeneratedController& Koch2017Controller() {
  static const GeneratedController controller = Generate(ParseSpecFile(HOLDFAST_SOURCE_DIR "/specs/koch2017.toml"));
  return controller;
}

TEST_CASE("Condense: the koch2017 Hessian matches the shared QP instances to 1e-12 relative") {
  const auto& H = Koch2017Controller().qp.hessian;
  for (const std::string& file : testing::QpInstanceFiles(HOLDFAST_TEST_DATA_DIR "/qp")) {
    CAPTURE(file);
    const testing::QpInstance instance = testing::ReadQpInstance(file);
    REQUIRE(instance.hessian.rows() == H.rows());
    // Entry-wise relative to the largest entry: the files print shortest round-trip doubles, so
    // the only differences are the rounding of two independent condensings (≈ 1e-15).
    const double relative = (instance.hessian - H).cwiseAbs().maxCoeff() / H.cwiseAbs().maxCoeff();
    CHECK(relative < 1e-12);
  }
}

TEST_CASE("Condense: H is symmetric positive definite with the conditioning the solver is designed for") {
  const auto& qp = Koch2017Controller().qp;
  CHECK((qp.hessian - qp.hessian.transpose()).cwiseAbs().maxCoeff() == 0.0);
  CHECK(Eigen::LLT<Eigen::MatrixXd>(qp.hessian).info() == Eigen::Success);
  // R = 5e-7 is the smallest eigenvalue (thruster null space); λ_max ≈ 6.18e-3 (tests/data/qp/README.md).
  CHECK(qp.eigenvalue_min == doctest::Approx(5e-7).epsilon(1e-6));
  CHECK(qp.eigenvalue_max == doctest::Approx(6.18e-3).epsilon(2e-3));
  const Eigen::MatrixXd identity = qp.hessian * qp.hessian_inverse;
  CHECK((identity - Eigen::MatrixXd::Identity(identity.rows(), identity.cols())).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("Condense: the condensed prediction equals stepping the discrete model") {
  const auto& g = Koch2017Controller();
  const auto& qp = g.qp;
  const auto& d = g.discrete;
  const int nx = qp.num_states, nu = qp.num_inputs, np = qp.num_previewed, N = qp.horizon;
  Eigen::VectorXd x0(nx), U(N * nu), W(N * np);
  for (int i = 0; i < nx; ++i) x0(i) = 0.01 * (i + 1) * (i % 2 ? -1 : 1);
  for (int i = 0; i < N * nu; ++i) U(i) = 3.0 * std::sin(0.7 * i);
  for (int i = 0; i < N * np; ++i) W(i) = 2.0 * std::cos(0.3 * i);
  const Eigen::VectorXd X = qp.prediction_state * x0 + qp.prediction_input * U + qp.prediction_disturbance * W +
                            qp.prediction_affine;
  Eigen::VectorXd x = x0;
  for (int j = 0; j < N; ++j) {
    Eigen::VectorXd w = Eigen::VectorXd::Zero(d.disturbance.cols());
    for (int c = 0; c < np; ++c) w(g.spec.previewed_channels[static_cast<size_t>(c)]) = W(j * np + c);
    x = d.state * x + d.input * U.segment(j * nu, nu) + d.disturbance * w + d.affine;
    CHECK((X.segment(j * nx, nx) - x).cwiseAbs().maxCoeff() < 1e-12 * (1.0 + x.cwiseAbs().maxCoeff()));
  }
}

TEST_CASE("Condense: the condensed optimum equals the full-space KKT solution") {
  const auto& g = Koch2017Controller();
  const auto& qp = g.qp;
  const auto& d = g.discrete;
  const int nx = qp.num_states, nu = qp.num_inputs, np = qp.num_previewed, N = qp.horizon;
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(nx), xr = Eigen::VectorXd::Zero(nx), W = Eigen::VectorXd::Zero(N * np);
  x0(6) = 0.3;
  x0(10) = 0.05;
  xr(7) = -0.2;
  for (int j = 0; j < N; ++j) W(j * np + 4) = 2.0 * j;
  const Eigen::VectorXd U = -qp.hessian_inverse * qp.LinearTerm(x0, xr, W);

  // Full space: variables [u_0..u_{N-1}, x_1..x_N], equality x_{j+1} = A x_j + B u_j + W w_j + d.
  const int nv = N * nu + N * nx;
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(nv, nv);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(nv);
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(N * nx, nv);
  Eigen::VectorXd e = Eigen::VectorXd::Zero(N * nx);
  for (int j = 0; j < N; ++j) {
    P.block(j * nu, j * nu, nu, nu) = 2.0 * g.spec.input_weight;
    const Eigen::MatrixXd& Qj = (j == N - 1) ? g.terminal_weight : g.spec.state_weight;
    const int xi = N * nu + j * nx;
    P.block(xi, xi, nx, nx) = 2.0 * Qj;
    q.segment(xi, nx) = -2.0 * Qj * xr;
    Eigen::VectorXd w = Eigen::VectorXd::Zero(d.disturbance.cols());
    for (int c = 0; c < np; ++c) w(g.spec.previewed_channels[static_cast<size_t>(c)]) = W(j * np + c);
    E.block(j * nx, xi, nx, nx) = Eigen::MatrixXd::Identity(nx, nx);
    E.block(j * nx, j * nu, nx, nu) = -d.input;
    if (j > 0) E.block(j * nx, xi - nx, nx, nx) = -d.state;
    e.segment(j * nx, nx) = d.disturbance * w + d.affine + (j == 0 ? Eigen::VectorXd(d.state * x0) : Eigen::VectorXd::Zero(nx));
  }
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(nv + N * nx, nv + N * nx);
  K.topLeftCorner(nv, nv) = P;
  K.topRightCorner(nv, N * nx) = E.transpose();
  K.bottomLeftCorner(N * nx, nv) = E;
  Eigen::VectorXd rhs(nv + N * nx);
  rhs << -q, e;
  const Eigen::VectorXd z = K.partialPivLu().solve(rhs);
  CHECK((z.head(N * nu) - U).cwiseAbs().maxCoeff() < 1e-6 * (1.0 + U.cwiseAbs().maxCoeff()));
}


// Move blocking: the blocked QP is the full one restricted to held inputs, U_full = E V.
const char* kBlockingSpec = R"(
[controller]
name = "blocking"
[model]
name = "koch2017"
[horizon]
sample_time = 0.2
steps = 12
[weights]
state = [0, 0, 0, 0, 0, 0, 5, 5, 10, 1, 40, 1]
input = 5e-7
terminal = "dare"
[preview]
channels = ["w1", "w5"]
[offset_free]
channels = ["w3", "w5"]
state_noise = [1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6]
disturbance_noise = 1e-2
measurement_noise = [1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4]
)";

GeneratedController GenerateWithBlocks(const std::string& blocks) {
  std::string text(kBlockingSpec);
  if (!blocks.empty()) text.replace(text.find("steps = 12"), 10, "steps = 12\nblocks = " + blocks);
  return Generate(ParseSpecText(text, "blocking.toml"));
}

/// E (N·nu × B·nu): step j takes the input of the block that holds it.
Eigen::MatrixXd BlockingMatrix(const CondensedQp& qp) {
  const int nu = qp.num_inputs;
  Eigen::MatrixXd e = Eigen::MatrixXd::Zero(qp.horizon * nu, qp.num_decision_variables());
  for (int j = 0; j < qp.horizon; ++j) e.block(j * nu, qp.BlockOf(j) * nu, nu, nu).setIdentity();
  return e;
}

double RelativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

TEST_CASE("Condense: move blocking gives the full QP restricted to held inputs, H_V = Eᵀ H E and every map Eᵀ F") {
  const GeneratedController full = GenerateWithBlocks("");
  const GeneratedController blocked = GenerateWithBlocks("[1, 2, 3, 6]");
  const CondensedQp& f = full.qp;
  const CondensedQp& b = blocked.qp;
  REQUIRE(b.num_blocks == 4);
  CHECK(b.block_start == std::vector<int>{0, 1, 3, 6});
  CHECK(b.blocked());
  CHECK_FALSE(f.blocked());
  CHECK(b.BlockOf(0) == 0);
  CHECK(b.BlockOf(2) == 1);
  CHECK(b.BlockOf(5) == 2);
  CHECK(b.BlockOf(11) == 3);
  CHECK_THROWS_AS(static_cast<void>(b.BlockOf(12)), std::out_of_range);
  const Eigen::MatrixXd e = BlockingMatrix(b);
  REQUIRE(b.hessian.rows() == 4 * b.num_inputs);
  // Two orders of summation of the same products: rounding only (≈ 1e-15 relative).
  CHECK(RelativeError(b.hessian, e.transpose() * f.hessian * e) < 1e-12);
  CHECK(RelativeError(b.prediction_input, f.prediction_input * e) < 1e-12);
  CHECK(RelativeError(b.state_map, e.transpose() * f.state_map) < 1e-12);
  CHECK(RelativeError(b.reference_map, e.transpose() * f.reference_map) < 1e-12);
  CHECK(RelativeError(b.preview_map, e.transpose() * f.preview_map) < 1e-12);
  CHECK(RelativeError(b.constant_term, e.transpose() * f.constant_term) < 1e-12);
  // The offset-free input target's term (−L_b R per block) and the disturbance prediction.
  CHECK(RelativeError(b.disturbance_map, e.transpose() * f.disturbance_map) < 1e-12);
  CHECK(RelativeError(b.hessian * b.hessian_inverse, Eigen::MatrixXd::Identity(b.hessian.rows(), b.hessian.cols())) < 1e-9);
  // The preview keeps its N columns per channel.
  CHECK(b.preview_map.cols() == f.preview_map.cols());
}

TEST_CASE("Condense: blocks of one step each are no blocking, bit for bit") {
  const GeneratedController full = GenerateWithBlocks("");
  const GeneratedController ones = GenerateWithBlocks("[1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1]");
  CHECK_FALSE(ones.qp.blocked());
  CHECK(ones.qp.hessian == full.qp.hessian);
  CHECK(ones.qp.hessian_inverse == full.qp.hessian_inverse);
  CHECK(ones.qp.state_map == full.qp.state_map);
  CHECK(ones.qp.preview_map == full.qp.preview_map);
  CHECK(ones.qp.disturbance_map == full.qp.disturbance_map);
  CHECK(ones.qp.constant_term == full.qp.constant_term);
}

TEST_CASE("Condense: malformed blocks are refused with the fix") {
  const auto& g = Koch2017Controller();
  const auto message = [&](const std::vector<int>& blocks) {
    try {
      static_cast<void>(Condense(g.discrete, g.spec.previewed_channels, g.spec.state_weight, g.spec.input_weight,
                                 g.terminal_weight, 10, blocks));
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK(message({5, 4}).find("sum to 9, not to the horizon 10") != std::string::npos);
  CHECK(message({5, 0, 5}).find("block length 0 is not positive") != std::string::npos);
  CHECK(message({5, 5}).empty());
}

}  // namespace
}  // namespace holdfast::gen
