// The generated step's contract (runtime/include/holdfast/runtime/mpc_step.hpp) against the
// truth: the fast path's a-priori bound and its margin, caller-written memory (previous thrust,
// warm start), the rate-limit boxes of every stage, the seed of the linear-term path, and the
// certificate constants of every controller checked against the data it stores.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <type_traits>
#include <utility>

#include <Eigen/Eigenvalues>

#include "bluerov2_heavy/bluerov2_heavy.hpp"
#include "bluerov2_heavy_offset_free/bluerov2_heavy_offset_free.hpp"
#include "koch2017/koch2017.hpp"
#include "koch2017_float/koch2017_float.hpp"
#include "koch2017_lagged/koch2017_lagged.hpp"
#include "koch2017_offset_free/koch2017_offset_free.hpp"
#include "koch2017_offset_free_lagged/koch2017_offset_free_lagged.hpp"
#include "support/step_reference.hpp"

namespace holdfast {
namespace {

namespace ctl = generated::koch2017;
namespace lag = generated::koch2017_lagged;
using runtime::SolveStatus;
using runtime::StepPath;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// e = Σ c_j |z_j| + c_0: the step's a-priori bound on |Ũ_i − U_unc,i|.
template <typename Problem>
double MinimiserErrorBound(const Problem& p, const Eigen::VectorXd& z) {
  double e = static_cast<double>(p.unconstrained_constant_error);
  for (int j = 0; j < Problem::kNumParameters; ++j) e += static_cast<double>(p.unconstrained_column_error[j]) * std::abs(z(j));
  return e;
}

TEST_CASE("Step: the unconstrained path's a-priori bound holds against the exact minimiser, near and far from station") {
  const auto& p = ctl::problem();
  std::mt19937 rng(17);
  auto workspace = std::make_unique<ctl::Workspace>();
  int unconstrained = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const double scale = trial < 200 ? 1e-3 : std::pow(10.0, -2.0 + 6.0 * (trial - 200) / 200.0);  // up to 1e4
    std::normal_distribution<double> normal(0.0, scale);
    ctl::StateVector x, reference = ctl::StateVector::Zero();
    for (int i = 0; i < 12; ++i) x(i) = normal(rng);
    if (trial % 3 == 0) reference = x + ctl::StateVector::Constant(1e-4);  // reference columns nonzero too
    ctl::PreviewMatrix preview;
    for (int k = 0; k < preview.size(); ++k) preview.data()[k] = normal(rng);
    ctl::Reset(*workspace);
    ctl::InputVector thrust;
    const auto info = ctl::Step(x, reference, preview, *workspace, thrust);
    const Eigen::VectorXd z = testing::ParametersOf(p, x, reference, preview);
    const testing::LongVector exact = testing::ExactMinimiser(p, testing::ExactLinearTerm(p, z));
    const double e = MinimiserErrorBound(p, z);
    const double worst = static_cast<double>((workspace->unconstrained.cast<long double>() - exact).cwiseAbs().maxCoeff());
    CAPTURE(trial);
    CAPTURE(worst);
    CAPTURE(e);
    CHECK(worst <= e);  // every component, whatever the path
    if (info.path == StepPath::kUnconstrained) {
      ++unconstrained;
      CHECK(info.optimality >= static_cast<double>((workspace->unconstrained.cast<long double>() - exact).norm()));
      CHECK(info.optimality <= 1e-6);
    }
  }
  CHECK(unconstrained >= 200);  // the near-station half at least
}

// Ũ must sit inside the box by more than e before the step skips the solver: a state whose Ũ is
// inside by less than e (but inside) must go to the solver. The states are on a ray in pitch, θ = t,
// where Ũ_i(t) = fl(k0_i + fl(t K_i,θ)) exactly as the step sums one nonzero column.
TEST_CASE("Step: the unconstrained path needs Ũ inside the box by more than its error bound") {
  const auto& p = ctl::problem();
  constexpr int nz = ctl::kNumDecisionVariables;
  const double* column = p.unconstrained_map + 10 * nz;  // z_10 = θ − θ_p
  const auto margin = [&](double t) {
    double m = kInf;
    for (int i = 0; i < nz; ++i) {
      const double u = p.unconstrained_constant[i] + t * column[i];
      m = std::min(m, std::min(u - p.deviation_lower[i], p.deviation_upper[i] - u));
    }
    return m;
  };
  const auto error = [&](double t) { return p.unconstrained_column_error[10] * std::abs(t) + p.unconstrained_constant_error; };
  // Bisection for the margin's first zero on t > 0 (the box is left near θ ≈ 0.1 rad).
  double inside = 0.0, outside = 1.0;
  REQUIRE(margin(inside) > 0.0);
  REQUIRE(margin(outside) < 0.0);
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (inside + outside);
    (margin(mid) > 0.0 ? inside : outside) = mid;
  }
  auto workspace = std::make_unique<ctl::Workspace>();
  int within_error = 0, clear = 0;
  // Walk back from the crossing by growing steps: inside by less than e, then by more.
  double t = inside;
  for (int k = 0; k < 80; ++k, t -= std::ldexp(std::abs(inside), -52 + k / 2)) {
    ctl::StateVector x = ctl::StateVector::Zero();
    x(10) = t;
    ctl::Reset(*workspace);
    ctl::InputVector thrust;
    const auto info = ctl::Step(x, ctl::StateVector::Zero(), ctl::PreviewMatrix::Zero(), *workspace, thrust);
    const double m = margin(t), e = error(t);
    CAPTURE(t);
    CAPTURE(m);
    CAPTURE(e);
    REQUIRE(m > 0.0);
    if (info.path == StepPath::kUnconstrained) CHECK(m > e);
    within_error += m < e ? 1 : 0;
    clear += m > 2 * e ? 1 : 0;
    if (m < e) CHECK(info.path == StepPath::kMinimiser);
    if (m > 2 * e) CHECK(info.path == StepPath::kUnconstrained);
  }
  CHECK(within_error >= 3);  // the test really probes the margin
  CHECK(clear >= 3);
}

