// The public host helper for a user's own box QP (holdfast/gen/box_qp_offline.hpp): its numbers
// bound the true ones, the runtime solves on them, and bad input is refused by name.
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>

#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include "holdfast/gen/box_qp_offline.hpp"
#include "holdfast/runtime/box_qp.hpp"
#include "support/random_spd.hpp"
#include "support/reference_box_qp.hpp"

namespace holdfast::gen {
namespace {

/// A random symmetric positive definite n×n matrix with eigenvalues from 1 to `condition`.
using testing::RandomSpd;

/// The message of the exception `f` throws ("" if none).
template <typename F>
std::string Thrown(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

constexpr int kN = 30;

TEST_CASE("ComputeBoxQpOffline: M, the eigenvalue bounds and the norm bound of a random H, and SolveBoxQp on them") {
  std::mt19937 rng(5);
  for (const double condition : {10.0, 1e4, 1e7}) {
    CAPTURE(condition);
    const Eigen::MatrixXd h = RandomSpd(rng, kN, condition);
    const BoxQpOffline off = ComputeBoxQpOffline(h);
    CHECK(off.hessian == h);  // double: stored as given (h is exactly symmetric)
    // M from a long-double solve, rounded once: H M − I is then about the rounding of M times H,
    // at most cond·eps in size (measured 0.03–0.3 cond·eps for these three).
    const double residual = (h * off.inverse_hessian - Eigen::MatrixXd::Identity(kN, kN)).cwiseAbs().maxCoeff();
    CHECK(residual <= condition * std::numeric_limits<double>::epsilon());
    CHECK(off.inverse_hessian == off.inverse_hessian.transpose());
    // μ, L widened by a relative 1e-9 around the eigensolver's values (whose error is ~n·eps·‖H‖).
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(h, Eigen::EigenvaluesOnly);
    const double lambda_min = eigen.eigenvalues().minCoeff(), lambda_max = eigen.eigenvalues().maxCoeff();
    CHECK(off.min_eigenvalue < lambda_min);
    CHECK(off.min_eigenvalue >= lambda_min * (1.0 - 2e-9));
    CHECK(off.max_eigenvalue > lambda_max);
    CHECK(off.max_eigenvalue <= lambda_max * (1.0 + 2e-9));
    CHECK(off.hessian_norm >= h.cwiseAbs().rowwise().sum().maxCoeff());
    CHECK(off.hessian_norm <= h.cwiseAbs().rowwise().sum().maxCoeff() * (1.0 + 1e-15));

    // The runtime on these numbers: the exact optimum of a QP with many bounds active.
    const auto data = runtime::MakeBoxQpData<double, kN>(off.hessian.data(), off.inverse_hessian.data(),
                                                         off.min_eigenvalue, off.max_eigenvalue, off.hessian_norm);
    std::normal_distribution<double> normal;
    Eigen::Matrix<double, kN, 1> f, lb, ub, u;
    for (int i = 0; i < kN; ++i) f(i) = 3.0 * condition * normal(rng);
    lb.setConstant(-1.0);
    ub.setConstant(1.0);
    auto w = std::make_unique<runtime::BoxQpWorkspace<double, kN>>();
    const runtime::SolveInfo info =
        runtime::SolveBoxQp<double, kN>(data, f, lb, ub, nullptr, runtime::BoxQpSettings<double>{}, *w, u);
    REQUIRE(info.status == runtime::SolveStatus::kConverged);
    const testing::LongVector reference =
        testing::ReferenceBoxQp(h, f.cast<long double>(), lb, ub, Eigen::VectorXd::Zero(kN));
    CHECK((u.cast<long double>() - reference).cwiseAbs().maxCoeff() <= 1e-6L);
    CHECK(info.optimality <= 1e-6);
  }
}

TEST_CASE("ComputeBoxQpOffline(kFloat): every number exact in float and a bound for the float H") {
  std::mt19937 rng(6);
  const Eigen::MatrixXd h = 0.37 * RandomSpd(rng, kN, 100.0);
  const BoxQpOffline off = ComputeBoxQpOffline(h, ScalarType::kFloat);
  const auto exact_in_float = [](const Eigen::MatrixXd& m) { return m == m.cast<float>().cast<double>(); };
  CHECK(exact_in_float(off.hessian));
  CHECK(exact_in_float(off.inverse_hessian));
  CHECK(off.hessian != h);  // 0.37·H has entries that float cannot hold exactly
  CHECK((off.hessian - h).cwiseAbs().maxCoeff() <= h.cwiseAbs().maxCoeff() * std::ldexp(1.0, -24));
  for (const double v : {off.min_eigenvalue, off.max_eigenvalue, off.hessian_norm}) {
    CHECK(static_cast<double>(static_cast<float>(v)) == v);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(off.hessian, Eigen::EigenvaluesOnly);
  CHECK(off.min_eigenvalue < eigen.eigenvalues().minCoeff());
  CHECK(off.max_eigenvalue > eigen.eigenvalues().maxCoeff());
  CHECK(off.hessian_norm >= off.hessian.cwiseAbs().rowwise().sum().maxCoeff());

  const std::vector<float> hf = StoredAs<float>(off.hessian), mf = StoredAs<float>(off.inverse_hessian);
  const auto data = runtime::MakeBoxQpData<float, kN>(hf.data(), mf.data(), static_cast<float>(off.min_eigenvalue),
                                                      static_cast<float>(off.max_eigenvalue),
                                                      static_cast<float>(off.hessian_norm));
  Eigen::Matrix<float, kN, 1> f, lb, ub, u;
  std::normal_distribution<double> normal;
  for (int i = 0; i < kN; ++i) f(i) = static_cast<float>(20.0 * normal(rng));
  lb.setConstant(-1.0f);
  ub.setConstant(1.0f);
  auto w = std::make_unique<runtime::BoxQpWorkspace<float, kN>>();
  const runtime::SolveInfo info =
      runtime::SolveBoxQp<float, kN>(data, f, lb, ub, nullptr, runtime::BoxQpSettings<float>{}, *w, u);
  CHECK(info.status == runtime::SolveStatus::kConverged);
  const testing::LongVector reference = testing::ReferenceBoxQp(off.hessian, f.cast<long double>(), lb.cast<double>(),
                                                                ub.cast<double>(), Eigen::VectorXd::Zero(kN));
  // float's default tolerance is 0.3 on the bound; the error itself is far smaller here.
  CHECK((u.cast<long double>() - reference).cwiseAbs().maxCoeff() <= 1e-2L);
}

TEST_CASE("ComputeBoxQpOffline: an empty, non-square, non-finite, asymmetric or indefinite H is refused by name") {
  Eigen::MatrixXd h = Eigen::MatrixXd::Identity(3, 3);
  CHECK(Thrown([] { ComputeBoxQpOffline(Eigen::MatrixXd(0, 0)); }).find("H is 0x0") != std::string::npos);
  CHECK(Thrown([] { ComputeBoxQpOffline(Eigen::MatrixXd::Identity(3, 2)); }).find("H is 3x2") != std::string::npos);
  h(1, 2) = std::numeric_limits<double>::quiet_NaN();
  CHECK(Thrown([&] { ComputeBoxQpOffline(h); }).find("H(1, 2) = nan is not finite") != std::string::npos);
  h = Eigen::MatrixXd::Identity(3, 3);
  h(0, 0) = 1e39;  // finite in double, not in float
  CHECK(Thrown([&] { ComputeBoxQpOffline(h, ScalarType::kFloat); }).find("not finite in float") != std::string::npos);
  CHECK(Thrown([&] { ComputeBoxQpOffline(h); }).empty());
  h = Eigen::MatrixXd::Identity(3, 3);
  h(2, 0) = 0.5;
  const std::string asymmetric = Thrown([&] { ComputeBoxQpOffline(h); });
  CHECK(asymmetric.find("not symmetric: H(2, 0) = 0.5 but H(0, 2) = 0") != std::string::npos);
  CHECK(asymmetric.find("Fix: pass (H + Hᵀ)/2") != std::string::npos);
  h = Eigen::MatrixXd::Identity(3, 3);
  h(1, 1) = -1e-3;
  CHECK(Thrown([&] { ComputeBoxQpOffline(h); }).find("is not positive definite (smallest eigenvalue -0.001") !=
        std::string::npos);
  // Definite in double, not after rounding to float: 1 ± 1e-9 off the diagonal of a 2×2.
  Eigen::MatrixXd nearly(2, 2);
  nearly << 1.0, 1.0 - 1e-9, 1.0 - 1e-9, 1.0;
  CHECK(Thrown([&] { ComputeBoxQpOffline(nearly); }).empty());
  CHECK(Thrown([&] { ComputeBoxQpOffline(nearly, ScalarType::kFloat); }).find("rounded to float is not positive definite") !=
        std::string::npos);
}

}  // namespace
}  // namespace holdfast::gen
