// Koch (2017) Appendix A.2 on the koch2017 model: every figure the thesis states as a number.
// The experiments are the ones holdfast-appendix-a2 runs (examples/appendix_a2). Tolerances are
// the table's (BuildTable() explains each one; docs/model.md has the long form): a number the
// thesis states is checked to half a unit in its last digit, a number read off a figure to a
// band with its reason given here.

#include <cmath>
#include <string>

#include <doctest/doctest.h>

#include "appendix_a2/appendix_a2.hpp"

namespace {

namespace a2 = holdfast::examples::appendix_a2;
using Model = a2::Model;

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

// Positive root of a s² + b s − c = 0.
double PositiveRoot(double a, double b, double c) { return (-b + std::sqrt(b * b + 4.0 * a * c)) / (2.0 * a); }

}  // namespace

TEST_CASE("models/appendix_a2: the free rise reaches 0.28 m/s and 2.5 m in 10 s and moves nothing else") {
  const a2::FreeRise rise = a2::RunFreeRise();
  CHECK(std::abs(rise.rising_speed - 0.28) <= 0.005);  // A.2.1 prints 2.8 m/s; A.2.3 and Fig. A.1 say 0.28
  CHECK(std::abs(rise.height_risen - 2.5) <= 0.05);
  CHECK(rise.largest_other_state == 0.0);
}

TEST_CASE("models/appendix_a2: roll released from 45 deg settles quicker than pitch and swings further") {
  const a2::Release roll = a2::RunRollRelease();
  const a2::Release pitch = a2::RunPitchRelease();
  CHECK(roll.settling_time < pitch.settling_time);
  // Fig. A.2's axes (limits rounded outward to 10° ticks): roll minimum in [−20, −10], pitch in [−10, 0].
  CHECK(roll.minimum_angle * kDegPerRad >= -20.0);
  CHECK(roll.minimum_angle * kDegPerRad <= -10.0);
  CHECK(pitch.minimum_angle * kDegPerRad >= -10.0);
  CHECK(pitch.minimum_angle * kDegPerRad <= 0.0);
}

TEST_CASE("models/appendix_a2: full thrust gives 1.6, 0.37, 0.23 and 0.47 m/s in surge, sway, heave down and up") {
  struct Case {
    a2::Motion motion;
    double thesis;
    double half_unit;
    double exact;  // root of the steady force balance of (A.2)–(A.4)
  };
  const Case cases[] = {
      {a2::Motion::kSurge, 1.6, 0.05, PositiveRoot(28.3, 15.0, 100.0)},
      {a2::Motion::kSway, 0.37, 0.005, PositiveRoot(675.0, 20.0, 100.0)},
      {a2::Motion::kHeaveDown, 0.23, 0.005, PositiveRoot(675.0, 20.0, 100.0 - 0.2 / 3.4e-3)},
      {a2::Motion::kHeaveUp, 0.47, 0.005, PositiveRoot(675.0, 20.0, 100.0 + 0.2 / 3.4e-3)},
  };
  for (const Case& c : cases) {
    CAPTURE(a2::VelocityIndex(c.motion));
    const a2::MaxVelocity run = a2::RunMaxVelocity(c.motion);
    CHECK(std::abs(std::abs(run.terminal_velocity) - c.thesis) <= c.half_unit);
    // After 30 s (≥ 29 time constants) the run has settled on the root to far better than 1e-9.
    CHECK(std::abs(std::abs(run.terminal_velocity) - c.exact) <= 1e-9 * c.exact);
  }
  CHECK(a2::RunMaxVelocity(a2::Motion::kHeaveUp).terminal_velocity < 0.0);  // rising
}

TEST_CASE("models/appendix_a2: yaw on the four horizontal thrusters reaches 46-47 deg/s and turns 90 deg in 2.3 s") {
  const a2::MaxVelocity yaw = a2::RunMaxVelocity(a2::Motion::kYaw);
  // Text 47, summary table 46: either, ± half a unit.
  CHECK(yaw.terminal_velocity * kDegPerRad >= 45.5);
  CHECK(yaw.terminal_velocity * kDegPerRad <= 47.5);
  // (A.7) steady state: 3.4e-3·100 + 0.012·100 = 0.017 r (112.5 r + 20).
  CHECK(yaw.terminal_velocity == doctest::Approx(PositiveRoot(112.5, 20.0, 1.54 / 0.017)).epsilon(1e-9));
  CHECK(std::abs(a2::RunYawQuarterTurn() - 2.3) <= 0.05);
}

TEST_CASE("models/appendix_a2: under full pitch thrust the pitch rate swings between 25 and 46 deg/s") {
  // Read off Fig. A.7 (10 deg/s grid): ± a tenth of the grid. The model gives 24.1 and 46.2.
  const a2::PitchRateRange range = a2::RunPitchRateRange();
  CHECK(std::abs(range.minimum * kDegPerRad - 25.0) <= 1.0);
  CHECK(std::abs(range.maximum * kDegPerRad - 46.0) <= 1.0);
}

