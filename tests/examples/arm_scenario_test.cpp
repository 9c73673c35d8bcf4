// The BlueROV2 Heavy with its Reach Alpha 5 at work (scenarios/arm_bluerov2.toml), short
// enough for ctest: the MPC's static offset without preview against the linear closed loop, the
// order of the controllers, and no bound or iteration cap reached.
#include <doctest/doctest.h>

#include <cmath>

#include <Eigen/LU>

#include "closed_loop.hpp"
#include "scenario_runs.hpp"
#include "holdfast/gen/generate.hpp"
#include "holdfast/gen/spec.hpp"

namespace holdfast::validation {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

RunResult Run(const char* label, double certainty) { return RunLabel(LoadScenario("arm_bluerov2"), label, certainty); }

}  // namespace

TEST_CASE("Arm scenario: without preview the MPC holds the stowed arm at the linear closed loop's static offset") {
  // The stowed arm's wrench is constant before 5 s and after 25 s; the record starts after a
  // 20 s pre-roll and ends 15 s after the task, both far beyond the closed loop's 0.1 s time
  // constant. The plant's arm wrench tilts with the vehicle: w = w0 + G δη, G = ∂τ_arm/∂(φ, θ)
  // at level (central differences, error ~1e-10). What remains is the plant's nonlinearity at
  // the 0.7° offset, O(θ²) ≈ 1e-4 relative; tolerance 2e-3.
  const gen::GeneratedController g = gen::Generate(gen::ParseSpecFile(HOLDFAST_SOURCE_DIR "/specs/bluerov2_heavy.toml"));
  const Eigen::MatrixXd kx = -(g.qp.hessian_inverse * g.qp.state_map).topRows(8);
  const Scenario scenario = LoadScenario("arm_bluerov2");
  const auto tilted = [&](double roll, double pitch) { return scenario.Disturbance(0.0, scenario.GravityBody(roll, pitch)); };
  Eigen::MatrixXd tilt = Eigen::MatrixXd::Zero(6, 12);
  const double h = 1e-5;
  tilt.col(9) = (tilted(h, 0.0) - tilted(-h, 0.0)) / (2.0 * h);
  tilt.col(10) = (tilted(0.0, h) - tilted(0.0, -h)) / (2.0 * h);
  const Eigen::MatrixXd closed =
      Eigen::MatrixXd::Identity(12, 12) - g.discrete.state - g.discrete.input * kx - g.discrete.disturbance * tilt;
  const Eigen::VectorXd offset = closed.partialPivLu().solve(g.discrete.disturbance * scenario.Disturbance(0.0));
  const RunResult none = Run("mpc", 0.0);
  CHECK(none.metrics.final_theta_deg == doctest::Approx(offset(10) * kRadToDeg).epsilon(2e-3).scale(1e-12));
  CHECK(none.metrics.final_x_m == doctest::Approx(offset(6)).epsilon(2e-3).scale(1e-12));
  CHECK(none.rows.back().state(9) == doctest::Approx(offset(9)).epsilon(2e-3).scale(1e-12));
  CHECK(none.rows.front().state(10) == doctest::Approx(offset(10)).epsilon(2e-3).scale(1e-12));  // the pre-roll reached it
  CHECK(none.metrics.invalid_samples == 0);
  CHECK(none.metrics.capped_samples == 0);
  CHECK(none.metrics.max_abs_thrust_n < 30.0);
}

TEST_CASE("Arm scenario: full preview beats PILIM, which beats no preview, and offset-free MPC and PILIM return to the origin") {
  const RunResult full = Run("mpc", 1.0);
  const RunResult none = Run("mpc", 0.0);
  const RunResult pilim = Run("pilim", 0.0);
  const RunResult offset_free = Run("mpc_offset_free", 0.0);
  CHECK(full.metrics.peak_abs_theta_deg < 0.02);
  CHECK(full.metrics.peak_abs_theta_deg < pilim.metrics.peak_abs_theta_deg);
  CHECK(pilim.metrics.peak_abs_theta_deg < none.metrics.peak_abs_theta_deg);
  CHECK(offset_free.metrics.peak_abs_theta_deg < pilim.metrics.peak_abs_theta_deg);
  CHECK(offset_free.metrics.final_pose_error < 1e-6);
  CHECK(pilim.metrics.final_pose_error < 1e-6);
  for (const RunResult* r : {&full, &offset_free}) {
    CHECK(r->metrics.invalid_samples == 0);
    CHECK(r->metrics.capped_samples == 0);
    CHECK(r->metrics.max_abs_thrust_n < 30.0);
  }
  CHECK(full.thrust_names.size() == 8);
  CHECK(full.rows.back().thrust.size() == 8);
}

TEST_CASE("Arm scenario: the 4 s move-blocked horizon (bluerov2_heavy_long) holds station as the 0.5 s controller does") {
  // N = 80 in 10 blocks against N = 10 (issue 18: within 5 % of its peaks or better). With half
  // and no preview the peaks are set by the unpreviewed wrench and the plan: each of the six
  // within 5 % or better. With the exact preview both stay within thousandths of a degree and
  // hundredths of a millimetre (the plant's nonlinearity; the roll peak 0.0018 against 0.0009
  // degrees), asserted against the arm's tolerance instead.
  const Scenario scenario = LoadScenario("arm_bluerov2");
  for (const double certainty : {0.5, 0.0}) {
    CAPTURE(certainty);
    const RunResult shortest = RunLabel(scenario, "mpc", certainty);
    const RunResult blocked = RunLabel(scenario, "bluerov2_heavy_long", certainty);
    CHECK(blocked.metrics.peak_abs_x_m <= 1.05 * shortest.metrics.peak_abs_x_m);
    CHECK(blocked.metrics.peak_abs_y_m <= 1.05 * shortest.metrics.peak_abs_y_m);
    CHECK(blocked.metrics.peak_abs_z_m <= 1.05 * shortest.metrics.peak_abs_z_m);
    CHECK(blocked.metrics.peak_abs_phi_deg <= 1.05 * shortest.metrics.peak_abs_phi_deg);
    CHECK(blocked.metrics.peak_abs_theta_deg <= 1.05 * shortest.metrics.peak_abs_theta_deg);
    CHECK(blocked.metrics.peak_abs_psi_deg <= 1.05 * shortest.metrics.peak_abs_psi_deg);
    CHECK(blocked.metrics.invalid_samples == 0);
    CHECK(blocked.metrics.capped_samples == 0);
  }
  const RunResult full = RunLabel(scenario, "bluerov2_heavy_long", 1.0);
  CHECK(full.metrics.peak_abs_theta_deg < 0.02);
  CHECK(full.metrics.peak_abs_phi_deg < 0.02);
  CHECK(full.metrics.peak_abs_x_m < 1e-4);
  CHECK(full.metrics.peak_abs_z_m < 1e-4);
}

TEST_CASE("Arm scenario: open loop, trimmed for the stowed arm, tilts the vehicle by tens of degrees") {
  // The reach adds ~1.3 N m of nose-down moment against 1.3 N m/rad of hydrostatic stiffness.
  const RunResult open = Run("open_loop", 0.0);
  CHECK(open.metrics.peak_abs_theta_deg > 30.0);
  CHECK(open.rows.front().state.tail<6>().cwiseAbs().maxCoeff() < 1e-12);  // it starts at the equilibrium
}

}  // namespace holdfast::validation
