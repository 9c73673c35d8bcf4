// State and output constraints in the closed loop (issue 17; scenarios/pitch_envelope.toml,
// depth_ceiling.toml, arm_envelope.toml): each kind of constraint decides its scenario, and every
// constrained step on those runs solves its QP to 1e-6 N of an independent interior-point solver
// (tests/support/reference_rows_qp.hpp) on the QP written out from the problem data (the soft QP
// over [U; s], whose U part is the step's whatever path the step took).
//
// The stored instances tests/data/qp_rows/*.txt (tests/data/qp_rows/README.md) are the same QPs:
// this test writes them when HOLDFAST_RECORD_QP_ROWS names a folder, and checks them otherwise.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bluerov2_heavy_arm_envelope/bluerov2_heavy_arm_envelope.hpp"
#include "closed_loop.hpp"
#include "koch2017_depth_ceiling/koch2017_depth_ceiling.hpp"
#include "koch2017_pitch_envelope/koch2017_pitch_envelope.hpp"
#include "scenario_runs.hpp"
#include "../support/reference_rows_qp.hpp"
#include "../support/rows_qp_file.hpp"

namespace holdfast::validation {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

RunResult RunKept(const std::string& scenario, const std::string& label, double certainty) {
  RunSpec spec = LabelSpec(LoadScenario(scenario), label, certainty);
  spec.keep_step_inputs = true;
  return RunClosedLoop(spec);
}

/// The QP a constrained step solved, from the problem data and what the step left in its
/// workspace (f, the bounds, the rows' bounds now). When every slack of the step's plan is zero
/// (no soft row gave way, not the least-violation plan), the QP in U with every row hard: its
/// optimum is the soft QP's with s = 0 (exact penalty). Otherwise the soft QP over [U; s], its
/// hard rows' slacks fixed at 0 unless the step returned the least-violation plan (`relaxed`).
template <typename D>
test::RowsQpFile QpOfStep(const typename D::Problem& p, const typename D::Workspace& w, bool soft, bool relaxed) {
  constexpr int nz = D::kNumDecisionVariables, ns = D::kNumSlacks, nc = D::kNumRows;
  const int n = soft ? nz + ns : nz;
  test::RowsQpFile qp;
  qp.linear.resize(n);
  qp.lower.resize(n);
  qp.upper.resize(n);
  for (int i = 0; i < nz; ++i) {
    qp.linear(i) = w.linear(i);
    qp.lower(i) = w.lower(i);
    qp.upper(i) = w.upper(i);
  }
  if (soft) {
    qp.hessian = Eigen::Map<const Eigen::MatrixXd>(p.soft_hessian, n, n);
    qp.rows = Eigen::Map<const Eigen::Matrix<double, nc, nz + ns, Eigen::RowMajor>>(p.soft_row_matrix);
    for (int k = 0; k < ns; ++k) {
      qp.linear(nz + k) = p.slack_price[k];
      qp.lower(nz + k) = 0.0;
      qp.upper(nz + k) = (relaxed || k < p.num_soft_slacks) ? p.slack_upper[k] : 0.0;
    }
  } else {
    qp.hessian = Eigen::Map<const Eigen::MatrixXd>(p.hessian, n, n);
    qp.rows = Eigen::Map<const Eigen::Matrix<double, nc, nz, Eigen::RowMajor>>(p.row_matrix);
  }
  qp.row_lower.resize(nc);
  qp.row_upper.resize(nc);
  for (int r = 0; r < nc; ++r) {
    qp.row_lower(r) = w.row_lower_now(r);
    qp.row_upper(r) = w.row_upper_now(r);
  }
  qp.solution = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < nz; ++i) qp.solution(i) = w.solution(i);
  qp.slacks = soft ? ns : 0;
  return qp;
}

