// SolveRowsQp (general inequality rows besides the box): against a constructed optimum, an
// independent interior-point solver (tests/support/reference_rows_qp.hpp), the box solver's exact
// thesis instances, and on infeasible, degenerate, capped and invalid input.
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include <filesystem>
#include <algorithm>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "../../bench/qp_instances.hpp"
#include "../support/random_spd.hpp"
#include "../support/reference_rows_qp.hpp"
#include "../support/rows_qp_file.hpp"
#include "holdfast/runtime/rows_qp.hpp"

namespace holdfast::runtime {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// One instance in host form, with everything SolveRowsQp and the reference need.
struct RowsInstance {
  Eigen::MatrixXd hessian, inverse_hessian, inverse_hessian_rows, row_gram;  // H, M = H⁻¹, M Gᵀ, G M Gᵀ (column-major)
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows;  // G
  Eigen::VectorXd linear, lower, upper, row_lower, row_upper;
  double min_eigenvalue = 0;

  void Factor() {
    const Eigen::LLT<Eigen::MatrixXd> llt(hessian);
    REQUIRE(llt.info() == Eigen::Success);
    inverse_hessian = llt.solve(Eigen::MatrixXd::Identity(hessian.rows(), hessian.cols()));
    inverse_hessian = (0.5 * (inverse_hessian + inverse_hessian.transpose())).eval();
    min_eigenvalue = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(hessian, Eigen::EigenvaluesOnly).eigenvalues().minCoeff() * (1 - 1e-9);
  }
  /// M Gᵀ and G M Gᵀ, once the rows are set.
  void RowMaps() {
    inverse_hessian_rows = inverse_hessian * rows.transpose();
    row_gram = rows * inverse_hessian_rows;
    row_gram = (0.5 * (row_gram + row_gram.transpose())).eval();
  }
  /// The reference's A x ≤ b: the box and every finite row bound.
  test::InteriorPointResult Reference() const {
    const int n = static_cast<int>(hessian.rows());
    std::vector<Eigen::VectorXd> a;
    std::vector<double> b;
    for (int i = 0; i < n; ++i) {
      a.push_back(Eigen::VectorXd::Unit(n, i));
      b.push_back(upper(i));
      a.push_back(-Eigen::VectorXd::Unit(n, i));
      b.push_back(-lower(i));
    }
    for (int i = 0; i < rows.rows(); ++i) {
      if (row_upper(i) < kInf) {
        a.push_back(rows.row(i).transpose());
        b.push_back(row_upper(i));
      }
      if (row_lower(i) > -kInf) {
        a.push_back(-rows.row(i).transpose());
        b.push_back(-row_lower(i));
      }
    }
    Eigen::MatrixXd A(static_cast<int>(a.size()), n);
    Eigen::VectorXd bv(static_cast<int>(b.size()));
    for (size_t k = 0; k < a.size(); ++k) {
      A.row(static_cast<int>(k)) = a[k].transpose();
      bv(static_cast<int>(k)) = b[k];
    }
    return test::SolveInteriorPoint(hessian, linear, A, bv);
  }
};

template <int Nz, int Nc>
RowsQpInfo Solve(const RowsInstance& p, Eigen::VectorXd& u, const RowsQpSettings<double>& settings = {}) {
  auto w = std::make_unique<RowsQpWorkspace<double, Nz, Nc>>();
  RowsInstance q = p;
  if (Nc > 0) q.RowMaps();
  const RowsQpData<double, Nz, Nc> data{q.hessian.data(), q.inverse_hessian.data(), Nc > 0 ? q.rows.data() : nullptr,
                                        Nc > 0 ? q.inverse_hessian_rows.data() : nullptr, Nc > 0 ? q.row_gram.data() : nullptr,
                                        q.min_eigenvalue};
  u.resize(Nz);
  return SolveRowsQp<double, Nz, Nc>(data, q.linear.data(), q.lower.data(), q.upper.data(), q.row_lower.data(),
                                     q.row_upper.data(), settings, *w, u.data());
}

using testing::RandomSpd;

/// A random instance: box [-1, 1]^Nz, Nc random rows whose bounds contain a point of the box's
/// interior (so the instance is feasible), some one-sided, and a linear term large enough that
/// many constraints bind.
template <int Nz, int Nc>
RowsInstance RandomInstance(std::mt19937& rng, double condition) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  RowsInstance p;
  p.hessian = RandomSpd(rng, Nz, condition);
  p.Factor();
  p.rows.resize(Nc, Nz);
  for (int i = 0; i < Nc * Nz; ++i) p.rows.data()[i] = normal(rng);
  p.lower = Eigen::VectorXd::Constant(Nz, -1.0);
  p.upper = Eigen::VectorXd::Constant(Nz, 1.0);
  Eigen::VectorXd inside(Nz);
  for (int i = 0; i < Nz; ++i) inside(i) = 0.8 * (2.0 * unit(rng) - 1.0);
  p.row_lower.resize(Nc);
  p.row_upper.resize(Nc);
  for (int i = 0; i < Nc; ++i) {
    const double value = p.rows.row(i).dot(inside);
    const double kind = unit(rng);
    p.row_lower(i) = kind < 0.25 ? -kInf : value - 0.5 * unit(rng);
    p.row_upper(i) = kind > 0.75 ? kInf : value + 0.5 * unit(rng);
  }
  p.linear.resize(Nz);
  for (int i = 0; i < Nz; ++i) p.linear(i) = 3.0 * condition * normal(rng) / std::sqrt(static_cast<double>(Nz));
  return p;
}