// Workspace::previous_thrust is the caller's to write (mpc_step.hpp): whatever it holds, the step
// treats a non-finite entry as the trim thrust, clamps every entry into the absolute bounds, and
// returns a thrust within the bounds and within Δ of that sanitised value.
TEST_CASE("Step: a caller-written previous thrust is sanitised (koch2017_lagged, rate limit 25 N)") {
  const auto& p = lag::problem();
  for (const double bad : {80.0, -80.0, 1e300, -1e300, kInf, -kInf, kNaN, 50.0, -50.0}) {
    CAPTURE(bad);
    auto workspace = std::make_unique<lag::Workspace>();
    lag::Reset(*workspace);
    lag::StateVector x = lag::StateVector::Zero();
    x.tail<6>() = Eigen::Map<const lag::InputVector>(p.trim_input);
    x(10) = 0.05;  // a pitch error: a constrained step with nonzero thrust changes
    lag::InputVector thrust;
    REQUIRE(lag::Step(x, lag::StateVector::Zero(), lag::PreviewMatrix::Zero(), *workspace, thrust).status !=
            SolveStatus::kInvalidInput);
    workspace->previous_thrust.setConstant(bad);
    const auto info = lag::Step(x, lag::StateVector::Zero(), lag::PreviewMatrix::Zero(), *workspace, thrust);
    CHECK(info.status != SolveStatus::kInvalidInput);
    for (int i = 0; i < 6; ++i) {
      CAPTURE(i);
      const double sanitised = std::isfinite(bad) ? std::min(50.0, std::max(-50.0, bad)) : p.trim_input[i];
      CHECK(std::isfinite(thrust(i)));
      CHECK(thrust(i) >= p.input_lower[i]);
      CHECK(thrust(i) <= p.input_upper[i]);
      CHECK(std::abs(thrust(i) - sanitised) <= p.rate_limit[i]);
    }
    CHECK(workspace->previous_thrust == thrust);  // nothing latched: the next step starts from it
    lag::InputVector next;
    (void)lag::Step(x, lag::StateVector::Zero(), lag::PreviewMatrix::Zero(), *workspace, next);
    CHECK((next - thrust).cwiseAbs().maxCoeff() <= 25.0);
  }
}

