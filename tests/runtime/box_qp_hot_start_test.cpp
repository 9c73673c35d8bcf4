// The hot start across solves (BoxQpSettings::hot_start, detail/box_qp_active_set.hpp) on the
// recorded consecutive-sample sequences (tests/data/qp_sequences): exact on every sample, taken
// when the previous working set still fits, cheaper in iterations than cold, and refused — with
// the solve still exact — when there is no state, after ForgetHotStart, for another M, and when
// the carried factors no longer match M.
#include <algorithm>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "../../bench/qp_instances.hpp"
#include "holdfast/runtime/box_qp.hpp"

namespace holdfast::runtime {
namespace {

using Workspace = BoxQpWorkspace<double, 60>;
using Vector60 = Eigen::Matrix<double, 60, 1>;

struct Sequence {
  std::string name;
  std::vector<qp_data::QpInstance> samples;
};

const std::vector<Sequence>& Sequences() {
  static const std::vector<Sequence> all = [] {
    std::vector<Sequence> sequences;
    for (auto& qp : qp_data::LoadAllQpInstances(std::string(HOLDFAST_TEST_DATA_DIR) + "/qp_sequences")) {
      const std::string name = qp.name.substr(0, qp.name.rfind('_'));  // recovery_pitch_k03 → recovery_pitch
      if (sequences.empty() || sequences.back().name != name) sequences.push_back({name, {}});
      sequences.back().samples.push_back(std::move(qp));
    }
    return sequences;
  }();
  return all;
}

const qp_data::QpOffline& Offline() {
  static const qp_data::QpOffline offline = qp_data::ComputeOffline(Sequences().front().samples.front().hessian);
  return offline;
}

BoxQpData<double, 60> Data(const qp_data::QpOffline& off) {
  return MakeBoxQpData<double, 60>(off.hessian.data(), off.inverse_hessian.data(), off.min_eigenvalue,
                                   off.max_eigenvalue, off.hessian_norm);
}

// The stored solutions are exact to long-double rounding (KKT residual ≤ 1.3e-16 relative,
// tests/data/qp_sequences/README.md), so ‖U − U*‖ ≤ the certified bound + 1e-9 must hold.
constexpr double kStoredError = 1e-9;

TEST_CASE("Hot start: every recorded sequence solved in order is exact on every sample, and costs fewer iterations than cold") {
  REQUIRE(Sequences().size() == 3);
  const auto data = Data(Offline());
  auto hot = std::make_unique<Workspace>();
  auto cold = std::make_unique<Workspace>();
  BoxQpSettings<double> hot_settings;
  hot_settings.hot_start = true;
  const BoxQpSettings<double> cold_settings;
  for (const Sequence& sequence : Sequences()) {
    CAPTURE(sequence.name);
    REQUIRE(sequence.samples.size() >= 16);
    ForgetHotStart(*hot);
    int accepted = 0, hot_iterations = 0, cold_iterations = 0, constrained = 0;
    for (std::size_t k = 0; k < sequence.samples.size(); ++k) {
      const auto& qp = sequence.samples[k];
      CAPTURE(qp.name);
      Vector60 u_hot, u_cold;
      const SolveInfo h = SolveBoxQp<double, 60>(data, qp.linear, qp.lower, qp.upper, nullptr, hot_settings, *hot, u_hot);
      const SolveInfo c = SolveBoxQp<double, 60>(data, qp.linear, qp.lower, qp.upper, nullptr, cold_settings, *cold, u_cold);
      REQUIRE(h.status == SolveStatus::kConverged);
      REQUIRE(c.status == SolveStatus::kConverged);
      CHECK(!c.hot_start_accepted);  // off by default
      CHECK((u_hot - qp.solution).norm() <= h.optimality + kStoredError);
      CHECK((u_hot - u_cold).norm() <= h.optimality + c.optimality);
      if (k == 0) CHECK(!h.hot_start_accepted);  // nothing to start from
      if (h.hot_start_accepted) CHECK(h.phase == SolvePhase::kDualActiveSet);
      accepted += h.hot_start_accepted ? 1 : 0;
      constrained += qp.num_active > 0 ? 1 : 0;
      hot_iterations += h.newton_iterations;
      cold_iterations += c.newton_iterations;
    }
    MESSAGE(sequence.name << ": hot start taken on " << accepted << " of " << sequence.samples.size()
                          << " samples; dual active-set iterations hot " << hot_iterations << ", cold " << cold_iterations);
    // Measured: taken on 15 of 16, 13 of 16 and 19 of 20 samples; iterations 59 %, 61 % and 6 %
    // of cold's (recovery_pitch, recovery_surge, ramp_pitch). Iteration counts are exact, not
    // timings; without the hot start both checks fail.
    CHECK(accepted >= (constrained - 1) * 2 / 3);
    CHECK(hot_iterations * 10 <= cold_iterations * 7);
  }
}

TEST_CASE("Hot start: with the shifted last solution as warm start (as the step passes it), every sample is still exact and cheaper than cold") {
  const auto data = Data(Offline());
  auto hot = std::make_unique<Workspace>();
  auto cold = std::make_unique<Workspace>();
  BoxQpSettings<double> settings;
  settings.hot_start = true;
  for (const Sequence& sequence : Sequences()) {
    CAPTURE(sequence.name);
    ForgetHotStart(*hot);
    Vector60 u = Vector60::Zero(), warm;
    int hot_iterations = 0, cold_iterations = 0;
    for (std::size_t k = 0; k < sequence.samples.size(); ++k) {
      const auto& qp = sequence.samples[k];
      CAPTURE(qp.name);
      warm.head<54>() = u.tail<54>();  // the last plan shifted by one stage, its last stage repeated
      warm.tail<6>() = u.tail<6>();
      const SolveInfo h = SolveBoxQp<double, 60>(data, qp.linear, qp.lower, qp.upper,
                                                 k == 0 ? WarmStart<double, 60>() : WarmStart<double, 60>(warm), settings, *hot, u);
      REQUIRE(h.status == SolveStatus::kConverged);
      CHECK((u - qp.solution).norm() <= h.optimality + kStoredError);
      CHECK(!h.warm_face_accepted);  // with a carried set the warm face is not tried
      Vector60 u_cold;
      const SolveInfo c = SolveBoxQp<double, 60>(data, qp.linear, qp.lower, qp.upper, nullptr, BoxQpSettings<double>(),
                                                 *cold, u_cold);
      hot_iterations += h.newton_iterations;
      cold_iterations += c.newton_iterations;
    }
    MESSAGE(sequence.name << ": with the shifted warm start, dual active-set iterations " << hot_iterations
                          << ", cold " << cold_iterations);
    // Measured: 83 %, 79 % and 7 % of cold's. The guess cuts the carried set where the plan no
    // longer predicts it, so the kept part is shorter than without it (59 %, 61 %, 6 %) but needs
    // fewer of the dear drops (docs/solver.md §4a).
    CHECK(hot_iterations * 10 <= cold_iterations * 9);
  }
}

TEST_CASE("Hot start: on a steady saturated ramp the carried set is the solution: no iteration at all") {
  const auto data = Data(Offline());
  auto hot = std::make_unique<Workspace>();
  BoxQpSettings<double> settings;
  settings.hot_start = true;
  const Sequence& ramp = Sequences().back();
  REQUIRE(ramp.name == "ramp_pitch");
  int free_samples = 0;
  for (const auto& qp : ramp.samples) {
    Vector60 u;
    const SolveInfo info = SolveBoxQp<double, 60>(data, qp.linear, qp.lower, qp.upper, nullptr, settings, *hot, u);
    REQUIRE(info.status == SolveStatus::kConverged);
    free_samples += info.hot_start_accepted && info.newton_iterations == 0 ? 1 : 0;
  }
  // The last 12 samples hold the same 20 bounds (tests/data/qp_sequences/index.csv).
  CHECK(free_samples >= 12);
}

TEST_CASE("Hot start: refused without a usable set — after ForgetHotStart, for another M, with corrupt factors — and the solve is still exact") {
  const auto data = Data(Offline());
  const qp_data::QpOffline copy = Offline();  // the same M at another address
  const auto other = Data(copy);
  BoxQpSettings<double> settings;
  settings.hot_start = true;
  const Sequence& recovery = Sequences().front();
  const auto& first = recovery.samples[3];
  const auto& next = recovery.samples[4];
  auto w = std::make_unique<Workspace>();
  Vector60 u;
  const auto prime = [&] {
    ForgetHotStart(*w);
    REQUIRE(SolveBoxQp<double, 60>(data, first.linear, first.lower, first.upper, nullptr, settings, *w, u).phase ==
            SolvePhase::kDualActiveSet);
  };
  const auto check_next = [&](const BoxQpData<double, 60>& d, bool expect_hot) {
    const SolveInfo info = SolveBoxQp<double, 60>(d, next.linear, next.lower, next.upper, nullptr, settings, *w, u);
    CHECK(info.status == SolveStatus::kConverged);
    CHECK(info.hot_start_accepted == expect_hot);
    CHECK((u - next.solution).norm() <= info.optimality + kStoredError);
  };
  SUBCASE("the same M: taken") {
    prime();
    check_next(data, true);
  }
  SUBCASE("ForgetHotStart") {
    prime();
    ForgetHotStart(*w);
    check_next(data, false);
  }
  SUBCASE("another M (by address)") {
    prime();
    check_next(other, false);
  }
  SUBCASE("carried factors that no longer match M (T off by 1 %): the drift test refuses") {
    prime();
    for (double& t : w->inverse_factor_storage) t *= 1.01;
    check_next(data, false);
  }
  SUBCASE("hot_start off") {
    prime();
    settings.hot_start = false;
    check_next(data, false);
  }
}

}  // namespace
}  // namespace holdfast::runtime