TEST_CASE("SolveRowsQp: a constructed optimum with box and row constraints active, to 1e-9") {
  // x* with two box bounds and three rows active (two upper, one lower), the other rows strictly
  // inside; f from the KKT conditions with positive multipliers: x* is the unique optimum.
  constexpr int kNz = 7, kNc = 5;
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 50; ++trial) {
    CAPTURE(trial);
    RowsInstance p;
    p.hessian = RandomSpd(rng, kNz, 100.0);
    p.Factor();
    p.rows.resize(kNc, kNz);
    for (int i = 0; i < kNc * kNz; ++i) p.rows.data()[i] = normal(rng);
    p.lower = Eigen::VectorXd::Constant(kNz, -2.0);
    p.upper = Eigen::VectorXd::Constant(kNz, 2.0);
    Eigen::VectorXd x(kNz);
    for (int i = 0; i < kNz; ++i) x(i) = 0.5 * normal(rng) / 3.0;
    x(0) = p.upper(0);
    x(1) = p.lower(1);
    Eigen::VectorXd gradient = Eigen::VectorXd::Zero(kNz);  // ∇ = −Σ λ_i ∂(constraint ≤)/∂x
    gradient(0) -= 0.5 + std::abs(normal(rng));             // upper bound of x0: H x + f = −λ e_0
    gradient(1) += 0.5 + std::abs(normal(rng));             // lower bound of x1: H x + f = +λ e_1
    p.row_lower.resize(kNc);
    p.row_upper.resize(kNc);
    for (int i = 0; i < kNc; ++i) {
      const double value = p.rows.row(i).dot(x);
      const double lambda = 0.5 + std::abs(normal(rng));
      if (i < 2) {  // upper active
        p.row_upper(i) = value;
        p.row_lower(i) = value - 1.0;
        gradient -= lambda * p.rows.row(i).transpose();
      } else if (i == 2) {  // lower active
        p.row_lower(i) = value;
        p.row_upper(i) = kInf;
        gradient += lambda * p.rows.row(i).transpose();
      } else {  // inactive, strictly
        p.row_lower(i) = value - 0.3;
        p.row_upper(i) = value + 0.3;
      }
    }
    p.linear = gradient - p.hessian * x;
    Eigen::VectorXd u;
    const RowsQpInfo info = Solve<kNz, kNc>(p, u);
    CHECK(info.status == SolveStatus::kConverged);
    CHECK(info.active == 5);
    CHECK((u - x).cwiseAbs().maxCoeff() <= 1e-9);
    CHECK(info.violation <= 1e-9);
    CHECK((u - x).norm() <= info.optimality + 1e-12);  // the bound holds
  }
}

