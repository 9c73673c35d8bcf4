// SolveBoxQp on seeded random problems with exactly known solutions, and against brute force.
#include <array>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "holdfast/runtime/box_qp.hpp"
#include "random_box_qp.hpp"

namespace holdfast::runtime {
namespace {

template <int Nz>
bool WithinBounds(const Eigen::Matrix<double, Nz, 1>& u, const Eigen::Matrix<double, Nz, 1>& lb,
                  const Eigen::Matrix<double, Nz, 1>& ub) {
  return u.allFinite() && (u.array() >= lb.array()).all() && (u.array() <= ub.array()).all();
}

// The reference U* is exact for the stored problem up to the rounding of f to double; the
// resulting perturbation of the optimum is at most ‖M‖·|δf| ≈ condition · 1e-16 · ‖HU*‖, below
// 1e-10 for every case here. So ‖U − U*‖₂ must not exceed the reported bound by more than that.
constexpr double kReferenceError = 1e-9;

template <int Nz>
void CheckRandomProblems(double condition, int num_active, bool warm, int seed) {
  std::mt19937 rng(static_cast<unsigned>(seed));
  auto workspace = std::make_unique<BoxQpWorkspace<double, Nz>>();
  const BoxQpSettings<double> settings;
  for (int trial = 0; trial < 5; ++trial) {
    const auto qp = test::MakeRandomBoxQp<Nz>(rng, condition, num_active);
    const auto data = qp->Data();
    Eigen::Matrix<double, Nz, 1> u;
    // Warm start: the solution with a few components moved off their bounds (a wrong guess).
    Eigen::Matrix<double, Nz, 1> guess = qp->solution;
    for (int i = 0; i < Nz; i += 3) guess(i) = 0.5 * (qp->lower(i) + qp->upper(i));
    const SolveInfo info = SolveBoxQp<double, Nz>(data, qp->linear, qp->lower, qp->upper,
                                                  WarmStart<double, Nz>(warm ? guess.data() : nullptr), settings, *workspace, u);
    CAPTURE(trial);
    CAPTURE(info.newton_iterations);
    CAPTURE(info.gradient_iterations);
    CAPTURE(info.optimality);
    CHECK(WithinBounds<Nz>(u, qp->lower, qp->upper));
    CHECK(info.status == SolveStatus::kConverged);
    const double error = (u - qp->solution).norm();
    CHECK(info.optimality <= settings.tolerance);
    CHECK(error <= info.optimality + kReferenceError);  // the certificate is an upper bound
  }
}

TEST_CASE("SolveBoxQp: seeded random QPs match the constructed optimum within the certified bound") {
  for (const double condition : {1.0, 1e2, 1e5}) {
    CAPTURE(condition);
    SUBCASE("size 8") {
      for (const int active : {0, 3, 8}) {
        CAPTURE(active);
        CheckRandomProblems<8>(condition, active, false, 11 + active);
        CheckRandomProblems<8>(condition, active, true, 12 + active);
      }
    }
    SUBCASE("size 20") {
      for (const int active : {0, 5, 10, 15, 20}) {
        CAPTURE(active);
        CheckRandomProblems<20>(condition, active, false, 21 + active);
        CheckRandomProblems<20>(condition, active, true, 22 + active);
      }
    }
    SUBCASE("size 60") {
      for (const int active : {0, 1, 20, 30, 47, 60}) {
        CAPTURE(active);
        CheckRandomProblems<60>(condition, active, false, 61 + active);
        CheckRandomProblems<60>(condition, active, true, 62 + active);
      }
    }
  }
}

// Brute force, independent of the construction above: for n = 6 enumerate all 3⁶ assignments
// (free / at lb / at ub), solve each equality-constrained QP in long double, keep the one that
// satisfies the KKT conditions. The problems are generic random ones (unconstructed f, bounds).
template <int Nz>
Eigen::Matrix<long double, Nz, 1> BruteForceBoxQp(const Eigen::Matrix<double, Nz, Nz>& h,
                                                  const Eigen::Matrix<double, Nz, 1>& f,
                                                  const Eigen::Matrix<double, Nz, 1>& lb,
                                                  const Eigen::Matrix<double, Nz, 1>& ub, int& num_kkt) {
  using LongMatrix = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  using LongVector = Eigen::Matrix<long double, Eigen::Dynamic, 1>;
  const Eigen::Matrix<long double, Nz, Nz> hl = h.template cast<long double>();
  const Eigen::Matrix<long double, Nz, 1> fl = f.template cast<long double>();
  Eigen::Matrix<long double, Nz, 1> best = Eigen::Matrix<long double, Nz, 1>::Zero();
  num_kkt = 0;
  int total = 1;
  for (int i = 0; i < Nz; ++i) total *= 3;
  for (int code = 0; code < total; ++code) {
    std::array<int, Nz> state{};
    int c = code;
    for (int i = 0; i < Nz; ++i) {
      state[static_cast<std::size_t>(i)] = c % 3 - 1;
      c /= 3;
    }
    Eigen::Matrix<long double, Nz, 1> u = Eigen::Matrix<long double, Nz, 1>::Zero();
    std::vector<int> free_index;
    for (int i = 0; i < Nz; ++i) {
      const int s = state[static_cast<std::size_t>(i)];
      if (s < 0) u(i) = lb(i);
      else if (s > 0) u(i) = ub(i);
      else free_index.push_back(i);
    }
    const int nf = static_cast<int>(free_index.size());
    if (nf > 0) {
      LongMatrix hff(nf, nf);
      LongVector rhs(nf);
      const Eigen::Matrix<long double, Nz, 1> fixed_gradient = hl * u + fl;
      for (int p = 0; p < nf; ++p) {
        rhs(p) = -fixed_gradient(free_index[static_cast<std::size_t>(p)]);
        for (int q = 0; q < nf; ++q) hff(p, q) = hl(free_index[static_cast<std::size_t>(p)], free_index[static_cast<std::size_t>(q)]);
      }
      const LongVector uf = hff.llt().solve(rhs);
      for (int p = 0; p < nf; ++p) u(free_index[static_cast<std::size_t>(p)]) = uf(p);
    }
    const Eigen::Matrix<long double, Nz, 1> g = hl * u + fl;
    bool kkt = true;
    for (int i = 0; i < Nz; ++i) {
      const int s = state[static_cast<std::size_t>(i)];
      if (s == 0) kkt = kkt && u(i) >= lb(i) && u(i) <= ub(i);
      else if (s < 0) kkt = kkt && g(i) >= 0;
      else kkt = kkt && g(i) <= 0;
    }
    if (kkt) {
      ++num_kkt;
      best = u;
    }
  }
  return best;
}

TEST_CASE("SolveBoxQp: agrees with brute-force enumeration of all active sets (n = 6)") {
  constexpr int kN = 6;
  std::mt19937 rng(2024);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  auto workspace = std::make_unique<BoxQpWorkspace<double, kN>>();
  const BoxQpSettings<double> settings;
  for (int trial = 0; trial < 40; ++trial) {
    CAPTURE(trial);
    // Generic SPD H with condition up to ~1e4 and generic f: various numbers of active bounds.
    auto base = test::MakeRandomBoxQp<kN>(rng, std::pow(10.0, 4.0 * uniform(rng)), 0);
    Eigen::Matrix<double, kN, 1> f, lb, ub;
    for (int i = 0; i < kN; ++i) {
      f(i) = normal(rng) * std::pow(10.0, 2.0 * uniform(rng) - 1.0);
      lb(i) = -uniform(rng) * 3.0;
      ub(i) = lb(i) + uniform(rng) * 3.0;  // may be tiny: nearly fixed variables
    }
    if (trial % 10 == 0) ub(0) = lb(0);  // an exactly fixed variable
    int num_kkt = 0;
    const Eigen::Matrix<long double, kN, 1> reference = BruteForceBoxQp<kN>(base->hessian, f, lb, ub, num_kkt);
    REQUIRE(num_kkt >= 1);  // unique optimum (a degenerate one may satisfy several patterns)
    Eigen::Matrix<double, kN, 1> u;
    const SolveInfo info = SolveBoxQp<double, kN>(base->Data(), f, lb, ub, nullptr, settings, *workspace, u);
    CHECK(info.status == SolveStatus::kConverged);
    CHECK(WithinBounds<kN>(u, lb, ub));
    const double error = static_cast<double>((u.template cast<long double>() - reference).norm());
    CHECK(error <= info.optimality + kReferenceError);
    CHECK(error <= settings.tolerance + kReferenceError);
  }
}

TEST_CASE("SolveBoxQp: float solves random well-conditioned problems to its default tolerance") {
  std::mt19937 rng(7);
  auto workspace = std::make_unique<BoxQpWorkspace<float, 20>>();
  const BoxQpSettings<float> settings;
  for (const int active : {0, 7, 20}) {
    const auto qp = test::MakeRandomBoxQp<20>(rng, 1e2, active);
    const Eigen::Matrix<float, 20, 20> h = qp->hessian.cast<float>();
    const Eigen::Matrix<float, 20, 20> m = qp->inverse_hessian.cast<float>();
    const auto data = MakeBoxQpData<float, 20>(h.data(), m.data(), float(qp->min_eigenvalue * 0.999),
                                               float(qp->max_eigenvalue * 1.001), 0.0f);
    const Eigen::Matrix<float, 20, 1> f = qp->linear.cast<float>(), lb = qp->lower.cast<float>(),
                                      ub = qp->upper.cast<float>();
    Eigen::Matrix<float, 20, 1> u;
    const SolveInfo info = SolveBoxQp<float, 20>(data, f, lb, ub, nullptr, settings, *workspace, u);
    CAPTURE(active);
    CHECK(info.status == SolveStatus::kConverged);
    CHECK(u.allFinite());
    CHECK((u.array() >= lb.array()).all());
    CHECK((u.array() <= ub.array()).all());
    // Float data is itself rounded: the bound is for the float problem, so allow its distance to
    // the double optimum (≈ condition · 6e-8 · ‖U‖) on top.
    CHECK((u.cast<double>() - qp->solution).norm() <= info.optimality + 1e-3);
  }
}

TEST_CASE("SolveBoxQp: with Newton disabled the fast gradient runs to its cap and stays feasible") {
  std::mt19937 rng(99);
  const auto qp = test::MakeRandomBoxQp<60>(rng, 1e4, 30);
  auto workspace = std::make_unique<BoxQpWorkspace<double, 60>>();
  BoxQpSettings<double> settings;
  settings.max_newton_iterations = 0;
  settings.max_gradient_iterations = 50;
  Eigen::Matrix<double, 60, 1> u;
  const SolveInfo info = SolveBoxQp<double, 60>(qp->Data(), qp->linear, qp->lower, qp->upper,
                                                nullptr, settings, *workspace, u);
  CHECK(info.status == SolveStatus::kMaxIterations);
  CHECK(info.newton_iterations == 0);
  CHECK(info.gradient_iterations == 50);
  CHECK(WithinBounds<60>(u, qp->lower, qp->upper));
  CHECK((u - qp->solution).norm() <= info.optimality + kReferenceError);  // still a valid bound
}

TEST_CASE("SolveBoxQp: with Phase 2 skipped, Phase 3's Newton attempts (face solves) finish") {
  std::mt19937 rng(5);
  auto workspace = std::make_unique<BoxQpWorkspace<double, 60>>();
  BoxQpSettings<double> settings;
  settings.max_newton_iterations = 0;
  settings.newton_attempt_period = 10;
  for (const int active : {10, 25, 40}) {
    CAPTURE(active);
    const auto qp = test::MakeRandomBoxQp<60>(rng, 1e3, active);
    Eigen::Matrix<double, 60, 1> u;
    const SolveInfo info = SolveBoxQp<double, 60>(qp->Data(), qp->linear, qp->lower, qp->upper, nullptr, settings,
                                                  *workspace, u);
    CAPTURE(info.gradient_iterations);
    CAPTURE(info.face_solves);
    CHECK(info.status == SolveStatus::kConverged);
    CHECK(info.newton_iterations == 0);
    CHECK(info.face_solves >= 1);
    CHECK(info.gradient_iterations % settings.newton_attempt_period == 0);  // finished at an attempt
    CHECK(info.gradient_iterations < settings.max_gradient_iterations);
    CHECK(WithinBounds<60>(u, qp->lower, qp->upper));
    CHECK((u - qp->solution).norm() <= info.optimality + kReferenceError);
  }
}

TEST_CASE("ToString(SolveStatus) names every status") {
  CHECK(std::string(ToString(SolveStatus::kConverged)) == "converged");
  CHECK(std::string(ToString(SolveStatus::kMaxIterations)) == "max_iterations");
  CHECK(std::string(ToString(SolveStatus::kInvalidInput)) == "invalid_input");
  CHECK(std::string(ToString(SolveStatus::kSolvedInaccurate)) == "solved_inaccurate");
  CHECK(std::string(ToString(SolveStatus::kInfeasible)) == "infeasible");
}

}  // namespace
}  // namespace holdfast::runtime
