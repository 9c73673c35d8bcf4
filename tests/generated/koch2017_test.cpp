// The checked-in generated koch2017 controller against the generator's in-memory QP.
#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <string>

#include "holdfast/gen/generate.hpp"
#include "holdfast/gen/spec.hpp"
#include "koch2017/koch2017.hpp"
#include "support/qp_instance.hpp"
#include "support/qp_states.hpp"
#include "support/reference_box_qp.hpp"
#include "support/step_reference.hpp"

namespace holdfast {
namespace {

namespace ctl = generated::koch2017;

const gen::GeneratedController& InMemory() {
  static const gen::GeneratedController g = gen::Generate(gen::ParseSpecFile(HOLDFAST_SOURCE_DIR "/specs/koch2017.toml"));
  return g;
}

TEST_CASE("koch2017: the generated controller equals the generator's in-memory unconstrained solution") {
  const auto& g = InMemory();
  std::mt19937 rng(20170901);
  std::uniform_real_distribution<double> pose(-0.002, 0.002), velocity(-0.001, 0.001), wrench(-1.0, 1.0);
  ctl::Workspace workspace;
  for (int trial = 0; trial < 20; ++trial) {
    CAPTURE(trial);
    ctl::StateVector x, ref = ctl::StateVector::Zero();
    for (int i = 0; i < 6; ++i) x(i) = velocity(rng);
    for (int i = 6; i < 12; ++i) x(i) = pose(rng);
    ctl::PreviewMatrix preview;
    for (int i = 0; i < preview.size(); ++i) preview(i) = wrench(rng);
    ctl::Reset(workspace);
    ctl::InputVector thrust;
    const auto info = ctl::Step(x, ref, preview, workspace, thrust);
    REQUIRE(info.status == runtime::SolveStatus::kConverged);
    const Eigen::VectorXd W = Eigen::Map<const Eigen::VectorXd>(preview.data(), preview.size());
    const Eigen::VectorXd f = g.qp.LinearTerm(Eigen::VectorXd(x), Eigen::VectorXd::Zero(12), W);
    const Eigen::VectorXd U = -g.qp.hessian_inverse * f;
    // Small states: no bound is active, so U is the optimum.
    REQUIRE(((g.trim.input.replicate(10, 1) + U).array().abs() < 50.0).all());
    // The step's U carries a certified error below the 1e-6 N tolerance; the in-memory U has
    // rounding of order κ·eps·|U| ≈ 1e-10 N.
    CHECK((thrust - (g.trim.input + U.head(6))).cwiseAbs().maxCoeff() < 1e-6);
    CHECK(info.optimality <= 1e-6);
  }
}

TEST_CASE("koch2017: stepping the generated controller on the shared instances reproduces their solutions") {
  const auto& g = InMemory();
  for (const std::string& file : testing::QpInstanceFiles(HOLDFAST_TEST_DATA_DIR "/qp")) {
    CAPTURE(file);
    const testing::QpInstance instance = testing::ReadQpInstance(file);
    const auto scenario = testing::ScenarioOf(file);
    const Eigen::MatrixXd preview = testing::ScenarioPreview(scenario, 6, 10, 0.2);
    double misfit = 0.0;
    const Eigen::VectorXd dx = testing::RecoverStateDeviation(g.qp.state_map, g.qp.preview_map, g.qp.constant_term,
                                                              instance.linear, preview, &misfit);
    // f is stored to 17 digits and Fx is well conditioned on the pose rows: the state is exact
    // up to rounding, far below what would move U* by 1e-6 N.
    CHECK(misfit < 1e-9);
    ctl::Workspace workspace;
    ctl::Reset(workspace);
    ctl::InputVector thrust;
    const ctl::PreviewMatrix p = preview;
    const auto info = ctl::Step(ctl::StateVector(dx), ctl::StateVector::Zero(), p, workspace, thrust);
    CHECK(info.status == runtime::SolveStatus::kConverged);
    CHECK((thrust - (g.trim.input + instance.solution.head(6))).cwiseAbs().maxCoeff() < 1e-6);
    CHECK((workspace.solution - instance.solution).cwiseAbs().maxCoeff() < 1e-6);
  }
}

// The constrained step solves the QP given by its minimiser K z + k0 and adds √(L/μ) times the
// minimiser's a-priori error to the bound (mpc_step.hpp), or forms f and adds the rounding of f
// over μ: whichever term is smaller, the minimiser while its term is at most half the tolerance.
TEST_CASE("koch2017: the constrained step takes the minimiser path near station and reports a bound that holds far") {
  const auto& g = InMemory();
  const std::string file = HOLDFAST_TEST_DATA_DIR "/qp/stress_t01.80.txt";
  const testing::QpInstance instance = testing::ReadQpInstance(file);
  const Eigen::MatrixXd preview = testing::ScenarioPreview(testing::ScenarioOf(file), 6, 10, 0.2);
  const Eigen::VectorXd dx = testing::RecoverStateDeviation(g.qp.state_map, g.qp.preview_map, g.qp.constant_term,
                                                            instance.linear, preview, nullptr);
  const ctl::PreviewMatrix p = preview;
  ctl::InputVector thrust;
  ctl::Workspace workspace;

  ctl::Reset(workspace);
  workspace.linear.setConstant(std::nan(""));
  const auto near = ctl::Step(ctl::StateVector(dx), ctl::StateVector::Zero(), p, workspace, thrust);
  CHECK(near.status == runtime::SolveStatus::kConverged);
  CHECK(near.path == runtime::StepPath::kMinimiser);
  CHECK(near.optimality <= 1e-6);
  // The reported bound includes √(L/μ)·√Nz·e, e = Σ c_j |z_j| + c_0 the a-priori error of K z + k0.
  const auto& problem = ctl::problem();
  double e = problem.unconstrained_constant_error;
  for (int j = 0; j < 12; ++j) e += problem.unconstrained_column_error[j] * std::abs(dx(j));
  for (int j = 0; j < 60; ++j) e += problem.unconstrained_column_error[24 + j] * std::abs(p.data()[j]);
  const double term = std::sqrt(problem.eigenvalue_max / problem.eigenvalue_min) * std::sqrt(60.0) * e;
  CAPTURE(term);
  CHECK(term > 1e-9);
  CHECK(near.optimality >= term);
  CHECK(workspace.linear.array().isNaN().all());  // f never formed
  CHECK((workspace.solution - instance.solution).cwiseAbs().maxCoeff() < 1e-6);

  // 40× the pose error: both a-priori terms grow with |z|; the step's bound (whichever path) must
  // still bound the distance to the exact optimum, from f = F z + f0 in long double.
  for (const double scale : {4.0, 40.0}) {
    CAPTURE(scale);
    ctl::Reset(workspace);
    const ctl::StateVector x = scale * dx;
    const auto far = ctl::Step(x, ctl::StateVector::Zero(), p, workspace, thrust);
    CAPTURE(std::string(runtime::ToString(far.status)));
    CAPTURE(std::string(runtime::ToString(far.path)));
    CAPTURE(far.newton_iterations);
    CAPTURE(far.face_solves);
    CAPTURE(far.gradient_iterations);
    CHECK((far.status == runtime::SolveStatus::kConverged || far.status == runtime::SolveStatus::kSolvedInaccurate));
    CHECK(((thrust.array() >= g.input_lower.array()) && (thrust.array() <= g.input_upper.array())).all());
    const testing::LongVector exact =
        testing::ReferenceBoxQp(testing::HessianOf(problem), testing::ExactLinearTerm(problem, x, ctl::StateVector(ctl::StateVector::Zero()), p),
                                workspace.lower.cast<double>(), workspace.upper.cast<double>(), workspace.solution);
    const double distance = static_cast<double>((workspace.solution.cast<long double>() - exact).norm());
    CAPTURE(distance);
    CAPTURE(far.optimality);
    CHECK(distance <= far.optimality);
    CHECK(far.optimality < 1e-5);  // not vacuous: the bound stays useful at 40× a recovery's error
  }
}

TEST_CASE("koch2017: non-finite or huge inputs give the invalid-input status and the trim thrust") {
  // Just beyond the limit on both sides: values the solver itself would accept (|f| < 1e10), so only
  // the step's own check rejects them.
  const double bad_values[] = {std::nan(""), INFINITY, -INFINITY, 1e300, -2e6, 2e6, std::nextafter(1e6, 2e6)};
  for (double bad : bad_values) {
    for (int where = 0; where < 3; ++where) {
      CAPTURE(bad);
      CAPTURE(where);
      ctl::StateVector x = ctl::StateVector::Zero(), ref = ctl::StateVector::Zero();
      ctl::PreviewMatrix preview = ctl::PreviewMatrix::Zero();
      if (where == 0) x(10) = bad;
      if (where == 1) ref(6) = bad;
      if (where == 2) preview(4, 7) = bad;
      ctl::Workspace workspace;
      ctl::Reset(workspace);
      ctl::InputVector thrust;
      // A valid constrained step first, so that there is a warm start to forget.
      REQUIRE(ctl::Step(ctl::StateVector::Constant(0.5), ctl::StateVector::Zero(), ctl::PreviewMatrix::Zero(), workspace,
                        thrust)
                  .path != runtime::StepPath::kInvalidInput);
      REQUIRE(workspace.has_solution);
      thrust = ctl::InputVector::Constant(std::nan(""));
      const auto info = ctl::Step(x, ref, preview, workspace, thrust);
      CHECK(info.status == runtime::SolveStatus::kInvalidInput);
      CHECK(info.path == runtime::StepPath::kInvalidInput);
      CHECK(thrust.allFinite());
      CHECK((thrust - InMemory().trim.input).cwiseAbs().maxCoeff() == 0.0);
      CHECK_FALSE(workspace.has_solution);
    }
  }
}

}  // namespace
}  // namespace holdfast
