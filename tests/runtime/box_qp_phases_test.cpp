// Each solver phase reached and shown to do its job: the Phase 1 refinement, the face solve after
// a Phase 2 cap, Phase 3's face solves, the skip of a numerically dependent bound, the rounding
// term of the double certificate, and sizes beyond Eigen's stack-allocation limit.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "../../bench/qp_instances.hpp"
#include "holdfast/runtime/box_qp.hpp"
#include "random_box_qp.hpp"
#include "support/reference_box_qp.hpp"

namespace holdfast::runtime {
namespace {

const std::vector<qp_data::QpInstance>& Instances() {
  static const std::vector<qp_data::QpInstance> all =
      qp_data::LoadAllQpInstances(std::string(HOLDFAST_TEST_DATA_DIR) + "/qp");
  return all;
}

const qp_data::QpOffline& Offline() {
  static const qp_data::QpOffline offline = qp_data::ComputeOffline(Instances().front().hessian);
  return offline;
}

BoxQpData<double, 60> ThesisData() {
  const auto& off = Offline();
  return MakeBoxQpData<double, 60>(off.hessian.data(), off.inverse_hessian.data(), off.min_eigenvalue,
                                   off.max_eigenvalue, off.hessian_norm);
}

const qp_data::QpInstance& Instance(const std::string& name) {
  for (const auto& qp : Instances()) {
    if (qp.name == name) return qp;
  }
  throw std::runtime_error("no instance " + name);
}

qp_data::Vector ShiftByOneStage(const qp_data::Vector& u) {
  qp_data::Vector shifted = u;
  shifted.head(54) = u.tail(54);
  return shifted;
}

// The stored solutions are exact to ≈ 1e-10 N (tests/data/qp/README.md), far below the 1e-6 N
// tolerance, so ‖U − U*‖ ≤ bound + 1e-9 must hold.
constexpr double kInstanceError = 1e-9;

// The Newton cap is the dual active set's own budget: a warm start whose face is wrong, and the
// face solves, do not use it. With the cap at exactly what the cold solve needs, the shifted warm
// start must converge too; one short, the face the last point is on is solved once and finishes.
TEST_CASE("SolveBoxQp: a Newton cap of exactly the cold count, or one short, still converges on every recovery instance") {
  const auto data = ThesisData();
  auto workspace = std::make_unique<BoxQpWorkspace<double, 60>>();
  for (const auto& qp : Instances()) {
    if (qp.num_active < 10) continue;
    CAPTURE(qp.name);
    qp_data::Vector u;
    const SolveInfo cold = SolveBoxQp<double, 60>(data, qp.linear, qp.lower, qp.upper, nullptr, BoxQpSettings<double>{},
                                                  *workspace, u);
    REQUIRE(cold.status == SolveStatus::kConverged);
    REQUIRE(cold.gradient_iterations == 0);
    const qp_data::Vector shifted = ShiftByOneStage(qp.solution);
    for (const int short_by : {0, 1}) {
      CAPTURE(short_by);
      BoxQpSettings<double> settings;
      settings.max_newton_iterations = cold.newton_iterations - short_by;
      for (const bool warm : {false, true}) {
        CAPTURE(warm);
        const SolveInfo info = SolveBoxQp<double, 60>(data, qp.linear, qp.lower, qp.upper,
                                                      WarmStart<double, 60>(warm ? shifted.data() : nullptr),
                                                      settings, *workspace, u);
        CHECK(info.status == SolveStatus::kConverged);
        CHECK(info.newton_iterations <= settings.max_newton_iterations);
        CHECK(info.gradient_iterations == 0);  // finished by Phase 2 or the face solve after its cap
        CHECK((u - qp.solution).norm() <= info.optimality + kInstanceError);
      }
    }
  }
}

// Starved far below what they need (5 of 9–29 iterations), the recovery instances reach Phase 3:
// its gradient iterations identify the face, and the face solves every `newton_attempt_period`
// iterations finish the solve long before the gradient method alone could (≈ 1800 iterations
// for 1e-5 N on these QPs, docs/solver.md §5).
TEST_CASE("SolveBoxQp: Phase 3's Newton attempts finish recovery solves whose Phase 2 was starved to 5 iterations") {
  const auto data = ThesisData();
  auto workspace = std::make_unique<BoxQpWorkspace<double, 60>>();
  BoxQpSettings<double> settings;
  settings.max_newton_iterations = 5;
  for (const char* name : {"stress_t01.80", "stress_t02.40", "stress_t02.80", "stress_t03.20"}) {
    CAPTURE(name);
    const auto& qp = Instance(name);
    qp_data::Vector u;
    const SolveInfo info = SolveBoxQp<double, 60>(data, qp.linear, qp.lower, qp.upper, nullptr, settings, *workspace, u);
    CAPTURE(info.gradient_iterations);
    CAPTURE(info.face_solves);
    CHECK(info.status == SolveStatus::kConverged);
    CHECK(info.newton_iterations == 5);
    CHECK(info.gradient_iterations >= settings.newton_attempt_period);
    CHECK(info.gradient_iterations < settings.max_gradient_iterations);
    CHECK(info.gradient_iterations % settings.newton_attempt_period == 0);  // finished at an attempt
    CHECK((u - qp.solution).norm() <= info.optimality + kInstanceError);
  }
}

// Phase 1's Newton correction U ← U − M v: in float the first certificate of −M f usually misses
// the tolerance (the rounding of M f), and one correction is what certifies it.
TEST_CASE("SolveBoxQp<float>: the Phase 1 refinement certifies the unconstrained instances without Phase 3") {
  const auto& off = Offline();
  const Eigen::Matrix<float, 60, 60> h = off.hessian.cast<float>();
  const Eigen::Matrix<float, 60, 60> m = off.inverse_hessian.cast<float>();
  const auto data = MakeBoxQpData<float, 60>(h.data(), m.data(), float(off.min_eigenvalue * 0.99),
                                             float(off.max_eigenvalue * 1.01), 0.0f);
  auto workspace = std::make_unique<BoxQpWorkspace<float, 60>>();
  int refined = 0;
  for (const auto& qp : Instances()) {
    if (qp.num_active != 0) continue;
    CAPTURE(qp.name);
    const Eigen::Matrix<float, 60, 1> f = qp.linear.cast<float>(), lb = qp.lower.cast<float>(), ub = qp.upper.cast<float>();
    Eigen::Matrix<float, 60, 1> u;
    const SolveInfo info = SolveBoxQp<float, 60>(data, f, lb, ub, nullptr, BoxQpSettings<float>{}, *workspace, u);
    CHECK(info.status == SolveStatus::kConverged);
    CHECK(info.gradient_iterations == 0);
    CHECK(info.newton_iterations == 0);
    refined += info.face_solves;
  }
  CHECK(refined >= 10);  // measured: the pitch instances need it (docs/solver.md §3)
}

// A bound whose Schur complement is below the pivot floor (numerically dependent on the working
// set) is skipped; the other violated bounds are still added. Variables 0 and 1 are nearly the
// same direction (H = [[1, 1 − δ], [1 − δ, 1]] ⊕ [1], δ = 1e-15): once bound 0 is active, bound 1
// has a Schur complement ≈ 2δ·M_11, far below 64ε·M_11. Variable 2 violates its bound by so
// little (1e-8) that its dual gain is the smallest: it is the last candidate, after the
// dependent one.
TEST_CASE("RunDualActiveSet: a numerically dependent candidate is skipped, not the end of Phase 2") {
  constexpr int kN = 3;
  const double delta = 1e-15;
  Eigen::Matrix<double, kN, kN> h;
  h << 1.0, 1.0 - delta, 0.0, 1.0 - delta, 1.0, 0.0, 0.0, 0.0, 1.0;
  const Eigen::Matrix<double, kN, kN> m = h.inverse();
  const auto data = MakeBoxQpData<double, kN>(h.data(), m.data(), delta / 2, 2.0, 2.0);
  // U_unc = (5, 5, 1 + 1e-8) violates every upper bound 1.
  Eigen::Matrix<double, kN, 1> u_unc = Eigen::Matrix<double, kN, 1>::Constant(5.0);
  u_unc(2) = 1.0 + 1e-8;
  const Eigen::Matrix<double, kN, 1> lb = Eigen::Matrix<double, kN, 1>::Constant(-1.0), ub = -lb;
  auto w = std::make_unique<BoxQpWorkspace<double, kN>>();
  w->unconstrained = u_unc;
  w->best_bound = std::numeric_limits<double>::infinity();
  SolveInfo info;
  const detail::RoundingAllowance<double, kN> allowance = detail::MakeRoundingAllowance<double, kN>(data);
  detail::StartFromEmptySet<double, kN>(data, detail::ConstView<double, kN>(lb.data()), detail::ConstView<double, kN>(ub.data()), *w);
  (void)detail::RunDualActiveSet<double, kN>(data, allowance, detail::LinearTerm<double, kN>{}, detail::ConstView<double, kN>(lb.data()),
                                             detail::ConstView<double, kN>(ub.data()), 1e-6, 10, *w, info);
  // Bound 2 (independent of the pair) is active at the end, whatever became of the pair.
  CHECK(w->side[2] == kAtUpper);
  CHECK(w->face_solution(2) == 1.0);
  CHECK(info.newton_iterations >= 2);
}

// In double the certificate covers the rounding of g = HU + f. A QP shifted far from the origin
// (bounds + s, f − H s, |s| = 1e5) makes that rounding ≈ 1e-16·|H||U|/μ ≈ 1e-6 or more; the
// bound must still hold against the exact optimum of the stored problem (the long-double
// reference, support/reference_box_qp.hpp), and the solver must say it cannot reach 1e-6
// (kSolvedInaccurate) instead of spinning to its caps.
TEST_CASE("SolveBoxQp<double>: the certificate covers the rounding of the gradient on a QP far from the origin") {
  std::mt19937 rng(41);
  auto workspace = std::make_unique<BoxQpWorkspace<double, 30>>();
  int inaccurate = 0;
  for (int trial = 0; trial < 20; ++trial) {
    CAPTURE(trial);
    auto qp = test::MakeRandomBoxQp<30>(rng, 1e4, trial % 15);
    const double shift = 1e5;
    const Eigen::Matrix<double, 30, 1> f =
        (qp->linear.cast<long double>() - qp->hessian.cast<long double>() * Eigen::Matrix<long double, 30, 1>::Constant(shift))
            .cast<double>();
    const Eigen::Matrix<double, 30, 1> lb = (qp->lower.array() + shift).matrix(), ub = (qp->upper.array() + shift).matrix();
    Eigen::Matrix<double, 30, 1> u;
    const SolveInfo info = SolveBoxQp<double, 30>(qp->Data(), f, lb, ub, nullptr, BoxQpSettings<double>{}, *workspace, u);
    const testing::LongVector exact = testing::ReferenceBoxQp(qp->hessian, f.cast<long double>(), lb, ub, u);
    const double distance = static_cast<double>((u.cast<long double>() - exact).norm());
    CAPTURE(info.optimality);
    CAPTURE(distance);
    CHECK(info.status != SolveStatus::kMaxIterations);
    inaccurate += info.status == SolveStatus::kSolvedInaccurate ? 1 : 0;
    // The reference is exact to ≈ cond(H)·ε_long·|U| ≈ 1e-10 here.
    CHECK(distance <= info.optimality + 1e-9);
  }
  CHECK(inaccurate > 0);  // at |U| ≈ 1e5 the rounding alone exceeds 1e-6: reported, not hidden
}

// The certificate at any feasible point, not only at the solver's: for points at distances from
// 1e-6 to 1e-1 around the exact optimum (projected onto the box), the bound must be at least the
// distance. (It can be far larger: a variable moved off its bound turns its multiplier into
// projected gradient.)
TEST_CASE("Certify: at any feasible point the bound is at least the distance to the optimum") {
  std::mt19937 rng(2027);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto w = std::make_unique<BoxQpWorkspace<double, 40>>();
  int within_ten_times = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const double condition = trial % 2 ? 1e2 : 1e4;
    const auto qp = test::MakeRandomBoxQp<40>(rng, condition, trial % 20);
    const auto data = qp->Data();
    const auto allowance = detail::MakeRoundingAllowance<double, 40>(data);
    const detail::LinearTerm<double, 40> f{qp->linear.data()};
    const detail::ConstView<double, 40> lb(qp->lower.data()), ub(qp->upper.data());
    for (const double radius : {1e-6, 1e-4, 1e-2, 1e-1}) {
      WorkVector<double, 40> u;
      for (int i = 0; i < 40; ++i) u(i) = qp->solution(i) + radius * normal(rng);
      u = u.cwiseMax(lb).cwiseMin(ub);
      WorkVector<double, 40> g;
      const auto c = detail::Certify<double, 40>(data, allowance, f, u, lb, ub, 0.0, g, *w);  // tolerance 0: both forms
      const double distance = (Eigen::Matrix<double, 40, 1>(u) - qp->solution).norm();
      CAPTURE(trial);
      CAPTURE(radius);
      CAPTURE(distance);
      CAPTURE(c.bound);
      // The stored U* is exact to ≈ cond·1e-16·|H U*| (random_box_qp.hpp): 1e-11 covers it.
      CHECK(distance <= c.bound + 1e-11);
      within_ten_times += c.bound <= 10 * distance ? 1 : 0;
    }
  }
  CHECK(within_ten_times >= 10);  // not vacuous: on the unconstrained-face points the bound is close
}

// Sizes past Eigen's default EIGEN_STACK_ALLOCATION_LIMIT (128 KiB: ≈ 126 double variables for a
// fixed-size Nz×Nz matrix) compile and solve: the workspace holds R, P and T as arrays.
TEST_CASE("SolveBoxQp: 240 variables (the generator's limit) in double and float") {
  std::mt19937 rng(240);
  const auto qp = test::MakeRandomBoxQp<240>(rng, 1e3, 120);
  auto workspace = std::make_unique<BoxQpWorkspace<double, 240>>();
  Eigen::Matrix<double, 240, 1> u;
  const SolveInfo info = SolveBoxQp<double, 240>(qp->Data(), qp->linear, qp->lower, qp->upper, nullptr,
                                                 [] {
                                                   BoxQpSettings<double> s;
                                                   s.max_newton_iterations = 400;
                                                   return s;
                                                 }(),
                                                 *workspace, u);
  CHECK(info.status == SolveStatus::kConverged);
  CHECK((u - qp->solution).norm() <= info.optimality + 1e-9);

  const Eigen::MatrixXf h = qp->hessian.cast<float>(), m = qp->inverse_hessian.cast<float>();
  const auto data = MakeBoxQpData<float, 240>(h.data(), m.data(), float(qp->min_eigenvalue * 0.999),
                                              float(qp->max_eigenvalue * 1.001), 0.0f);
  auto float_workspace = std::make_unique<BoxQpWorkspace<float, 240>>();
  const Eigen::Matrix<float, 240, 1> f = qp->linear.cast<float>(), lb = qp->lower.cast<float>(), ub = qp->upper.cast<float>();
  Eigen::Matrix<float, 240, 1> uf;
  BoxQpSettings<float> settings;
  settings.max_newton_iterations = 400;
  const SolveInfo float_info = SolveBoxQp<float, 240>(data, f, lb, ub, nullptr, settings, *float_workspace, uf);
  CHECK(float_info.status == SolveStatus::kConverged);
  CHECK((uf.cast<double>() - qp->solution).norm() <= 5e-2);  // float: ≈ κ·ε_f·‖U‖ (docs/solver.md §6)
  CHECK(sizeof(BoxQpWorkspace<double, 240>) == BoxQpWorkspaceBytes(240, sizeof(double)));
}

// SolveInfo::phase is the last phase that ran, warm_face_accepted whether Phase 2a's guess was
// the optimal face. One instance per phase, and the counters that go with it.
TEST_CASE("SolveInfo: phase and warm_face_accepted name the phase that ended each solve") {
  const auto data = ThesisData();
  auto workspace = std::make_unique<BoxQpWorkspace<double, 60>>();
  qp_data::Vector u;
  const auto solve = [&](const qp_data::QpInstance& qp, const double* warm, const BoxQpSettings<double>& settings) {
    const SolveInfo info = SolveBoxQp<double, 60>(data, qp.linear, qp.lower, qp.upper, WarmStart<double, 60>(warm),
                                                  settings, *workspace, u);
    CHECK(info.status != SolveStatus::kInvalidInput);
    if (info.status == SolveStatus::kConverged) CHECK((u - qp.solution).norm() <= info.optimality + kInstanceError);
    return info;
  };
  int unconstrained = 0, warm_accepted = 0, warm_rejected = 0, dual = 0, after_cap = 0, projection = 0, gradient = 0;
  for (const auto& qp : Instances()) {
    CAPTURE(qp.name);
    const SolveInfo cold = solve(qp, nullptr, BoxQpSettings<double>{});
    CHECK_FALSE(cold.warm_face_accepted);
    if (qp.num_active == 0) {
      CHECK(cold.phase == SolvePhase::kUnconstrained);
      CHECK(cold.newton_iterations == 0);
      ++unconstrained;
      continue;
    }
    CHECK(cold.phase == SolvePhase::kDualActiveSet);
    CHECK(cold.newton_iterations > 0);
    ++dual;
    // The exact solution as the guess: its face is the optimal one. Phase 2a solves a face whose
    // block (the smaller of its active and free sets, box_qp_face.hpp) is at most Nz/3 = 20;
    // beyond, the guess is not tried and Phase 2b runs.
    const SolveInfo exact = solve(qp, qp.solution.data(), BoxQpSettings<double>{});
    if (std::min(qp.num_active, 60 - qp.num_active) <= 20) {
      CHECK(exact.phase == SolvePhase::kWarmFace);
      CHECK(exact.warm_face_accepted);
      CHECK(exact.newton_iterations == 0);
      ++warm_accepted;
    } else {
      CHECK(exact.phase == SolvePhase::kDualActiveSet);
      CHECK_FALSE(exact.warm_face_accepted);
    }
    // Every variable at its upper bound: a wrong face, so Phase 2b finishes from the empty set.
    const qp_data::Vector wrong = qp.upper;
    const SolveInfo rejected = solve(qp, wrong.data(), BoxQpSettings<double>{});
    CHECK(rejected.phase == SolvePhase::kDualActiveSet);
    CHECK_FALSE(rejected.warm_face_accepted);
    CHECK(rejected.newton_iterations == cold.newton_iterations);
    ++warm_rejected;
    if (cold.newton_iterations >= 2) {
      BoxQpSettings<double> capped;
      capped.max_newton_iterations = 1;
      const SolveInfo info = solve(qp, nullptr, capped);
      // One short of the set: the face of the last point is solved; if that fails, Phase 3.
      CHECK((info.phase == SolvePhase::kFaceAfterCap || info.phase == SolvePhase::kFastGradient));
      CHECK(info.newton_iterations == 1);
      CHECK(info.face_solves >= 1);
      after_cap += info.phase == SolvePhase::kFaceAfterCap;
      gradient += info.phase == SolvePhase::kFastGradient;
    }
    BoxQpSettings<double> no_newton;
    no_newton.max_newton_iterations = 0;
    const SolveInfo info = solve(qp, nullptr, no_newton);
    CHECK((info.phase == SolvePhase::kProjection || info.phase == SolvePhase::kFastGradient));
    CHECK(info.newton_iterations == 0);
    CHECK((info.phase == SolvePhase::kFastGradient) == (info.gradient_iterations > 0));
    projection += info.phase == SolvePhase::kProjection;
    gradient += info.phase == SolvePhase::kFastGradient;
  }
  MESSAGE("phases: unconstrained ", unconstrained, ", dual active set ", dual, ", warm face accepted ", warm_accepted,
          " / rejected ", warm_rejected, ", face after a cap of 1 ", after_cap, ", projection ", projection,
          ", fast gradient ", gradient);
  CHECK(unconstrained > 0);
  CHECK(warm_accepted > 0);
  CHECK(after_cap > 0);
  CHECK(gradient > 0);
  // Invalid input: no phase ran.
  const auto& qp = Instances().front();
  qp_data::Vector bad = qp.linear;
  bad(3) = std::numeric_limits<double>::quiet_NaN();
  const SolveInfo invalid = SolveBoxQp<double, 60>(data, bad, qp.lower, qp.upper, nullptr, BoxQpSettings<double>{},
                                                   *workspace, u);
  CHECK(invalid.status == SolveStatus::kInvalidInput);
  CHECK(invalid.phase == SolvePhase::kNone);
  CHECK_FALSE(invalid.warm_face_accepted);
  CHECK(std::string(ToString(SolvePhase::kWarmFace)) == "warm_face");
}

}  // namespace
}  // namespace holdfast::runtime