// Stage j of the plan is boxed by the reachable set F[k−1] ± (j+1)Δ intersected with the absolute
// bounds (docs/solver.md, "Rate limits"); stage 0's box is what makes |F[k] − F[k−1]| ≤ Δ exact.
TEST_CASE("Step: every stage of the plan is boxed by the set reachable from the previous thrust") {
  const auto& p = lag::problem();
  auto workspace = std::make_unique<lag::Workspace>();
  lag::Reset(*workspace);
  lag::StateVector x = lag::StateVector::Zero();
  x.tail<6>() = Eigen::Map<const lag::InputVector>(p.trim_input);
  x(8) = 0.4;  // a depth error of 0.4 m: the heave thrusters move towards their limits
  lag::InputVector thrust;
  for (int k = 0; k < 3; ++k) {
    const lag::InputVector previous = workspace->has_previous_thrust ? lag::InputVector(workspace->previous_thrust)
                                                                      : Eigen::Map<const lag::InputVector>(p.trim_input);
    REQUIRE(lag::Step(x, lag::StateVector::Zero(), lag::PreviewMatrix::Zero(), *workspace, thrust).status !=
            SolveStatus::kInvalidInput);
    for (int j = 0; j < lag::kHorizon; ++j) {
      for (int i = 0; i < 6; ++i) {
        const double reach = (j + 1) * p.rate_limit[i];
        CHECK(workspace->lower(j * 6 + i) == std::max(p.input_lower[i], previous(i) - reach) - p.trim_input[i]);
        CHECK(workspace->upper(j * 6 + i) == std::min(p.input_upper[i], previous(i) + reach) - p.trim_input[i]);
      }
    }
    CHECK((thrust - previous).cwiseAbs().maxCoeff() <= 25.0);
  }
}

TEST_CASE("Step: the stage boxes tell (j+1)Δ from Δ (koch2017_lagged, ±50 N, Δ = 25 N, trim up to 29 N)") {
  // From the trim, stage 1 may reach trim ± 50 N, which the absolute bounds clip only on the
  // heave thrusters: the other four stages-1 boxes differ from trim ± 25 N, so the check above
  // has cases where a one-Δ box would fail it.
  const auto& p = lag::problem();
  int discriminating = 0;
  for (int i = 0; i < 6; ++i) {
    const double two = std::max(p.input_lower[i], p.trim_input[i] - 2 * p.rate_limit[i]);
    const double one = std::max(p.input_lower[i], p.trim_input[i] - p.rate_limit[i]);
    discriminating += two != one ? 1 : 0;
  }
  CHECK(discriminating >= 4);
}

// A warm start that is not finite (memory corruption, a caller's write) is not used: the step is
// the cold step, and the status says nothing is wrong with the inputs.
TEST_CASE("Step: a corrupt warm start is dropped, the step equals the cold step") {
  const auto& g = ctl::problem();
  (void)g;
  auto workspace = std::make_unique<ctl::Workspace>();
  auto cold = std::make_unique<ctl::Workspace>();
  ctl::StateVector x = ctl::StateVector::Zero();
  x(10) = 0.2;
  ctl::InputVector thrust, cold_thrust;
  for (const double bad : {kNaN, kInf, 1e300}) {
    CAPTURE(bad);
    ctl::Reset(*workspace);
    REQUIRE(ctl::Step(x, ctl::StateVector::Zero(), ctl::PreviewMatrix::Zero(), *workspace, thrust).path != StepPath::kUnconstrained);
    workspace->solution(7) = bad;
    // Only the warm start is under test: the solver's hot start (its working set from the first
    // step) would start the second solve elsewhere.
    runtime::ForgetHotStart(workspace->solver);
    const auto info = ctl::Step(x, ctl::StateVector::Zero(), ctl::PreviewMatrix::Zero(), *workspace, thrust);
    ctl::Reset(*cold);
    const auto cold_info = ctl::Step(x, ctl::StateVector::Zero(), ctl::PreviewMatrix::Zero(), *cold, cold_thrust);
    CHECK(info.status == cold_info.status);
    CHECK(info.status != SolveStatus::kInvalidInput);
    CHECK(thrust == cold_thrust);
    CHECK(info.face_solves == cold_info.face_solves);  // no warm-face attempt
  }
}