struct ReplayStats {
  int constrained = 0;     ///< steps that took a rows path
  int relaxed = 0;         ///< of them, the least-violation plan
  int slack = 0;           ///< of them, a soft row gave way
  double worst_error = 0;  ///< max |U − U_ref| over the checked steps [N]
};

/// Replays every `every`-th recorded step of a run through D::Step (these controllers have no
/// rate limit, observer or warm start that the QP depends on, so the step's QP is its inputs');
/// on a rows path, the U part against the interior-point reference of the same QP.
template <typename D>
ReplayStats Replay(const RunResult& run, int every, const char* record_name) {
  const char* record_dir = std::getenv("HOLDFAST_RECORD_QP_ROWS");
  ReplayStats stats;
  auto w = std::make_unique<typename D::Workspace>();
  const auto& p = D::problem();
  int index = 0;
  for (const SampleRecord& sample : run.samples) {
    if (index++ % every != 0) continue;
    REQUIRE(sample.inputs.size() == static_cast<size_t>(2 * D::kNumStates + D::kNumPreviewed * D::kHorizon));
    typename D::StateVector x, reference;
    typename D::PreviewMatrix preview;
    for (int i = 0; i < D::kNumStates; ++i) x(i) = sample.inputs[static_cast<size_t>(i)];
    for (int i = 0; i < D::kNumStates; ++i) reference(i) = sample.inputs[static_cast<size_t>(D::kNumStates + i)];
    for (int j = 0; j < D::kHorizon; ++j) {
      for (int i = 0; i < D::kNumPreviewed; ++i) preview(i, j) = sample.inputs[static_cast<size_t>(2 * D::kNumStates + j * D::kNumPreviewed + i)];
    }
    D::Reset(*w);
    typename D::InputVector thrust;
    const runtime::StepInfo info = D::Step(x, reference, preview, *w, thrust);
    // The replay is the run's step: same path and thrust (bit for bit: same code, same inputs).
    CHECK(static_cast<int>(info.path) == sample.path);
    for (int i = 0; i < D::kNumInputs; ++i) CHECK(static_cast<double>(thrust(i)) == sample.thrust[static_cast<size_t>(i)]);
    if (info.path != runtime::StepPath::kRows && info.path != runtime::StepPath::kRowsRelaxed) continue;
    ++stats.constrained;
    stats.relaxed += info.path == runtime::StepPath::kRowsRelaxed ? 1 : 0;
    stats.slack += info.largest_slack > 0.0 ? 1 : 0;
    CHECK((info.status == runtime::SolveStatus::kConverged || info.path == runtime::StepPath::kRowsRelaxed));
    const bool relaxed = info.path == runtime::StepPath::kRowsRelaxed;
    const test::RowsQpFile qp = QpOfStep<D>(p, *w, relaxed || info.largest_slack > 0.0, relaxed);
    const Eigen::VectorXd reference_solution = test::SolveRowsQpFileByInteriorPoint(qp);
    const double error = (qp.solution.head(D::kNumDecisionVariables) - reference_solution.head(D::kNumDecisionVariables))
                             .cwiseAbs().maxCoeff();
    stats.worst_error = std::max(stats.worst_error, error);
    if (record_dir != nullptr) {
      test::RowsQpFile stored = qp;
      stored.solution = reference_solution;
      test::WriteRowsQpFile(fmt::format("{}/{}_t{:05.2f}.txt", record_dir, record_name, sample.time), stored);
    }
  }
  return stats;
}

}  // namespace

