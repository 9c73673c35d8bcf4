// A short version of the closed-loop validation, so it cannot silently rot: pitch and surge with
// MPC at c = 100 % and 0 % and PILIM.
#include <doctest/doctest.h>

#include <Eigen/LU>

#include "closed_loop.hpp"
#include "scenario_runs.hpp"
#include "holdfast/gen/generate.hpp"
#include "holdfast/gen/spec.hpp"

namespace holdfast::validation {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

const gen::GeneratedController& Koch2017() {
  static const gen::GeneratedController g = gen::Generate(gen::ParseSpecFile(HOLDFAST_SOURCE_DIR "/specs/koch2017.toml"));
  return g;
}

/// Steady state of the linear closed loop x+ = A x + B u + W w with the unconstrained MPC law
/// u = Kx x + Kw Wseq (rows 0..5 of −H⁻¹[Fx Fw]) under the constant disturbance w, previewed as c·w.
Eigen::VectorXd LinearSteadyState(const Scenario& s, double certainty) {
  const auto& g = Koch2017();
  const Eigen::MatrixXd Kx = -(g.qp.hessian_inverse * g.qp.state_map).topRows(6);
  const Eigen::MatrixXd Kw = -(g.qp.hessian_inverse * g.qp.preview_map).topRows(6);
  const Eigen::VectorXd w = s.Disturbance(s.duration);  // the constant level after the ramp
  const Eigen::VectorXd preview = (certainty * w).replicate(g.qp.horizon, 1);
  const Eigen::MatrixXd& A = g.discrete.state;
  const Eigen::MatrixXd& B = g.discrete.input;
  const Eigen::MatrixXd closed = Eigen::MatrixXd::Identity(12, 12) - A - B * Kx;
  return closed.partialPivLu().solve(g.discrete.disturbance * w + B * (Kw * preview + Kx * Eigen::VectorXd::Zero(12)));
}


TEST_CASE("Closed loop: with no bound active the MPC settles where the linear closed loop predicts") {
  // After the ramp the disturbance is constant for 30 s, far longer than the MPC's closed-loop
  // time constants (< 2 s), and the plant's nonlinearity at the resulting sub-degree angles is
  // O(θ²/6) ≈ 1e-4 relative; 2e-3 relative (plus 1e-9 absolute) covers both.
  for (const Scenario& s : {LoadScenario("pitch"), LoadScenario("surge")}) {
    for (double c : {1.0, 0.0}) {
      CAPTURE(s.name);
      CAPTURE(c);
      const RunResult run = RunLabel(s, "mpc", c);
      const Eigen::VectorXd predicted = LinearSteadyState(s, c);
      CHECK(run.metrics.invalid_samples == 0);
      CHECK(run.metrics.capped_samples == 0);
      CHECK(run.metrics.final_theta_deg == doctest::Approx(predicted(10) * kRadToDeg).epsilon(2e-3).scale(1e-9));
      CHECK(run.metrics.final_x_m == doctest::Approx(predicted(6)).epsilon(2e-3).scale(1e-9));
      CHECK(run.metrics.max_abs_thrust_n < 50.0);  // no bound active: the linear argument holds
    }
  }
}

TEST_CASE("Closed loop: pitch peaks agree with the thesis where its set-up determines them") {
  const Scenario s = LoadScenario("pitch");
  // Thesis §4.3.1: PILIM reduces the peak pitch to 0.2° (two digits: 0.15–0.25); MPC with full
  // preview to the order of 0.01° (Fig. 4.6 peaks at 0.01–0.015°; band 0.005–0.02).
  const RunResult pilim = RunLabel(s, "pilim", 0.0);
  CHECK(pilim.metrics.peak_abs_theta_deg > 0.15);
  CHECK(pilim.metrics.peak_abs_theta_deg < 0.25);
  const RunResult full = RunLabel(s, "mpc", 1.0);
  CHECK(full.metrics.peak_abs_theta_deg > 0.005);
  CHECK(full.metrics.peak_abs_theta_deg < 0.02);
  // Without preview the MPC is a linear feedback: worse than PILIM (thesis), but its offset
  // follows the linear closed loop above rather than the thesis's 5.4° (docs/validation.md).
  const RunResult none = RunLabel(s, "mpc", 0.0);
  CHECK(none.metrics.peak_abs_theta_deg > pilim.metrics.peak_abs_theta_deg);
  // The heave thrusters settle about 34 N apart (thesis §4.3.1.1). (A.6) balances the moment as
  // 0.01 (F5 − F6) = 0.017 · 20 N m, so 34.0 N; the lever arm alone would give 20 / 0.6 = 33.3 N
  // (the appendix's two-digit coefficients, docs/model.md).
  const auto& last = full.rows.back().thrust;
  CHECK(last(4) - last(5) == doctest::Approx(0.017 * 20.0 / 0.01).epsilon(1e-3));
}

TEST_CASE("Closed loop: surge peaks agree with the thesis where its set-up determines them") {
  const Scenario s = LoadScenario("surge");
  // Thesis §4.3.2: PILIM confines x to a few mm (1–5 mm); MPC c = 100 % to a few tenths of a mm
  // (0.1–0.5 mm); open loop drifts by about 20 m in 40 s (we allow 15–25 m).
  const RunResult pilim = RunLabel(s, "pilim", 0.0);
  CHECK(pilim.metrics.peak_abs_x_m > 1e-3);
  CHECK(pilim.metrics.peak_abs_x_m < 5e-3);
  const RunResult full = RunLabel(s, "mpc", 1.0);
  CHECK(full.metrics.peak_abs_x_m > 1e-4);
  CHECK(full.metrics.peak_abs_x_m < 5e-4);
  const RunResult open = RunLabel(s, "open_loop", 0.0);
  CHECK(open.metrics.peak_abs_x_m > 15.0);
  CHECK(open.metrics.peak_abs_x_m < 25.0);
  // The surge thrusters settle at about 10 N each against the 20 N disturbance (§4.3.2.1).
  const auto& last = full.rows.back().thrust;
  CHECK(last(0) == doctest::Approx(-10.0).epsilon(0.01));
  CHECK(last(1) == doctest::Approx(-10.0).epsilon(0.01));
}

TEST_CASE("Closed loop: offset-free MPC without preview beats PILIM 3x and settles with zero pose error") {
  for (const Scenario& s : {LoadScenario("pitch"), LoadScenario("surge")}) {
    CAPTURE(s.name);
    const bool pitch = s.name == "pitch";
    const RunResult pilim = RunLabel(s, "pilim", 0.0);
    const RunResult none = RunLabel(s, "mpc_offset_free", 0.0);
    const auto peak = [&](const RunResult& r) { return pitch ? r.metrics.peak_abs_theta_deg : r.metrics.peak_abs_x_m; };
    CHECK(peak(none) * 3.0 < peak(pilim));
    // Integral action through d̂: the offset decays to rounding (1e-6 is the bar).
    CHECK(none.metrics.final_pose_error < 1e-6);
    CHECK(none.metrics.capped_samples == 0);
    // With full preview it stays within 10 % of the plain MPC's peak.
    const RunResult full = RunLabel(s, "mpc_offset_free", 1.0);
    const RunResult plain = RunLabel(s, "mpc", 1.0);
    CHECK(peak(full) <= 1.1 * peak(plain));
  }
}

TEST_CASE("Closed loop: with a 25 N rate limit and a 0.1 s thruster lag no input violates a bound") {
  for (const char* name : {"pitch_thruster_lag", "surge_thruster_lag"}) {
    const Scenario s = LoadScenario(name);
    REQUIRE(s.rate_limit == 25.0);
    REQUIRE(s.thruster_lag == 0.1);
    for (const char* label : {"mpc", "mpc_offset_free", "pilim"}) {
      CAPTURE(name);
      CAPTURE(label);
      const RunResult run = RunLabel(s, label, 0.0);
      CHECK(run.metrics.max_abs_thrust_n <= 50.0);
      CHECK(run.metrics.max_rate_n <= s.rate_limit + 1e-12);  // one rounding of F ± 25 N
      CHECK(run.metrics.invalid_samples == 0);
      if (std::string(label) == "mpc_offset_free") CHECK(run.metrics.final_pose_error < 1e-6);
    }
  }
}

}  // namespace
}  // namespace holdfast::validation