TEST_CASE("SolveRowsQp: 300 random instances agree with the interior-point reference to 1e-7") {
  std::mt19937 rng(2026);
  int binding_rows = 0;
  for (int trial = 0; trial < 300; ++trial) {
    CAPTURE(trial);
    const double condition = trial % 3 == 0 ? 1e4 : trial % 3 == 1 ? 1e2 : 10.0;
    const RowsInstance p = RandomInstance<10, 8>(rng, condition);
    Eigen::VectorXd u;
    const RowsQpInfo info = Solve<10, 8>(p, u);
    const test::InteriorPointResult reference = p.Reference();
    CHECK(info.status == SolveStatus::kConverged);
    CHECK((u - reference.x).cwiseAbs().maxCoeff() <= 1e-7);
    CHECK((u - reference.x).norm() <= info.optimality + 1e-8);  // the bound holds (the reference's own error ≤ 1e-8)
    CHECK(info.optimality < 1e-3);
    CHECK((u.array() >= p.lower.array()).all());
    CHECK((u.array() <= p.upper.array()).all());
    const Eigen::VectorXd gu = p.rows * u;
    for (int i = 0; i < 8; ++i) {
      CHECK(gu(i) <= p.row_upper(i) + 1e-9 * p.rows.row(i).norm());
      CHECK(gu(i) >= p.row_lower(i) - 1e-9 * p.rows.row(i).norm());
      binding_rows += (std::abs(gu(i) - p.row_upper(i)) < 1e-9 || std::abs(gu(i) - p.row_lower(i)) < 1e-9) ? 1 : 0;
    }
  }
  CHECK(binding_rows > 300);  // the rows decide: on average more than one binds per instance
}

TEST_CASE("SolveRowsQp: the same random instances scaled by up to 1e7 (U, bounds and f): converged, same relative accuracy") {
  std::mt19937 rng(31);
  for (int trial = 0; trial < 100; ++trial) {
    CAPTURE(trial);
    const RowsInstance p = RandomInstance<10, 8>(rng, 100.0);
    Eigen::VectorXd u1;
    REQUIRE(Solve<10, 8>(p, u1).status == SolveStatus::kConverged);
    for (const double scale : {1e3, 1e5, 1e7}) {
      CAPTURE(scale);
      RowsInstance q = p;
      q.linear *= scale;
      q.lower *= scale;
      q.upper *= scale;
      q.row_lower *= scale;
      q.row_upper *= scale;
      Eigen::VectorXd u;
      const RowsQpInfo info = Solve<10, 8>(q, u);
      CHECK(info.status == SolveStatus::kConverged);
      CHECK((u / scale - u1).cwiseAbs().maxCoeff() <= 1e-9);
    }
  }
}

TEST_CASE("SolveRowsQp with no rows: the thesis instances' exact solutions to 1e-6 N") {
  const std::vector<qp_data::QpInstance> all = qp_data::LoadAllQpInstances(std::string(HOLDFAST_TEST_DATA_DIR) + "/qp");
  REQUIRE(all.size() == 50);
  RowsInstance p;
  p.hessian = all.front().hessian;
  p.Factor();
  p.row_lower.resize(0);
  p.row_upper.resize(0);
  int hard = 0;
  for (const auto& qp : all) {
    CAPTURE(qp.name);
    p.linear = qp.linear;
    p.lower = qp.lower;
    p.upper = qp.upper;
    Eigen::VectorXd u;
    const RowsQpInfo info = Solve<60, 0>(p, u);
    CHECK(info.status == SolveStatus::kConverged);
    CHECK((u - qp.solution).cwiseAbs().maxCoeff() <= 1e-6);
    hard += qp.num_active > 10 ? 1 : 0;
  }
  CHECK(hard > 0);
}