TEST_CASE("Constraints: a soft pitch envelope holds a moment beyond the thrust capacity to 2.9 deg, where the box-only MPC pitches 7.6 deg") {
  // 28 N m against a vehicle that holds about 25: the box-only MPC settles at 7.56 deg, trading
  // 0.66 m of depth; with the soft |theta| <= 0.05 rad (2.865 deg) it trades more depth and holds
  // the envelope. The plant is nonlinear and the envelope is on the plan, so the tolerance is the
  // plan's one-step error at the bound (measured 2.890 deg peak, 0.025 deg above): 0.05 deg.
  const RunResult box = RunLabel(LoadScenario("pitch_envelope"), "mpc", 1.0);
  const RunResult constrained = RunKept("pitch_envelope", "mpc_pitch_envelope", 1.0);
  CHECK(box.metrics.peak_abs_theta_deg > 7.0);
  CHECK(constrained.metrics.peak_abs_theta_deg < 0.05 * kRadToDeg + 0.05);
  CHECK(constrained.metrics.invalid_samples == 0);
  CHECK(constrained.metrics.capped_samples == 0);
  const ReplayStats stats = Replay<generated::koch2017_pitch_envelope::Descriptor>(constrained, 25, "pitch_envelope_c100");
  MESSAGE("pitch_envelope: ", stats.constrained, " constrained steps checked, worst |U - U_ref| = ", stats.worst_error, " N");
  CHECK(stats.constrained >= 5);
  CHECK(stats.worst_error <= 1e-6);
}

TEST_CASE("Constraints: without preview the soft envelope gives way, and every step still solves its QP") {
  // c = 0: the moment is not previewed, the plan meets it late and the envelope cannot hold
  // (measured 5.44 deg): soft rows give way (slacks > 0) instead of the QP failing.
  const RunResult constrained = RunKept("pitch_envelope", "mpc_pitch_envelope", 0.0);
  CHECK(constrained.metrics.peak_abs_theta_deg > 3.5);
  CHECK(constrained.metrics.invalid_samples == 0);
  const ReplayStats stats = Replay<generated::koch2017_pitch_envelope::Descriptor>(constrained, 25, "pitch_envelope_c0");
  MESSAGE("pitch_envelope c=0: ", stats.constrained, " constrained steps, ", stats.slack, " with a soft row giving way, worst |U - U_ref| = ",
          stats.worst_error, " N");
  CHECK(stats.slack >= 1);
  CHECK(stats.worst_error <= 1e-6);
}

TEST_CASE("Constraints: a hard depth ceiling holds during a recovery where the box-only MPC rises 0.66 m") {
  // The ceiling z >= -0.05 m on every step of the plan; the plant's step between two samples is
  // the plan's first step up to the linearisation error: measured -0.049986 m (c = 100).
  const RunResult box = RunLabel(LoadScenario("depth_ceiling"), "mpc", 1.0);
  const RunResult constrained = RunKept("depth_ceiling", "mpc_depth_ceiling", 1.0);
  double box_top = 0.0, top = 0.0;
  for (const LogRow& row : box.rows) box_top = std::min(box_top, row.state(8));
  for (const LogRow& row : constrained.rows) top = std::min(top, row.state(8));
  CHECK(box_top < -0.6);
  CHECK(top >= -0.05 - 1e-4);
  CHECK(constrained.metrics.invalid_samples == 0);
  const ReplayStats stats = Replay<generated::koch2017_depth_ceiling::Descriptor>(constrained, 25, "depth_ceiling_c100");
  MESSAGE("depth_ceiling: ", stats.constrained, " constrained steps checked, worst |U - U_ref| = ", stats.worst_error, " N");
  CHECK(stats.constrained >= 5);
  CHECK(stats.relaxed == 0);
  CHECK(stats.worst_error <= 1e-6);
}