// Large cancelling states (|x| = |x_ref| up to 1e6, valid inputs) near saturation: the step's
// bound must hold against the exact optimum, and the linear-term path must not be seeded with a
// minimiser whose error is large against the tolerance (that seed sent Phase 2's result into
// Phase 3 on 708 of 1 604 such steps).
TEST_CASE("Step: huge cancelling states near saturation: the bound holds and no step needs Phase 3") {
  const auto& p = ctl::problem();
  auto workspace = std::make_unique<ctl::Workspace>();
  int steps = 0, checked = 0, phase3 = 0;
  for (const double position : {1e3, 1e4, 1e5, 1e6}) {
    for (double theta = 0.06; theta < 0.16; theta += 0.004) {
      ctl::StateVector x = ctl::StateVector::Zero(), reference = ctl::StateVector::Zero();
      x(6) = reference(6) = position;
      x(7) = reference(7) = -position;
      x(10) = theta;
      ctl::Reset(*workspace);
      ctl::InputVector thrust;
      const auto info = ctl::Step(x, reference, ctl::PreviewMatrix::Zero(), *workspace, thrust);
      ++steps;
      CAPTURE(position);
      CAPTURE(theta);
      CHECK(info.status != SolveStatus::kInvalidInput);
      CHECK(info.status != SolveStatus::kMaxIterations);
      phase3 += info.gradient_iterations > 0 ? 1 : 0;
      if (steps % 5 == 0 && info.path != StepPath::kUnconstrained) {
        const testing::LongVector exact =
            testing::ReferenceBoxQp(testing::HessianOf(p), testing::ExactLinearTerm(p, x, reference, ctl::PreviewMatrix::Zero()),
                                    workspace->lower.cast<double>(), workspace->upper.cast<double>(), workspace->solution);
        const double distance = static_cast<double>((workspace->solution.cast<long double>() - exact).norm());
        CAPTURE(distance);
        CAPTURE(info.optimality);
        CHECK(distance <= info.optimality);
        ++checked;
      }
    }
  }
  CHECK(phase3 == 0);
  CHECK(checked >= 10);
}

