// Invalid inputs: kInvalidInput, output finite and within the box, never NaN.
#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include <doctest/doctest.h>

#include "holdfast/runtime/box_qp.hpp"
#include "random_box_qp.hpp"

namespace holdfast::runtime {
namespace {

constexpr int kN = 20;
using Vector = Eigen::Matrix<double, kN, 1>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Fixture {
  std::unique_ptr<test::RandomBoxQp<kN>> qp;
  std::unique_ptr<BoxQpWorkspace<double, kN>> workspace = std::make_unique<BoxQpWorkspace<double, kN>>();
  Fixture() {
    std::mt19937 rng(3);
    qp = test::MakeRandomBoxQp<kN>(rng, 1e3, 8);
    // Make the safe value non-trivial: some boxes exclude 0.
    qp->lower(0) = 0.25;
    qp->upper(0) = 1.0;
    qp->lower(1) = -1.0;
    qp->upper(1) = -0.5;
  }
};

// The documented safe value: projection of 0 onto the box (0 where the bounds are unusable).
void CheckSafeOutput(const SolveInfo& info, const Vector& u, const Vector& lb, const Vector& ub) {
  CHECK(info.status == SolveStatus::kInvalidInput);
  CHECK(u.allFinite());
  for (int i = 0; i < kN; ++i) {
    const bool usable = std::isfinite(lb(i)) && std::isfinite(ub(i)) && lb(i) <= ub(i) &&
                        std::abs(lb(i)) <= 1e10 && std::abs(ub(i)) <= 1e10;
    if (usable) {
      CHECK(u(i) >= lb(i));
      CHECK(u(i) <= ub(i));
      CHECK(u(i) == std::min(std::max(0.0, lb(i)), ub(i)));
    } else {
      CHECK(u(i) == 0.0);
    }
  }
}

TEST_CASE("SolveBoxQp: NaN, Inf and huge values give kInvalidInput and the safe output") {
  Fixture fx;
  const auto data = fx.qp->Data();
  const BoxQpSettings<double> settings;
  Vector u = Vector::Constant(kNaN);  // output is overwritten in every case
  for (const double bad : {kNaN, kInf, -kInf, 1e300, -1e11}) {
    CAPTURE(bad);
    SUBCASE("linear term") {
      Vector f = fx.qp->linear;
      f(5) = bad;
      CheckSafeOutput(SolveBoxQp<double, kN>(data, f, fx.qp->lower, fx.qp->upper, nullptr, settings,
                                             *fx.workspace, u),
                      u, fx.qp->lower, fx.qp->upper);
    }
    SUBCASE("lower bound") {
      Vector lb = fx.qp->lower;
      lb(3) = bad;
      CheckSafeOutput(SolveBoxQp<double, kN>(data, fx.qp->linear, lb, fx.qp->upper, nullptr, settings,
                                             *fx.workspace, u),
                      u, lb, fx.qp->upper);
    }
    SUBCASE("upper bound") {
      Vector ub = fx.qp->upper;
      ub(4) = bad;
      CheckSafeOutput(SolveBoxQp<double, kN>(data, fx.qp->linear, fx.qp->lower, ub, nullptr, settings,
                                             *fx.workspace, u),
                      u, fx.qp->lower, ub);
    }
    SUBCASE("warm start") {
      Vector warm = fx.qp->solution;
      warm(7) = bad;
      CheckSafeOutput(SolveBoxQp<double, kN>(data, fx.qp->linear, fx.qp->lower, fx.qp->upper, WarmStart<double, kN>(warm),
                                             settings, *fx.workspace, u),
                      u, fx.qp->lower, fx.qp->upper);
    }
  }
}

TEST_CASE("SolveBoxQp: lb > ub gives kInvalidInput, the crossed component 0 and the rest projected") {
  Fixture fx;
  Vector lb = fx.qp->lower;
  lb(2) = fx.qp->upper(2) + 1.0;
  Vector u;
  const SolveInfo info = SolveBoxQp<double, kN>(fx.qp->Data(), fx.qp->linear, lb, fx.qp->upper,
                                                nullptr, BoxQpSettings<double>{}, *fx.workspace, u);
  CheckSafeOutput(info, u, lb, fx.qp->upper);
  CHECK(info.optimality == kInf);
}

TEST_CASE("SolveBoxQp: invalid settings or data give kInvalidInput") {
  Fixture fx;
  Vector u;
  BoxQpSettings<double> settings;
  SUBCASE("tolerance NaN") { settings.tolerance = kNaN; }
  SUBCASE("tolerance zero") { settings.tolerance = 0; }
  SUBCASE("input limit negative") { settings.input_limit = -1; }
  auto data = fx.qp->Data();
  const SolveInfo info = SolveBoxQp<double, kN>(data, fx.qp->linear, fx.qp->lower, fx.qp->upper,
                                                nullptr, settings, *fx.workspace, u);
  CHECK(info.status == SolveStatus::kInvalidInput);
  CHECK(u.allFinite());

  BoxQpData<double, kN> bad_data = fx.qp->Data();
  bad_data.min_eigenvalue = kNaN;
  const SolveInfo info2 = SolveBoxQp<double, kN>(bad_data, fx.qp->linear, fx.qp->lower, fx.qp->upper,
                                                 nullptr, BoxQpSettings<double>{}, *fx.workspace, u);
  CHECK(info2.status == SolveStatus::kInvalidInput);
  CHECK(u.allFinite());
}

TEST_CASE("SolveBoxQp: corrupt matrices (NaN in M) never leak NaN into the output") {
  Fixture fx;
  Eigen::Matrix<double, kN, kN> corrupt = fx.qp->inverse_hessian;
  corrupt(4, 4) = kNaN;
  const auto data = MakeBoxQpData<double, kN>(fx.qp->hessian.data(), corrupt.data(),
                                              fx.qp->min_eigenvalue, fx.qp->max_eigenvalue, fx.qp->hessian_norm);
  Vector u;
  const SolveInfo info = SolveBoxQp<double, kN>(data, fx.qp->linear, fx.qp->lower, fx.qp->upper,
                                                nullptr, BoxQpSettings<double>{}, *fx.workspace, u);
  // −M f is then not finite: the solver must notice and return the documented safe output.
  CheckSafeOutput(info, u, fx.qp->lower, fx.qp->upper);
  CHECK(info.optimality == kInf);
}

TEST_CASE("SolveBoxQp: the solution may alias the warm start") {
  std::mt19937 rng(8);
  const auto qp = test::MakeRandomBoxQp<kN>(rng, 1e3, 8);
  auto workspace = std::make_unique<BoxQpWorkspace<double, kN>>();
  Vector u = qp->solution;
  u.head(4).setZero();  // a wrong guess
  const SolveInfo info = SolveBoxQp<double, kN>(qp->Data(), qp->linear, qp->lower, qp->upper, WarmStart<double, kN>(u),
                                                BoxQpSettings<double>{}, *workspace, u);
  CHECK(info.status == SolveStatus::kConverged);
  CHECK((u - qp->solution).norm() <= 1e-6);
}

}  // namespace
}  // namespace holdfast::runtime