TEST_CASE("Constraints: an attitude envelope on phi +- theta during a recovery with the arm at work") {
  // Recovering from 1 m, 1 m, 0.5 m at full thrust the BlueROV2 MPC rolls 4.6 deg; the soft
  // envelope |phi| + |theta| <= 0.75 deg keeps the roll below 1 deg (measured 0.55 deg; the pitch
  // peak 1.29 deg is the arm's unpreviewed part at c = 100... of the plant's nonlinearity).
  const RunResult box = RunLabel(LoadScenario("arm_envelope"), "mpc", 1.0);
  const RunResult constrained = RunKept("arm_envelope", "mpc_arm_envelope", 1.0);
  CHECK(box.metrics.peak_abs_phi_deg > 4.0);
  CHECK(constrained.metrics.peak_abs_phi_deg < 1.0);
  CHECK(constrained.metrics.invalid_samples == 0);
  const ReplayStats stats = Replay<generated::bluerov2_heavy_arm_envelope::Descriptor>(constrained, 10, "arm_envelope_c100");
  MESSAGE("arm_envelope: ", stats.constrained, " constrained steps checked, worst |U - U_ref| = ", stats.worst_error, " N");
  CHECK(stats.constrained >= 5);
  CHECK(stats.worst_error <= 1e-6);
}

}  // namespace holdfast::validation

namespace holdfast::validation {
namespace {

TEST_CASE("Constraints: a step's rows solves share one budget of iterations, and a spent budget takes the box-only solve") {
  // The pitch envelope without preview (c = 0) is the recorded run whose steps take the most rows
  // iterations (hard solve, then the soft one; measured up to 69 of the derived budget 80). Each
  // sample is replayed with the budget at 1, 10, 30 and the generated one: no step spends more
  // rows iterations than its budget, a tight budget sends steps to the box-only solve (path
  // rows_fallback, thrust within the box), and the generated budget sends none there (every
  // sample of the 40 s run).
  using D = generated::koch2017_pitch_envelope::Descriptor;
  const RunResult run = RunKept("pitch_envelope", "mpc_pitch_envelope", 0.0);
  const auto& generated = D::problem();
  CHECK(generated.max_row_iterations == D::kNumDecisionVariables + D::kNumRows);  // derived: Nu·N + Nc
  auto w = std::make_unique<D::Workspace>();
  for (const int budget : {1, 10, 30, generated.max_row_iterations}) {
    D::Problem p = generated;
    p.max_row_iterations = budget;
    int rows_steps = 0, fallback = 0, most = 0;
    for (const SampleRecord& sample : run.samples) {
      D::StateVector x, reference;
      D::PreviewMatrix preview;
      for (int i = 0; i < D::kNumStates; ++i) x(i) = sample.inputs[static_cast<size_t>(i)];
      for (int i = 0; i < D::kNumStates; ++i) reference(i) = sample.inputs[static_cast<size_t>(D::kNumStates + i)];
      for (int j = 0; j < D::kHorizon; ++j) {
        for (int i = 0; i < D::kNumPreviewed; ++i) preview(i, j) = sample.inputs[static_cast<size_t>(2 * D::kNumStates + j * D::kNumPreviewed + i)];
      }
      D::Reset(*w);
      D::InputVector thrust;
      const runtime::StepInfo info = runtime::MpcStep(p, x, reference, preview, *w, thrust);
      if (info.path == runtime::StepPath::kUnconstrained) continue;
      ++rows_steps;
      fallback += info.path == runtime::StepPath::kRowsFallback ? 1 : 0;
      most = std::max(most, info.row_iterations);
      CHECK(info.row_iterations <= budget);
      CHECK(info.path != runtime::StepPath::kInvalidInput);
      for (int i = 0; i < D::kNumInputs; ++i) {
        CHECK(std::isfinite(thrust(i)));
        CHECK(thrust(i) >= generated.input_lower[i]);
        CHECK(thrust(i) <= generated.input_upper[i]);
      }
    }
    MESSAGE("budget ", budget, ": ", rows_steps, " constrained steps, ", fallback, " to the box-only solve, most rows iterations ", most);
    REQUIRE(rows_steps >= 100);
    if (budget <= 10) CHECK(fallback > rows_steps / 2);
    if (budget == generated.max_row_iterations) {
      CHECK(fallback == 0);
      CHECK(most > 30);  // the run needs more than the tight budgets allow: they are a real test
    }
  }
}

}  // namespace
}  // namespace holdfast::validation
