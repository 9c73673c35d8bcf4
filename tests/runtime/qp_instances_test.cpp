// SolveBoxQp on the 50 thesis QP instances (tests/data/qp), double and float.
#include <memory>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "../../bench/qp_instances.hpp"
#include "holdfast/runtime/box_qp.hpp"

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

// Previous solution shifted by one stage (6 thrusters), last stage repeated: what an MPC loop
// passes as its warm start.
qp_data::Vector ShiftByOneStage(const qp_data::Vector& u) {
  qp_data::Vector shifted = u;
  shifted.head(54) = u.tail(54);
  return shifted;
}

TEST_CASE("qp instances: all 50 load and share one Hessian") {
  REQUIRE(Instances().size() == 50);
  for (const auto& qp : Instances()) CHECK(qp.hessian == Instances().front().hessian);
}

TEST_CASE("SolveBoxQp<double>: every thesis instance to 1e-6 N, cold, warm and shifted warm") {
  const auto& off = Offline();
  const auto data = MakeBoxQpData<double, 60>(off.hessian.data(), off.inverse_hessian.data(),
                                              off.min_eigenvalue, off.max_eigenvalue, off.hessian_norm);
  const BoxQpSettings<double> settings;
  auto workspace = std::make_unique<BoxQpWorkspace<double, 60>>();
  for (const auto& qp : Instances()) {
    CAPTURE(qp.name);
    const qp_data::Vector shifted = ShiftByOneStage(qp.solution);
    const qp_data::Vector* warm_starts[] = {nullptr, &qp.solution, &shifted};
    for (const qp_data::Vector* warm : warm_starts) {
      qp_data::Vector u;
      const SolveInfo info = SolveBoxQp<double, 60>(data, qp.linear, qp.lower, qp.upper,
                                                    WarmStart<double, 60>(warm != nullptr ? warm->data() : nullptr),
                                                    settings, *workspace, u);
      CAPTURE(warm == nullptr ? "cold" : warm == &qp.solution ? "warm" : "shifted");
      CHECK(info.status == SolveStatus::kConverged);
      CHECK(info.optimality <= 1e-6);
      CHECK((u - qp.solution).cwiseAbs().maxCoeff() <= 1e-6);
      CHECK(u.allFinite());
      CHECK((u.array() >= qp.lower.array()).all());
      CHECK((u.array() <= qp.upper.array()).all());
      if (qp.num_active == 0) CHECK(info.newton_iterations == 0);  // Phase 1 finishes
    }
  }
}

TEST_CASE("SolveBoxQp<float>: every thesis instance converges to its float tolerance") {
  const auto& off = Offline();
  const Eigen::Matrix<float, 60, 60> h = off.hessian.cast<float>();
  const Eigen::Matrix<float, 60, 60> m = off.inverse_hessian.cast<float>();
  // Eigenvalue bounds widened by float's rounding of H (relative ≈ 60 · 6e-8 of ‖H‖).
  const auto data = MakeBoxQpData<float, 60>(h.data(), m.data(), float(off.min_eigenvalue * 0.99),
                                             float(off.max_eigenvalue * 1.01), 0.0f);
  const BoxQpSettings<float> settings;
  auto workspace = std::make_unique<BoxQpWorkspace<float, 60>>();
  double worst = 0;
  for (const auto& qp : Instances()) {
    CAPTURE(qp.name);
    const Eigen::Matrix<float, 60, 1> f = qp.linear.cast<float>(), lb = qp.lower.cast<float>(),
                                      ub = qp.upper.cast<float>();
    Eigen::Matrix<float, 60, 1> u;
    const SolveInfo info = SolveBoxQp<float, 60>(data, f, lb, ub, nullptr, settings, *workspace, u);
    CHECK(info.status == SolveStatus::kConverged);
    CHECK(u.allFinite());
    CHECK((u.array() >= lb.array()).all());
    CHECK((u.array() <= ub.array()).all());
    const double error = (u.cast<double>() - qp.solution).cwiseAbs().maxCoeff();
    // Measured: ≤ 4.2e-2 N (docs/solver.md §6); 0.1 N leaves room for compiler differences.
    CHECK(error <= 0.1);
    worst = error > worst ? error : worst;
  }
  MESSAGE("float: worst |U - U*|inf over the 50 instances = " << worst << " N");
}

}  // namespace
}  // namespace holdfast::runtime