/// The instance with variable k fixed at `value` and eliminated (the rows' bounds shifted), for the
/// interior-point reference, which needs a strict interior that an equality row does not leave.
RowsInstance Eliminate(const RowsInstance& p, int k, double value) {
  const int n = static_cast<int>(p.hessian.rows());
  std::vector<int> keep;
  for (int i = 0; i < n; ++i) {
    if (i != k) keep.push_back(i);
  }
  const int r = static_cast<int>(keep.size());
  RowsInstance q;
  q.hessian.resize(r, r);
  q.linear.resize(r);
  q.lower.resize(r);
  q.upper.resize(r);
  q.rows.resize(p.rows.rows(), r);
  for (int a = 0; a < r; ++a) {
    for (int b = 0; b < r; ++b) q.hessian(a, b) = p.hessian(keep[a], keep[b]);
    q.linear(a) = p.linear(keep[a]) + p.hessian(keep[a], k) * value;
    q.lower(a) = p.lower(keep[a]);
    q.upper(a) = p.upper(keep[a]);
    for (int i = 0; i < p.rows.rows(); ++i) q.rows(i, a) = p.rows(i, keep[a]);
  }
  q.row_lower = p.row_lower - p.rows.col(k) * value;
  q.row_upper = p.row_upper - p.rows.col(k) * value;
  return q;
}

TEST_CASE("SolveRowsQp: duplicate and scaled rows, an equality row and a row on a box bound") {
  std::mt19937 rng(5);
  int equality_binding = 0;
  for (int trial = 0; trial < 100; ++trial) {
    CAPTURE(trial);
    RowsInstance p = RandomInstance<6, 5>(rng, 50.0);
    p.rows.row(1) = p.rows.row(0);  // the same row twice, same bounds
    p.row_lower(1) = p.row_lower(0);
    p.row_upper(1) = p.row_upper(0);
    p.rows.row(2) = 2.0 * p.rows.row(0);  // a scaled copy with the scaled bounds
    p.row_lower(2) = 2.0 * p.row_lower(0);
    p.row_upper(2) = 2.0 * p.row_upper(0);
    p.rows.row(3) = Eigen::RowVectorXd::Unit(6, 4);  // x4 = 0.25 by a row (an equality)
    p.row_lower(3) = 0.25;
    p.row_upper(3) = 0.25;
    p.rows.row(4) = Eigen::RowVectorXd::Unit(6, 0);  // x0 ≤ 1 again: the box's own bound as a row
    p.row_lower(4) = -kInf;
    p.row_upper(4) = 1.0;
    Eigen::VectorXd u;
    const RowsQpInfo info = Solve<6, 5>(p, u);
    CHECK(info.status == SolveStatus::kConverged);
    CHECK(std::abs(u(4) - 0.25) <= 1e-12);
    const Eigen::VectorXd reference = Eliminate(p, 4, 0.25).Reference().x;
    Eigen::VectorXd rest(5);
    rest << u.head(4), u.tail(1);
    CHECK((rest - reference).cwiseAbs().maxCoeff() <= 1e-7);
    equality_binding += info.active >= 1 ? 1 : 0;
  }
  CHECK(equality_binding == 100);
}

TEST_CASE("SolveRowsQp: more constraints through the optimum than variables (a degenerate vertex)") {
  // min ½‖U − (1, 1)‖² with U0 ≤ 0, U1 ≤ 0, U0 + U1 ≤ 0 and U0 − U1 ≤ 0 as rows, and the box
  // [−1, 1]²: the optimum (0, 0) has four rows through it, two of them independent.
  RowsInstance p;
  p.hessian = Eigen::MatrixXd::Identity(2, 2);
  p.Factor();
  p.linear = -Eigen::VectorXd::Ones(2);
  p.lower = -Eigen::VectorXd::Ones(2);
  p.upper = Eigen::VectorXd::Ones(2);
  p.rows.resize(4, 2);
  p.rows << 1, 0, 0, 1, 1, 1, 1, -1;
  p.row_lower = Eigen::VectorXd::Constant(4, -kInf);
  p.row_upper = Eigen::VectorXd::Zero(4);
  Eigen::VectorXd u;
  const RowsQpInfo info = Solve<2, 4>(p, u);
  CHECK(info.status == SolveStatus::kConverged);
  CHECK(info.active <= 2);
  CHECK(u.cwiseAbs().maxCoeff() <= 1e-12);
}

