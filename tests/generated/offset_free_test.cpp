// The generated offset-free and thruster-aware controllers (specs/koch2017_offset_free.toml,
// specs/koch2017_lagged.toml) against the generator's in-memory design.
#include <doctest/doctest.h>

#include <random>

#include "holdfast/gen/generate.hpp"
#include "holdfast/gen/spec.hpp"
#include "koch2017_lagged/koch2017_lagged.hpp"
#include "koch2017_offset_free/koch2017_offset_free.hpp"

namespace holdfast {
namespace {

namespace of = generated::koch2017_offset_free;
namespace lag = generated::koch2017_lagged;

const gen::GeneratedController& OffsetFreeInMemory() {
  static const gen::GeneratedController g =
      gen::Generate(gen::ParseSpecFile(HOLDFAST_SOURCE_DIR "/specs/koch2017_offset_free.toml"));
  return g;
}

TEST_CASE("offset-free: the observer's estimate converges to a constant unpreviewed disturbance") {
  // Plant = the controller's own discrete model, so the only unknown is d: 5 N m on pitch and
  // -3 N on surge, not previewed. The Kalman error dynamics have spectral radius < 1 (checked by
  // the generator), so after 40 samples the estimate is exact to rounding.
  const auto& g = OffsetFreeInMemory();
  const auto& d = g.discrete;
  Eigen::VectorXd w = Eigen::VectorXd::Zero(6);
  w(4) = 5.0;
  w(0) = -3.0;
  of::Workspace workspace;
  of::Reset(workspace);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(12);
  const of::PreviewMatrix preview = of::PreviewMatrix::Zero();
  for (int k = 0; k < 40; ++k) {
    of::InputVector thrust;
    const auto info = of::Step(of::StateVector(x), of::StateVector::Zero(), preview, workspace, thrust);
    REQUIRE(info.status == runtime::SolveStatus::kConverged);
    x = d.state * x + d.input * (thrust - g.trim.input) + d.disturbance * w + d.affine;
  }
  CAPTURE(workspace.disturbance_estimate.transpose());
  CHECK((workspace.disturbance_estimate - w).cwiseAbs().maxCoeff() < 1e-6);
  // and the pose settles at the reference: zero offset
  CHECK(x.tail(6).cwiseAbs().maxCoeff() < 1e-6);
}

TEST_CASE("offset-free: the generated controller equals the generator's in-memory observer and QP") {
  const auto& g = OffsetFreeInMemory();
  const auto& ofd = *g.offset_free;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> small(-1e-3, 1e-3), wrench(-1.0, 1.0);
  of::Workspace workspace;
  of::Reset(workspace);
  Eigen::VectorXd x_hat = Eigen::VectorXd::Zero(12), d_hat = Eigen::VectorXd::Zero(6), u_prev = Eigen::VectorXd::Zero(6);
  Eigen::VectorXd w_prev = Eigen::VectorXd::Zero(6);
  for (int k = 0; k < 5; ++k) {
    CAPTURE(k);
    of::StateVector x;
    for (int i = 0; i < 12; ++i) x(i) = small(rng);
    of::PreviewMatrix preview;
    for (int i = 0; i < preview.size(); ++i) preview(i) = wrench(rng);
    of::InputVector thrust;
    REQUIRE(of::Step(x, of::StateVector::Zero(), preview, workspace, thrust).status == runtime::SolveStatus::kConverged);
    // In memory: the filter of mpc_step.hpp with the generator's matrices.
    const Eigen::VectorXd y = x;
    if (k == 0) {
      x_hat = y;
      d_hat.setZero();
    } else {
      const Eigen::VectorXd mean = 0.5 * (w_prev + preview.col(0));
      const Eigen::VectorXd prior = g.discrete.state * x_hat + g.discrete.input * u_prev + g.discrete.disturbance * mean +
                                    ofd.disturbance_input * d_hat + g.discrete.affine;
      const Eigen::VectorXd innovation = y - prior;
      x_hat = prior + ofd.observer_state_gain * innovation;
      d_hat += ofd.observer_disturbance_gain * innovation;
    }
    const Eigen::VectorXd W = Eigen::Map<const Eigen::VectorXd>(preview.data(), preview.size());
    const Eigen::VectorXd f = g.qp.LinearTerm(x_hat, Eigen::VectorXd::Zero(12), W) + g.qp.disturbance_map * d_hat;
    const Eigen::VectorXd U = -g.qp.hessian_inverse * f;
    REQUIRE(((g.trim.input.replicate(10, 1) + U).array().abs() < 50.0).all());  // unconstrained
    // Both sides certified/rounded well below 1e-6 N (the step's tolerance).
    CHECK((thrust - (g.trim.input + U.head(6))).cwiseAbs().maxCoeff() < 1e-6);
    CHECK((workspace.disturbance_estimate - d_hat).cwiseAbs().maxCoeff() < 1e-9 * (1.0 + d_hat.cwiseAbs().maxCoeff()));
    u_prev = thrust - g.trim.input;
    w_prev = preview.col(0);
  }
}

TEST_CASE("rate limits: every returned thrust is within the bounds and 25 N of the previous one") {
  // Large random states and previews drive the QP onto its magnitude and rate bounds.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pose(-2.0, 2.0), velocity(-0.5, 0.5), wrench(-30.0, 30.0), thrust(-50.0, 50.0);
  lag::Workspace workspace;
  lag::Reset(workspace);
  lag::InputVector previous = Eigen::Map<const lag::InputVector>(lag::problem().trim_input);
  int rate_active = 0;
  for (int k = 0; k < 300; ++k) {
    lag::StateVector x;
    for (int i = 0; i < 6; ++i) x(i) = velocity(rng);
    for (int i = 6; i < 12; ++i) x(i) = pose(rng);
    for (int i = 12; i < 18; ++i) x(i) = thrust(rng);  // delivered thrust
    if (k % 50 == 0) x.setZero();
    lag::PreviewMatrix preview;
    for (int i = 0; i < preview.size(); ++i) preview(i) = wrench(rng);
    lag::InputVector u;
    const auto info = lag::Step(x, lag::StateVector::Zero(), preview, workspace, u);
    CHECK(info.status != runtime::SolveStatus::kInvalidInput);
    CHECK(u.allFinite());
    CHECK(u.cwiseAbs().maxCoeff() <= 50.0);
    // The bound is F[k−1] ± 25 computed in double: exact up to one rounding of a number below
    // 75 N (≤ 1.5e-14 N), so 1e-12 N is a generous allowance that still catches any real violation.
    CHECK((u - previous).cwiseAbs().maxCoeff() <= 25.0 + 1e-12);
    rate_active += (u - previous).cwiseAbs().maxCoeff() >= 25.0 - 1e-9;
    previous = u;
  }
  CHECK(rate_active > 10);  // the test does exercise the rate bound
}

}  // namespace
}  // namespace holdfast
