// SolveBoxQpFromMinimiser: the box QP given by its unconstrained minimiser (f = −H·minimiser),
// on seeded random problems with exactly known solutions, in every phase.
#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include <Eigen/Cholesky>
#include <doctest/doctest.h>

#include "holdfast/runtime/box_qp.hpp"
#include "random_box_qp.hpp"

namespace holdfast::runtime {
namespace {

template <int Nz>
using Vector = Eigen::Matrix<double, Nz, 1>;

// As in box_qp_test.cpp: the constructed U* is exact for the stored problem up to the rounding
// of f to double, which moves the optimum by less than this.
constexpr double kReferenceError = 1e-9;

// The caller's minimiser: U_unc = −H⁻¹f solved in long double (exact for the stored H and f to
// ≈ 1e-15 relative), rounded to double, plus an optional deliberate error; `distance` is its
// 2-norm distance to U_unc. The step's accounting (mpc_step.hpp) rests on this: the solution then
// lies within optimality + √(L/μ)·distance of the real U*.
template <int Nz>
struct CallerMinimiser {
  Vector<Nz> value;
  double distance = 0.0;
};

template <int Nz>
CallerMinimiser<Nz> MinimiserOf(const test::RandomBoxQp<Nz>& qp, double error_size, std::mt19937& rng) {
  const Eigen::Matrix<long double, Nz, Nz> h = qp.hessian.template cast<long double>();
  const Eigen::Matrix<long double, Nz, 1> exact = -h.llt().solve(qp.linear.template cast<long double>());
  std::normal_distribution<double> normal(0.0, error_size);
  CallerMinimiser<Nz> m;
  for (int i = 0; i < Nz; ++i) m.value(i) = static_cast<double>(exact(i)) + (error_size > 0 ? normal(rng) : 0.0);
  m.distance = static_cast<double>((m.value.template cast<long double>() - exact).norm());
  return m;
}

template <int Nz>
bool WithinBounds(const Vector<Nz>& u, const Vector<Nz>& lb, const Vector<Nz>& ub) {
  return u.allFinite() && (u.array() >= lb.array()).all() && (u.array() <= ub.array()).all();
}

/// Solves one problem from its minimiser and checks the status and the bound.
template <int Nz>
SolveInfo SolveAndCheck(const test::RandomBoxQp<Nz>& qp, const CallerMinimiser<Nz>& m, const Vector<Nz>* warm,
                        const BoxQpSettings<double>& settings, bool expect_converged) {
  auto workspace = std::make_unique<BoxQpWorkspace<double, Nz>>();
  Vector<Nz> u;
  const SolveInfo info =
      SolveBoxQpFromMinimiser<double, Nz>(qp.Data(), m.value, qp.lower, qp.upper,
                                          WarmStart<double, Nz>(warm != nullptr ? warm->data() : nullptr), settings,
                                          *workspace, u);
  CAPTURE(info.newton_iterations);
  CAPTURE(info.gradient_iterations);
  CAPTURE(info.optimality);
  CAPTURE(m.distance);
  CHECK(WithinBounds<Nz>(u, qp.lower, qp.upper));
  if (expect_converged) {
    CHECK(info.status == SolveStatus::kConverged);
    CHECK(info.optimality <= settings.tolerance);
  } else {
    CHECK(info.status == SolveStatus::kMaxIterations);
  }
  const double perturbation = std::sqrt(qp.max_eigenvalue / qp.min_eigenvalue) * m.distance;
  CHECK((u - qp.solution).norm() <= info.optimality + perturbation + kReferenceError);
  return info;
}

TEST_CASE("SolveBoxQpFromMinimiser: random QPs match the optimum within the bound plus the minimiser's error") {
  std::mt19937 rng(2026);
  const BoxQpSettings<double> settings;
  for (const double condition : {1e2, 1e4}) {
    for (const int active : {0, 1, 10, 20, 30, 47, 60}) {
      CAPTURE(condition);
      CAPTURE(active);
      for (int trial = 0; trial < 3; ++trial) {
        const auto qp = test::MakeRandomBoxQp<60>(rng, condition, active);
        const CallerMinimiser<60> rounded = MinimiserOf<60>(*qp, 0.0, rng);
        // Cold; warm from U* itself (Phase 2a: the dual branch for few bounds, the primal one for
        // many); warm from a wrong guess.
        SolveAndCheck<60>(*qp, rounded, nullptr, settings, true);
        SolveAndCheck<60>(*qp, rounded, &qp->solution, settings, true);
        Vector<60> guess = qp->solution;
        for (int i = 0; i < 60; i += 3) guess(i) = 0.5 * (qp->lower(i) + qp->upper(i));
        SolveAndCheck<60>(*qp, rounded, &guess, settings, true);
        // A minimiser off by ≈ 1e-4 per entry: the solution of the nearby QP, within the bound.
        SolveAndCheck<60>(*qp, MinimiserOf<60>(*qp, 1e-4, rng), nullptr, settings, true);
      }
    }
  }
}

TEST_CASE("SolveBoxQpFromMinimiser: with the warm face right, one small factorisation certifies it") {
  std::mt19937 rng(7);
  const BoxQpSettings<double> settings;
  for (const int active : {5, 50}) {  // the dual and the primal form of the face solve
    CAPTURE(active);
    const auto qp = test::MakeRandomBoxQp<60>(rng, 1e3, active);
    const SolveInfo info = SolveAndCheck<60>(*qp, MinimiserOf<60>(*qp, 0.0, rng), &qp->solution, settings, true);
    CHECK(info.face_solves == 1);  // the warm face, and nothing else
    CHECK(info.newton_iterations == 0);
    CHECK(info.gradient_iterations == 0);
  }
}

// Phase 3 needs f itself: in this mode it forms f = fl(−H·minimiser) once, and its face solves
// use the minimiser form.
TEST_CASE("SolveBoxQpFromMinimiser: the gradient phase (Newton off or capped) stays feasible and keeps the bound") {
  std::mt19937 rng(99);
  const auto qp = test::MakeRandomBoxQp<60>(rng, 1e3, 30);
  const CallerMinimiser<60> m = MinimiserOf<60>(*qp, 0.0, rng);
  BoxQpSettings<double> gradient_only;
  gradient_only.max_newton_iterations = 0;
  gradient_only.max_gradient_iterations = 50;
  const SolveInfo capped = SolveAndCheck<60>(*qp, m, nullptr, gradient_only, false);
  CHECK(capped.gradient_iterations == 50);
  // Phase 2 skipped: Phase 3 from the projection of the minimiser, its face solve at
  // iteration 10 finishes.
  BoxQpSettings<double> attempts;
  attempts.max_newton_iterations = 0;
  attempts.newton_attempt_period = 10;
  const SolveInfo finished = SolveAndCheck<60>(*qp, m, nullptr, attempts, true);
  CHECK(finished.gradient_iterations >= 10);
  CHECK(finished.gradient_iterations % 10 == 0);  // finished at an attempt
  CHECK(finished.newton_iterations == 0);
  CHECK(finished.face_solves >= 1);
  // Phase 2 starved (it needs ≈ 30): the face solve after its cap finishes, no Phase 3.
  BoxQpSettings<double> starved;
  starved.max_newton_iterations = 20;
  const SolveInfo after_cap = SolveAndCheck<60>(*qp, m, nullptr, starved, true);
  CHECK(after_cap.newton_iterations == 20);
  CHECK(after_cap.face_solves >= 1);
  CHECK(after_cap.gradient_iterations == 0);
}

TEST_CASE("SolveBoxQpFromMinimiser: a non-finite or huge minimiser gives kInvalidInput and the safe output") {
  std::mt19937 rng(3);
  const auto qp = test::MakeRandomBoxQp<20>(rng, 1e2, 5);
  const Vector<20> safe = Vector<20>::Zero().cwiseMax(qp->lower).cwiseMin(qp->upper);
  const BoxQpSettings<double> settings;
  auto workspace = std::make_unique<BoxQpWorkspace<double, 20>>();
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(), 1e11}) {
    CAPTURE(bad);
    Vector<20> minimiser = MinimiserOf<20>(*qp, 0.0, rng).value;
    minimiser(7) = bad;
    Vector<20> u;
    const SolveInfo info = SolveBoxQpFromMinimiser<double, 20>(qp->Data(), minimiser, qp->lower, qp->upper, nullptr,
                                                               settings, *workspace, u);
    CHECK(info.status == SolveStatus::kInvalidInput);
    CHECK(u == safe);
    CHECK(std::isinf(info.optimality));
  }
}

}  // namespace
}  // namespace holdfast::runtime