TEST_CASE("SolveRowsQp: nearly parallel independent rows, and fixed variables at large magnitudes (a second reading's cases)") {
  SUBCASE("x0 >= 1 and x0 + d x1 <= 1 - 5d: the optimum (1, -5) for d down to 1e-8, double and float") {
    for (const double d : {1e-2, 1e-4, 1e-6, 1e-7, 1e-8}) {
      CAPTURE(d);
      RowsInstance p;
      p.hessian = Eigen::MatrixXd::Identity(2, 2);
      p.Factor();
      p.linear = Eigen::VectorXd::Zero(2);
      p.lower = Eigen::VectorXd::Constant(2, -10.0);
      p.upper = Eigen::VectorXd::Constant(2, 10.0);
      p.rows.resize(2, 2);
      p.rows << 1, 0, 1, d;
      p.row_lower.resize(2);
      p.row_upper.resize(2);
      p.row_lower << 1.0, -kInf;
      p.row_upper << kInf, 1.0 - 5.0 * d;
      Eigen::VectorXd u;
      const RowsQpInfo info = Solve<2, 2>(p, u);
      CHECK(info.status == SolveStatus::kConverged);
      CHECK(std::abs(u(0) - 1.0) <= 1e-9);
      CHECK(std::abs(u(1) + 5.0) <= 1e-9 / d);
      if (d >= 1e-4) {  // float: the same instance, to float accuracy
        RowsInstance q = p;
        q.RowMaps();
        const Eigen::MatrixXf h = q.hessian.cast<float>(), m = q.inverse_hessian.cast<float>(), mg = q.inverse_hessian_rows.cast<float>(),
                              gram = q.row_gram.cast<float>();
        const Eigen::Matrix<float, 2, 2, Eigen::RowMajor> g = q.rows.cast<float>();
        const Eigen::Vector2f f = q.linear.cast<float>(), lb = q.lower.cast<float>(), ub = q.upper.cast<float>();
        const Eigen::Vector2f rl = q.row_lower.cast<float>(), ru = q.row_upper.cast<float>();
        auto w = std::make_unique<RowsQpWorkspace<float, 2, 2>>();
        Eigen::Vector2f uf;
        const RowsQpInfo fi = SolveRowsQp<float, 2, 2>({h.data(), m.data(), g.data(), mg.data(), gram.data(), 0.999f}, f.data(), lb.data(), ub.data(),
                                                      rl.data(), ru.data(), RowsQpSettings<float>{}, *w, uf.data());
        CHECK(fi.status == SolveStatus::kConverged);
        CHECK(std::abs(uf(1) + 5.0f) <= 1e-3f / static_cast<float>(d));
      }
    }
  }
  SUBCASE("float: two fixed variables and an equality row through the same vertex (not infeasible)") {
    // x0 fixed at -1, x1 in [-1, 1], -2 x0 + x1 = 1: the only point is (-1, -1).
    const float h[4] = {151.47306823730469f, 357.32400512695312f, 357.32400512695312f, 849.52691650390625f};
    Eigen::Matrix2d hd;
    hd << h[0], h[2], h[1], h[3];
    const Eigen::Matrix2d md = hd.inverse();
    const float m[4] = {static_cast<float>(md(0, 0)), static_cast<float>(md(1, 0)), static_cast<float>(md(0, 1)), static_cast<float>(md(1, 1))};
    const float g[2] = {-2.0f, 1.0f};
    const float mg[2] = {m[0] * g[0] + m[2] * g[1], m[1] * g[0] + m[3] * g[1]};
    const float gram[1] = {g[0] * mg[0] + g[1] * mg[1]};
    const float f[2] = {2.0f, 1.0f}, lb[2] = {-1.0f, -1.0f}, ub[2] = {-1.0f, 1.0f}, rl[1] = {1.0f}, ru[1] = {1.0f};
    const double mu = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(hd, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
    auto w = std::make_unique<RowsQpWorkspace<float, 2, 1>>();
    float u[2];
    const RowsQpInfo info = SolveRowsQp<float, 2, 1>({h, m, g, mg, gram, static_cast<float>(0.99 * mu)}, f, lb, ub, rl, ru, RowsQpSettings<float>{}, *w, u);
    CHECK(info.status == SolveStatus::kConverged);
    CHECK(u[0] == -1.0f);
    CHECK(std::abs(u[1] + 1.0f) <= 1e-5f);
  }
  SUBCASE("box-only QPs with 30 % of the variables fixed (lb = ub), |U| up to 1e6: never infeasible") {
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    int fixed_total = 0;
    for (const double magnitude : {1e2, 1e5, 1e6}) {
      for (int trial = 0; trial < 200; ++trial) {
        CAPTURE(magnitude);
        CAPTURE(trial);
        RowsInstance p;
        p.hessian = RandomSpd(rng, 8, 100.0);
        p.Factor();
        p.lower = Eigen::VectorXd::Constant(8, -magnitude);
        p.upper = Eigen::VectorXd::Constant(8, magnitude);
        for (int i = 0; i < 8; ++i) {
          if (unit(rng) < -0.4) {  // fixed at a value inside
            p.lower(i) = p.upper(i) = 0.5 * magnitude * unit(rng);
            ++fixed_total;
          }
        }
        p.linear.resize(8);
        for (int i = 0; i < 8; ++i) p.linear(i) = 300.0 * magnitude * unit(rng);
        p.row_lower.resize(0);
        p.row_upper.resize(0);
        Eigen::VectorXd u;
        const RowsQpInfo info = Solve<8, 0>(p, u);
        CHECK(info.status == SolveStatus::kConverged);
        for (int i = 0; i < 8; ++i) {
          if (p.lower(i) == p.upper(i)) CHECK(u(i) == p.lower(i));
        }
      }
    }
    CHECK(fixed_total > 300);
  }
}

TEST_CASE("SolveRowsQp: infeasible rows, the iteration cap and invalid input give a finite output within the box") {
  std::mt19937 rng(8);
  RowsInstance p = RandomInstance<6, 3>(rng, 10.0);
  Eigen::VectorXd u;
  REQUIRE(Solve<6, 3>(p, u).status == SolveStatus::kConverged);

  SUBCASE("a row beyond the box") {
    p.rows.row(0) = Eigen::RowVectorXd::Unit(6, 2) + Eigen::RowVectorXd::Unit(6, 3);
    p.row_lower(0) = 2.5;  // x2 + x3 ≥ 2.5 with both in [-1, 1]
    p.row_upper(0) = kInf;
    const RowsQpInfo info = Solve<6, 3>(p, u);
    CHECK(info.status == SolveStatus::kInfeasible);
    CHECK(u.allFinite());
    CHECK((u.array() >= -1.0).all());
    CHECK((u.array() <= 1.0).all());
  }
  SUBCASE("two rows that contradict each other") {
    p.rows.row(1) = -p.rows.row(0);
    p.row_lower(0) = 0.1;
    p.row_upper(0) = kInf;
    p.row_lower(1) = 0.1;  // −g x ≥ 0.1 and g x ≥ 0.1
    p.row_upper(1) = kInf;
    CHECK(Solve<6, 3>(p, u).status == SolveStatus::kInfeasible);
    CHECK((u.array().abs() <= 1.0).all());
  }
  SUBCASE("the cap") {
    RowsQpSettings<double> settings;
    settings.max_iterations = 1;
    const RowsQpInfo info = Solve<6, 3>(p, u, settings);
    if (info.iterations >= 1) {
      CHECK(info.status == SolveStatus::kMaxIterations);
      CHECK(info.iterations == 1);
    }
    CHECK((u.array().abs() <= 1.0).all());
  }
  SUBCASE("NaN in f, a row bound or G; lower > upper on a row") {
    const auto expect_invalid = [&](const RowsInstance& q) {
      const RowsQpInfo info = Solve<6, 3>(q, u);
      CHECK(info.status == SolveStatus::kInvalidInput);
      CHECK(u.cwiseAbs().maxCoeff() == 0.0);  // the projection of 0 onto [-1, 1]^6
    };
    RowsInstance q = p;
    q.linear(3) = std::nan("");
    expect_invalid(q);
    q = p;
    q.row_upper(1) = std::nan("");
    expect_invalid(q);
    q = p;
    q.rows(2, 2) = std::nan("");
    expect_invalid(q);
    q = p;
    q.row_lower(0) = 1.0;
    q.row_upper(0) = 0.0;
    expect_invalid(q);
    q = p;
    q.rows.row(2).setZero();
    expect_invalid(q);
  }
}


/// A stored instance (tests/data/qp_rows) solved at its compile-time size, its slacks starting at
/// their lower bound as the step's soft solve does.
template <int Nz, int Nc>
Eigen::VectorXd SolveStored(const test::RowsQpFile& file, RowsQpInfo& info) {
  RowsInstance q;
  q.hessian = file.hessian;
  q.Factor();
  q.rows = file.rows;
  q.RowMaps();
  auto w = std::make_unique<RowsQpWorkspace<double, Nz, Nc>>();
  RowsQpData<double, Nz, Nc> data{q.hessian.data(), q.inverse_hessian.data(), q.rows.data(), q.inverse_hessian_rows.data(),
                                  q.row_gram.data(), q.min_eigenvalue, file.slacks};
  Eigen::VectorXd x(Nz);
  info = SolveRowsQp<double, Nz, Nc>(data, file.linear.data(), file.lower.data(), file.upper.data(), file.row_lower.data(),
                                     file.row_upper.data(), RowsQpSettings<double>{}, *w, x.data());
  return x;
}

TEST_CASE("SolveRowsQp: every stored constrained instance (tests/data/qp_rows) to 1e-6 of the interior-point reference") {
  // The instances are the QPs of the constrained scenarios' steps (tests/examples/constraints_test.cpp
  // writes them), each with the interior-point reference's solution polished to rounding
  // (tests/support/rows_qp_file.hpp). Here: the stored solution is the reference's (recomputed,
  // to 1e-9), and SolveRowsQp's within 1e-6 of it in every entry [N; row units], the bound.
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(HOLDFAST_TEST_DATA_DIR) + "/qp_rows")) {
    if (entry.path().extension() == ".txt") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  REQUIRE(files.size() >= 20);
  double worst = 0.0, worst_reference = 0.0;
  int total_active = 0;
  for (const std::string& path : files) {
    CAPTURE(path);
    const test::RowsQpFile file = test::ReadRowsQpFile(path);
    const Eigen::VectorXd reference = test::SolveRowsQpFileByInteriorPoint(file);
    worst_reference = std::max(worst_reference, (reference - file.solution).cwiseAbs().maxCoeff());
    RowsQpInfo info;
    Eigen::VectorXd x;
    const auto size = std::make_pair(file.hessian.rows(), file.rows.rows());
    if (size == std::make_pair(Eigen::Index(60), Eigen::Index(10))) {
      x = SolveStored<60, 10>(file, info);
    } else if (size == std::make_pair(Eigen::Index(60), Eigen::Index(20))) {
      x = SolveStored<60, 20>(file, info);
    } else if (size == std::make_pair(Eigen::Index(70), Eigen::Index(20))) {
      x = SolveStored<70, 20>(file, info);
    } else if (size == std::make_pair(Eigen::Index(80), Eigen::Index(60))) {
      x = SolveStored<80, 60>(file, info);
    } else {
      FAIL("no compiled size for n = ", size.first, ", m = ", size.second, ": add it to this test's dispatch");
      continue;
    }
    CHECK(info.status == SolveStatus::kConverged);
    const double error = (x - file.solution).cwiseAbs().maxCoeff();
    CHECK(error <= 1e-6);
    worst = std::max(worst, error);
    total_active += info.active;
  }
  MESSAGE(files.size(), " stored instances: worst |x - x_ref| = ", worst, ", stored vs recomputed reference ", worst_reference,
          ", mean active constraints ", static_cast<double>(total_active) / static_cast<double>(files.size()));
  CHECK(worst_reference <= 1e-9);
}

}  // namespace
}  // namespace holdfast::runtime