// The certificate constants of every controller against the data it stores: μ ≤ λ_min(H),
// L ≥ λ_max(H) and ‖H‖∞ bound of the H in the controller's own scalar (for float: of the float H,
// not of the double H it was rounded from), the workspace size the header asserts.
template <typename Problem>
void CheckCertificateConstants(const Problem& p, const char* name) {
  CAPTURE(name);
  constexpr int nz = Problem::kNumDecisionVariables;
  Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic> h(nz, nz);
  long double row_sum_max = 0.0L;
  for (int i = 0; i < nz; ++i) {
    long double row_sum = 0.0L;
    for (int j = 0; j < nz; ++j) {
      h(i, j) = static_cast<long double>(p.hessian[i * nz + j]);
      row_sum += std::fabs(h(i, j));
    }
    row_sum_max = std::max(row_sum_max, row_sum);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>> eigen(h, Eigen::EigenvaluesOnly);
  CHECK(static_cast<long double>(p.eigenvalue_min) <= eigen.eigenvalues().minCoeff());
  CHECK(static_cast<long double>(p.eigenvalue_max) >= eigen.eigenvalues().maxCoeff());
  CHECK(static_cast<long double>(p.hessian_norm) >= row_sum_max);
  // Tight, too: within 1e-6 relative of the float/double truth (a loose bound would be useless).
  CHECK(static_cast<long double>(p.eigenvalue_min) >= eigen.eigenvalues().minCoeff() * (1.0L - 1e-6L));
  CHECK(static_cast<long double>(p.eigenvalue_max) <= eigen.eigenvalues().maxCoeff() * (1.0L + 1e-6L));
}

TEST_CASE("Generated controllers: the certificate constants bound the stored H's spectrum and norm") {
  CheckCertificateConstants(generated::koch2017::problem(), "koch2017");
  CheckCertificateConstants(generated::koch2017_float::problem(), "koch2017_float");
  CheckCertificateConstants(generated::koch2017_lagged::problem(), "koch2017_lagged");
  CheckCertificateConstants(generated::koch2017_offset_free::problem(), "koch2017_offset_free");
  CheckCertificateConstants(generated::koch2017_offset_free_lagged::problem(), "koch2017_offset_free_lagged");
  CheckCertificateConstants(generated::bluerov2_heavy::problem(), "bluerov2_heavy");
  CheckCertificateConstants(generated::bluerov2_heavy_offset_free::problem(), "bluerov2_heavy_offset_free");
}


// Run-time bounds (MpcSetInputBounds): a thruster known to be dead gets exactly 0 N over the
// whole plan, and the plan is the optimum of the QP with that thruster fixed (the independent
// long-double primal active set of support/reference_box_qp.hpp), for every thruster of the
// thesis controller and of the rate-limited one; invalid bounds change nothing.
TEST_CASE("Step: run-time input bounds: a dead thruster gets 0 N and the others take its share") {
  const auto check = [](const auto& p, auto& workspace, auto step, int dead) {
    using Problem = std::decay_t<decltype(p)>;
    constexpr int nu = Problem::kNumInputs, nz = Problem::kNumDecisionVariables;
    typename Problem::InputVector lower = Eigen::Map<const typename Problem::InputVector>(p.input_lower);
    typename Problem::InputVector upper = Eigen::Map<const typename Problem::InputVector>(p.input_upper);
    lower(dead) = 0.0;
    upper(dead) = 0.0;
    REQUIRE(runtime::MpcSetInputBounds(p, workspace, lower, upper) == SolveStatus::kConverged);
    using StateVector = typename Problem::StateVector;
    using PreviewMatrix = typename Problem::PreviewMatrix;
    StateVector x = StateVector::Zero();
    if constexpr (Problem::kNumStates > 12) x.template tail<nu>() = Eigen::Map<const typename Problem::InputVector>(p.trim_input);
    x.template segment<6>(6) << 0.05, -0.04, 0.05, 0.0, 0.03, -0.03;  // a pose error on every axis: every thruster works
    typename Problem::InputVector thrust;
    for (int k = 0; k < 3; ++k) {
      const auto info = step(x, workspace, thrust);
      REQUIRE(info.status == SolveStatus::kConverged);
      CHECK(thrust(dead) == 0.0);
      for (int i = 0; i < nu; ++i) {
        CHECK(thrust(i) >= p.input_lower[i]);
        CHECK(thrust(i) <= p.input_upper[i]);
      }
      for (int j = 0; j < Problem::kHorizon; ++j) CHECK(workspace.solution(j * nu + dead) == doctest::Approx(-p.trim_input[dead]).epsilon(1e-12));
    }
    // The last plan against the reference optimum of the same QP (the step's own boxes, whose
    // construction the tests above check; the dead thruster's entries fixed at −F_trim).
    const Eigen::VectorXd lb = workspace.lower.template cast<double>(), ub = workspace.upper.template cast<double>();
    for (int j = 0; j < Problem::kHorizon; ++j) {
      CHECK(lb(j * nu + dead) == -p.trim_input[dead]);
      CHECK(ub(j * nu + dead) == -p.trim_input[dead]);
    }
    StateVector ref = StateVector::Zero();
    if constexpr (Problem::kNumStates > 12) ref.template tail<nu>() = Eigen::Map<const typename Problem::InputVector>(p.trim_input);
    const testing::LongVector f = testing::ExactLinearTerm(p, x, ref, PreviewMatrix::Zero().eval());
    const testing::LongVector exact = testing::ReferenceBoxQp(testing::HessianOf(p), f, lb, ub, Eigen::VectorXd::Zero(nz));
    const double error = static_cast<double>((exact - workspace.solution.template cast<long double>()).norm());
    CAPTURE(dead);
    CHECK(error <= p.tolerance);
    // Without the bounds, the same state asks that thruster for thrust: the case is not void.
    runtime::MpcClearInputBounds(workspace);
    typename Problem::InputVector free_thrust;
    REQUIRE(step(x, workspace, free_thrust).status != SolveStatus::kInvalidInput);
    CHECK(std::abs(free_thrust(dead)) > 0.5);
    return error;
  };
  double worst = 0.0;
  for (int dead = 0; dead < 6; ++dead) {
    auto w = std::make_unique<ctl::Workspace>();
    ctl::Reset(*w);
    worst = std::max(worst, check(ctl::problem(), *w, [](const auto& x, auto& ws, auto& u) {
      return ctl::Step(x, ctl::StateVector::Zero(), ctl::PreviewMatrix::Zero(), ws, u); }, dead));
    auto l = std::make_unique<lag::Workspace>();
    lag::Reset(*l);
    worst = std::max(worst, check(lag::problem(), *l, [](const auto& x, auto& ws, auto& u) {
      lag::StateVector ref = lag::StateVector::Zero();
      ref.tail<6>() = Eigen::Map<const lag::InputVector>(lag::problem().trim_input);
      return lag::Step(x, ref, lag::PreviewMatrix::Zero(), ws, u); }, dead));
  }
  MESSAGE("dead thruster: worst |U - U*| against the reference ", worst, " N");

  // Invalid bounds are refused and change nothing.
  const auto& p = ctl::problem();
  auto w = std::make_unique<ctl::Workspace>();
  ctl::Reset(*w);
  ctl::InputVector lower = ctl::InputVector::Constant(-10.0), upper = ctl::InputVector::Constant(10.0);
  REQUIRE(runtime::MpcSetInputBounds(p, *w, lower, upper) == SolveStatus::kConverged);
  for (const auto& [low, high] : {std::pair{kNaN, 1.0}, std::pair{2.0, 1.0}, std::pair{60.0, 70.0}, std::pair{-kInf, 0.0}}) {
    ctl::InputVector bad_lower = lower, bad_upper = upper;
    bad_lower(2) = low;
    bad_upper(2) = high;
    CHECK(runtime::MpcSetInputBounds(p, *w, bad_lower, bad_upper) == SolveStatus::kInvalidInput);
    CHECK(w->input_lower_now == lower);
    CHECK(w->input_upper_now == upper);
  }
  // Bounds wider than the spec's are clipped to them.
  REQUIRE(runtime::MpcSetInputBounds(p, *w, ctl::InputVector::Constant(-500.0), ctl::InputVector::Constant(500.0)) == SolveStatus::kConverged);
  for (int i = 0; i < 6; ++i) {
    CHECK(w->input_lower_now(i) == p.input_lower[i]);
    CHECK(w->input_upper_now(i) == p.input_upper[i]);
  }
}

// The solver's hot start across samples (BoxQpSettings::hot_start, on in the step): a sample
// whose QP is the last one's (a held saturated state) starts from the part of the last working
// set that the shifted plan still predicts (measured: 23 iterations where cold needs 38); Reset()
// forgets it; the thrust agrees with the cold step's to the tolerance.
// The float controller's constrained steps end in Phase 3 here (its 0.1 N tolerance is below what
// the float estimate of Phase 2's point reaches, docs/solver.md §6): no working set to carry, so
// only the agreement is checked for it.
template <typename Controller>
void CheckHotStartAcrossSamples(double tolerance, bool expect_hot) {
  CAPTURE(Controller::kName);
  using State = typename Controller::StateVector;
  auto workspace = std::make_unique<typename Controller::Workspace>();
  auto cold = std::make_unique<typename Controller::Workspace>();
  State x = State::Zero();
  x(6) = 1.5;   // 1.5 m north and 15° pitch off station: 34 bounds active
  x(10) = 0.26;
  typename Controller::PreviewMatrix preview = Controller::PreviewMatrix::Zero();
  preview.row(4).setConstant(20.0);  // a known pitch moment
  typename Controller::InputVector thrust, cold_thrust;
  Controller::Reset(*workspace);
  const auto first = Controller::Step(x, State::Zero(), preview, *workspace, thrust);
  CHECK(!first.hot_start_accepted);
  REQUIRE((first.phase == runtime::SolvePhase::kDualActiveSet) == expect_hot);
  const auto second = Controller::Step(x, State::Zero(), preview, *workspace, thrust);
  CHECK(second.hot_start_accepted == expect_hot);
  CHECK(second.status == SolveStatus::kConverged);
  Controller::Reset(*cold);
  const auto cold_info = Controller::Step(x, State::Zero(), preview, *cold, cold_thrust);
  CHECK(!cold_info.hot_start_accepted);
  CHECK(cold_info.newton_iterations > 10);
  if (expect_hot) CHECK(second.newton_iterations * 4 <= cold_info.newton_iterations * 3);
  CHECK((thrust - cold_thrust).template cast<double>().norm() <= 2 * tolerance);
  Controller::Reset(*workspace);
  CHECK(!Controller::Step(x, State::Zero(), preview, *workspace, thrust).hot_start_accepted);
}

TEST_CASE("Step: the hot start carries the working set across samples, and Reset() forgets it (koch2017, koch2017_float)") {
  // The plans' error bounds are the controllers' tolerances (1e-6 N, 0.1 N): two plans within
  // them differ by at most their sum; the thrust is a part of the plan.
  CheckHotStartAcrossSamples<generated::koch2017::Descriptor>(1e-6, true);
  CheckHotStartAcrossSamples<generated::koch2017_float::Descriptor>(0.1, false);
}

}  // namespace
}  // namespace holdfast