TEST_CASE("models/appendix_a2: coasting from full speed covers 5.5 m in surge, 1.1 m in sway and 52 deg in yaw") {
  const a2::CoastDown surge = a2::RunCoastDown(a2::Motion::kSurge);
  const a2::CoastDown sway = a2::RunCoastDown(a2::Motion::kSway);
  const a2::CoastDown yaw = a2::RunCoastDown(a2::Motion::kYaw);
  CHECK(std::abs(surge.distance - 5.5) <= 0.05);
  CHECK(std::abs(sway.distance - 1.1) <= 0.05);
  // 52° is not reproduced at ±0.5 (the model gives 51.4); the damping factor 0.017 of (A.7) over
  // its rounding interval 0.0165–0.0175 moves the angle from 53.4° to 49.6° (docs/model.md).
  CHECK(std::abs(yaw.distance * kDegPerRad - 52.0) <= 1.9);
  // Closed form of the whole coast-down: ∫v dt = ln(1 + b v0 / a) / (k b) for v' = −k v (b|v| + a).
  // The run stops at 50 s (Fig. A.9's window); by then the speed is below 1e-3·exp(−0.1365·6)
  // ≈ 4.4e-4 m/s, and what is left to travel is at most that over k·a = 0.1365 s⁻¹: 3.3 mm.
  const double surge_start = a2::RunMaxVelocity(a2::Motion::kSurge).terminal_velocity;
  const double surge_total = std::log(1.0 + 28.3 * surge_start / 15.0) / (9.1e-3 * 28.3);
  CHECK(surge.distance < surge_total);
  CHECK(surge_total - surge.distance < 3.3e-3);
}

TEST_CASE("models/appendix_a2: coasting comes to rest after about 40 s (surge), 50 s (sway) and 15 s (yaw)") {
  // "At rest" is |velocity| ≤ 1e-3. The tail decays like exp(−a t), a the linear damping rate,
  // so a factor 2 in the threshold moves the time by ln2 / a: that is the band.
  const double ln2 = std::log(2.0);
  CHECK(std::abs(a2::RunCoastDown(a2::Motion::kSurge).time_to_rest - 40.0) <= ln2 / (9.1e-3 * 15.0));
  CHECK(std::abs(a2::RunCoastDown(a2::Motion::kSway).time_to_rest - 50.0) <= ln2 / (3.4e-3 * 20.0));
  CHECK(std::abs(a2::RunCoastDown(a2::Motion::kYaw).time_to_rest - 15.0) <= ln2 / (0.017 * 20.0));
}

TEST_CASE("models/appendix_a2: full reverse thrust stops the vehicle in 1.3 s over just under 1 m") {
  const a2::ActiveBraking braking = a2::RunActiveBraking();
  // Not reproduced at ±0.05: the model gives 1.36 s. Read off Fig. A.14 (1 s grid): ± a tenth.
  CHECK(std::abs(braking.time_to_rest - 1.3) <= 0.1);
  CHECK(braking.distance > 0.9);
  CHECK(braking.distance < 1.0);
}

TEST_CASE("models/appendix_a2: the drop-dive enters at 3 m/s straight down") {
  const Model::State<double> x = a2::DropDiveInitialState();
  const Model::State<double> xdot =
      Model{}.Derivative(x, Model::Input<double>::Zero().eval(), Model::Disturbance<double>::Zero().eval());
  CHECK(std::abs(xdot(Model::kNorth)) < 1e-15);  // "no initial momentum in x-direction"
  CHECK(xdot(Model::kDown) == doctest::Approx(3.0).epsilon(1e-15));
  CHECK(x(Model::kPitch) * kDegPerRad == doctest::Approx(-45.0));
}

TEST_CASE("models/appendix_a2: the drop-dive reaches about 2 m at about 2.5 s and surfaces after 10.3 s at x = 2.1 m") {
  const a2::DropDive dive = a2::RunDropDive();
  CHECK(std::abs(dive.max_depth - 2.0) <= 0.05);       // off Fig. A.15, 0.5 m grid
  CHECK(std::abs(dive.max_depth_time - 2.5) <= 0.3);   // the deepest 1 cm lasts from 2.4 s to 3.0 s
  // Not reproduced at ±0.05: the model gives 10.39 s; the rounding of 0.2 in (A.4) alone moves
  // the surfacing time by ±0.15 s (docs/model.md).
  CHECK(std::abs(dive.surfacing_time - 10.3) <= 0.2);
  CHECK(std::abs(dive.surfacing_north - 2.1) <= 0.05);
}

TEST_CASE("models/appendix_a2: every row of the A.2 table is within its tolerance") {
  for (const a2::Row& row : a2::BuildTable()) {
    CAPTURE(row.quantity);
    CAPTURE(row.value);
    CHECK(row.ok());
  }
}
