// Navigation in the loop: the sensors of a scenario or campaign case (their file keys and their
// simulation: rates, latency, dropouts, noise), controllers with an estimator fed their readings,
// a known thruster failure, and the capacity argument for single failures.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "closed_loop.hpp"
#include "scenario_runs.hpp"
#include "sensor.hpp"

namespace holdfast::validation {
namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;

const char* kBase = R"(
name = "nav"
duration = 2.0
controllers = ["pilim"]
[faults]
)";

std::string FaultsError(const std::string& keys) {
  try {
    ParseScenarioText(std::string(kBase) + keys, "nav.toml");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

const SensorSpec& Named(const std::vector<SensorSpec>& sensors, const std::string& name) {
  for (const SensorSpec& s : sensors) {
    if (s.name == name) return s;
  }
  FAIL("no sensor ", name);
  return sensors.front();
}

}  // namespace

TEST_CASE("Sensors in a file: the default set, a table that changes some keys, and errors that name the field and the fix") {
  const Scenario all = ParseScenarioText(std::string(kBase) + "sensors = \"default\"\n", "nav.toml");
  REQUIRE(all.faults.sensors.size() == 4);
  const SensorSpec& imu = Named(all.faults.sensors, "imu");
  CHECK(imu.rate_hz == 100.0);
  CHECK(imu.sigma[0] == doctest::Approx(0.5 * kDegree));
  CHECK(imu.sigma[3] == 0.002);
  CHECK(Named(all.faults.sensors, "dvl").dropout == 0.1);
  CHECK(Named(all.faults.sensors, "fix").latency_s == 0.4);
  CHECK(Named(all.faults.sensors, "fix").states == std::vector<int>{6, 7});
  CHECK(Named(all.faults.sensors, "depth").states == std::vector<int>{8});

  const Scenario some =
      ParseScenarioText(std::string(kBase) + "sensors = { imu = { angle_deg = 1.0 }, fix = { sigma_m = 0.1, rate_hz = 2.0 } }\n", "nav.toml");
  REQUIRE(some.faults.sensors.size() == 2);
  CHECK(Named(some.faults.sensors, "imu").sigma[1] == doctest::Approx(kDegree));
  CHECK(Named(some.faults.sensors, "imu").sigma[4] == 0.002);  // unnamed keys keep the default
  CHECK(Named(some.faults.sensors, "fix").sigma[1] == 0.1);
  CHECK(Named(some.faults.sensors, "fix").rate_hz == 2.0);
  CHECK(Named(some.faults.sensors, "fix").latency_s == 0.4);

  CHECK(FaultsError("sensors = \"all\"\n").find("nav.toml: [faults].sensors: unknown sensor set \"all\". Fix: write sensors = \"default\"") == 0);
  CHECK(FaultsError("sensors = { gps = {} }\n").find("[faults].sensors.gps: unknown table") != std::string::npos);
  CHECK(FaultsError("sensors = { gps = {} }\n").find("Fix: remove it or use one of: imu, depth, dvl, fix") != std::string::npos);
  CHECK(FaultsError("sensors = { imu = { rate_hz = 30.0 } }\n")
            .find("[faults].sensors.imu.rate_hz: the period 1/30 s is not a whole number of 1 ms plant steps") != std::string::npos);
  CHECK(FaultsError("sensors = { fix = { latency_s = 0.0005 } }\n").find("[faults].sensors.fix.latency_s: 0.0005 s is not a multiple") !=
        std::string::npos);
  CHECK(FaultsError("sensors = { dvl = { dropout = 1.0 } }\n").find("[faults].sensors.dvl.dropout: 1 is outside [0, 0.99]") != std::string::npos);
  CHECK(FaultsError("sensors = { depth = { sigma_mps = 0.1 } }\n").find("[faults].sensors.depth.sigma_mps: unknown key") != std::string::npos);
  CHECK(FaultsError("sensors = {}\n").find("[faults].sensors: no sensor listed") != std::string::npos);
  CHECK(FaultsError("sensors = \"default\"\nnoise = { position_m = 0.02 }\n")
            .find("[faults].noise: the measured-state noise does not apply with sensors") != std::string::npos);
  CHECK(FaultsError("computation_delay = \"yes\"\n").find("[faults].computation_delay: expected true or false") != std::string::npos);
  CHECK(FaultsError("failure_known = true\n").find("[faults].failure_known: no failed thruster to know of") != std::string::npos);
  CHECK(FaultsError("failed_thruster = \"F1\"\nfailure_known = 1\n").find("[faults].failure_known: expected true or false") != std::string::npos);
}

TEST_CASE("Sensors in the simulation: each reads its states at its rate, arrives after its latency or is lost, with its noise") {
  Faults faults;
  faults.sensors = DefaultSensors();
  faults.measurement_delay = 0.2;  // added to every sensor's latency
  faults.noise_seed = 11;
  Sensor sensor(faults, 1e-3);
  sensor.KeepReadings(true);
  State truth = State::Zero();
  for (int i = 0; i < 12; ++i) truth(i) = 0.1 * (i + 1);
  const long steps = 60000;  // 60 s
  std::map<int, int> count;
  std::map<int, double> sum_sq;
  std::map<int, long> lag;
  bool lag_exact = true, ordered = true, navigation_newest = true;
  for (long i = 0; i < steps; ++i) {
    const State navigation = sensor.Measure(i, truth);
    long last_taken = -1;
    for (const SensorReading& r : sensor.TakeReadings()) {
      ++count[r.state];
      sum_sq[r.state] += (r.value - truth(r.state)) * (r.value - truth(r.state));
      const long expected = r.state >= 6 && r.state <= 7 ? 600 : 200;  // fix 0.4 s, the others 0 s, + 0.2 s
      lag_exact &= i - r.taken_step == expected;
      ordered &= r.taken_step >= last_taken;
      last_taken = r.taken_step;
      navigation_newest &= navigation(r.state) == r.value;  // what a controller without an estimator measures
    }
  }
  CHECK(lag_exact);
  CHECK(ordered);
  CHECK(navigation_newest);
  // Readings that arrived within the 60 s: (60 s − latency) · rate, the DVL's less its dropouts.
  CHECK(count[10] == 5980);  // imu, 100 Hz, 0.2 s late
  CHECK(count[8] == 598);    // depth, 10 Hz
  CHECK(count[6] == 60);     // fix, 1 Hz, 0.6 s late: taken at 0 … 59 s, arrived by 59.6 s
  const double dvl_events = 299.0;
  const double kept = count[0] / dvl_events;
  // 10 % dropouts: over 299 events the kept fraction has σ ≈ 1.7 %; within ±5 % is ≈ 3σ.
  CHECK(kept > 0.85);
  CHECK(kept < 0.95);
  CHECK(count[1] == count[0]);  // a dropout loses all three axes at once
  // The noise: σ estimated from n readings has a relative σ of 1/√(2n): 5980 → 0.9 %, 598 → 2.9 %,
  // 60 → 9 %; the bounds are about 3 of those.
  CHECK(std::sqrt(sum_sq[10] / count[10]) == doctest::Approx(0.5 * kDegree).epsilon(0.05));
  CHECK(std::sqrt(sum_sq[4] / count[4]) == doctest::Approx(0.002).epsilon(0.05));
  CHECK(std::sqrt(sum_sq[8] / count[8]) == doctest::Approx(0.02).epsilon(0.08));
  CHECK(std::sqrt(sum_sq[6] / count[6]) == doctest::Approx(0.02).epsilon(0.3));
}

TEST_CASE("Estimator controllers in the loop: the vehicle's sensors and a one-sample delay, where the raw-measurement MPC fails") {
  Scenario pitch = LoadScenario("pitch");
  pitch.duration = 20.0;
  RunSpec raw = LabelSpec(pitch, "mpc", 1.0, 1000);
  raw.faults.sensors = DefaultSensors();
  raw.faults.noise_seed = 5;
  RunSpec estimated = raw;
  estimated.controller = {"koch2017_estimator", "koch2017_estimator"};
  const RunMetrics r = RunClosedLoop(raw).metrics;
  const RunMetrics e = RunClosedLoop(estimated).metrics;
  MESSAGE("sensors: raw MPC peak |theta| ", r.peak_abs_theta_deg, " deg |x| ", r.peak_abs_x_m, " m; estimator MPC ", e.peak_abs_theta_deg,
          " deg ", e.peak_abs_x_m, " m");
  // The raw MPC acts on the newest reading of each state (position only once a second and 0.4 s
  // old): it leaves the arm's tolerance by far; the estimator MPC stays within it.
  CHECK(std::max(r.peak_abs_x_m, r.peak_abs_z_m) > 0.2);
  CHECK(e.peak_abs_theta_deg < 1.0);
  CHECK(std::max({e.peak_abs_x_m, e.peak_abs_y_m, e.peak_abs_z_m}) < 0.05);
  CHECK(e.invalid_samples == 0);

  // A whole-state measurement one sample old (the campaign's delay_one_sample): the estimator
  // fuses it at its age and predicts through the inputs applied since, which the raw MPC cannot.
  RunSpec delayed = LabelSpec(pitch, "mpc", 1.0, 1000);
  const double nominal = RunClosedLoop(delayed).metrics.peak_abs_theta_deg;
  delayed.faults.measurement_delay = 0.2;
  RunSpec delayed_estimated = delayed;
  delayed_estimated.controller = {"koch2017_estimator", "koch2017_estimator"};
  const double raw_delayed = RunClosedLoop(delayed).metrics.peak_abs_theta_deg;
  const double estimated_delayed = RunClosedLoop(delayed_estimated).metrics.peak_abs_theta_deg;
  MESSAGE("0.2 s delay: peak |theta| nominal ", nominal, " deg, raw ", raw_delayed, ", estimator ", estimated_delayed);
  CHECK(raw_delayed > 10.0 * nominal);
  CHECK(estimated_delayed < 4.0 * nominal);

  // The offset-free estimator controller (its estimator carries the disturbance states) too.
  RunSpec offset_free = estimated;
  offset_free.controller = {"koch2017_offset_free_estimator", "koch2017_offset_free_estimator"};
  const RunMetrics o = RunClosedLoop(offset_free).metrics;
  CHECK(o.peak_abs_theta_deg < 1.0);
  CHECK(std::max({o.peak_abs_x_m, o.peak_abs_y_m, o.peak_abs_z_m}) < 0.05);
}

TEST_CASE("Computation delay: the thrust applied one sample late, which only the controller that models it survives") {
  Scenario pitch = LoadScenario("pitch");
  pitch.duration = 20.0;
  RunSpec plain = LabelSpec(pitch, "koch2017_estimator", 1.0, 50);
  const double on_time = RunClosedLoop(plain).metrics.peak_abs_theta_deg;
  plain.faults.computation_delay = true;  // the firmware applies every computed thrust at the next sample
  RunSpec modelled = plain;
  modelled.controller = {"koch2017_estimator_delayed", "koch2017_estimator_delayed"};
  const RunResult late = RunClosedLoop(plain);
  const RunResult planned = RunClosedLoop(modelled);
  MESSAGE("peak |theta|: on time ", on_time, " deg; one sample late, not modelled ", late.metrics.peak_abs_theta_deg, ", modelled ",
          planned.metrics.peak_abs_theta_deg);
  CHECK(late.metrics.peak_abs_theta_deg > 1.0);
  // Planned from the prediction one sample ahead, through the thrust being applied and the
  // previewed disturbance over that sample, the loop keeps the on-time peak (0.0094° against
  // 0.0105°); predicting with w[k] held instead of the preview's interval mean gave 0.036°.
  CHECK(planned.metrics.peak_abs_theta_deg < 1.5 * on_time);
  CHECK(planned.metrics.invalid_samples == 0);
  // The applied thrust lags the computed one by exactly one sample: the row logged at sample k
  // (every 200 plant steps of 1 ms) carries what the step computed at sample k − 1.
  modelled.keep_step_inputs = true;
  modelled.log_every = 200;
  const RunResult logged = RunClosedLoop(modelled);
  int checked = 0;
  bool lagged = true;
  for (size_t k = 1; k < logged.rows.size() && k < logged.samples.size(); ++k) {
    for (int i = 0; i < 6; ++i) lagged &= logged.rows[k].thrust(i) == logged.samples[k - 1].thrust[static_cast<size_t>(i)];
    ++checked;
  }
  CHECK(lagged);
  CHECK(checked == 99);  // samples 1 … 99 of the 100 in 20 s
}

TEST_CASE("A known thruster failure: the generated controller commands 0 N on it and holds station where the capacity allows") {
  Scenario pitch = LoadScenario("pitch");
  pitch.duration = 20.0;
  RunSpec spec = LabelSpec(pitch, "mpc", 1.0, 50);
  spec.faults.failed_thruster = 0;  // F1, a surge thruster: survivable (below)
  spec.faults.failure_known = true;
  const RunResult run = RunClosedLoop(spec);
  bool zero = true;
  for (const LogRow& row : run.rows) zero &= row.thrust(0) == 0.0;
  CHECK(zero);
  CHECK(run.metrics.peak_abs_theta_deg < 1.0);
  CHECK(std::max(run.metrics.peak_abs_x_m, run.metrics.peak_abs_z_m) < 0.05);
  // Not told, the controller keeps commanding F1 (the plant gives 0 N): the plan differs.
  RunSpec unknown = spec;
  unknown.faults.failure_known = false;
  bool commanded = false;
  for (const LogRow& row : RunClosedLoop(unknown).rows) commanded |= row.thrust(0) != 0.0;
  CHECK(commanded);
}

TEST_CASE("Capacity: which single failures no controller survives (koch2017: the heave pair, BlueROV2 Heavy: none)") {
  for (const char* name : {"pitch", "surge"}) {
    CAPTURE(name);
    const std::vector<FailureCapacity> report = SingleFailureCapacity(LabelSpec(LoadScenario(name), "mpc", 1.0));
    REQUIRE(report.size() == 6);
    for (int i = 0; i < 4; ++i) {
      CAPTURE(report[static_cast<size_t>(i)].thruster);
      CHECK(report[static_cast<size_t>(i)].survivable);
      CHECK(report[static_cast<size_t>(i)].worst_residual < 1e-6);
    }
    // F5 or F6 alone cannot give the 58.8 N of net buoyancy without a pitch moment the righting
    // moment cannot hold: a residual of tens of N m from the start.
    for (int i = 4; i < 6; ++i) {
      CAPTURE(report[static_cast<size_t>(i)].thruster);
      CHECK_FALSE(report[static_cast<size_t>(i)].survivable);
      CHECK(report[static_cast<size_t>(i)].worst_residual > 20.0);
    }
  }
  const std::vector<FailureCapacity> rov = SingleFailureCapacity(LabelSpec(LoadScenario("arm_bluerov2"), "mpc", 1.0));
  REQUIRE(rov.size() == 8);
  for (const FailureCapacity& f : rov) {
    CAPTURE(f.thruster);
    CHECK(f.survivable);
  }
}


TEST_CASE("Estimator warm-up: the filter converges on the held vehicle first, so the controller's first samples act on a converged estimate") {
  // The campaign's sensor_noise case (position 2 cm, attitude 0.5 deg, velocity 0.02 m/s, rate
  // 0.002 rad/s, held 0.2 s). Without a warm-up the first estimate is the first reading, whose
  // attitude error the thesis's high-gain weights turn into a saturated command: every failure of
  // that case over 100 runs was a peak in the first 0.9 s (docs/reliability.md §3).
  Scenario pitch = LoadScenario("pitch");
  pitch.duration = 2.0;
  RunSpec spec = LabelSpec(pitch, "mpc", 1.0, 1000);
  spec.controller = {"koch2017_estimator", "koch2017_estimator"};
  spec.keep_step_inputs = true;
  for (int i = 0; i < 3; ++i) spec.faults.noise_sigma(6 + i) = 0.02;
  for (int i = 0; i < 3; ++i) spec.faults.noise_sigma(9 + i) = 0.5 * kDegree;
  for (int i = 0; i < 3; ++i) spec.faults.noise_sigma(i) = 0.02;
  for (int i = 0; i < 3; ++i) spec.faults.noise_sigma(3 + i) = 0.002;
  constexpr int kSeeds = 20;
  double attitude_sq[2] = {0, 0}, velocity_sq[2] = {0, 0}, peak[2] = {0, 0};
  for (int warm = 0; warm < 2; ++warm) {
    RunSpec s = spec;
    s.scenario.estimator_warmup = warm ? 5.0 : 0.0;
    for (int seed = 1; seed <= kSeeds; ++seed) {
      s.faults.noise_seed = static_cast<std::uint64_t>(seed);
      const RunResult run = RunClosedLoop(s);
      REQUIRE(!run.samples.empty());
      REQUIRE(run.samples.front().time == 0.0);  // the warm-up is not recorded
      // The step's state argument at t = 0 is x_p + x̂[0|0]; the vehicle is at rest at the origin.
      const std::vector<double>& x = run.samples.front().inputs;
      for (int i = 9; i < 12; ++i) attitude_sq[warm] += x[static_cast<size_t>(i)] * x[static_cast<size_t>(i)];
      for (int i = 0; i < 3; ++i) velocity_sq[warm] += x[static_cast<size_t>(i)] * x[static_cast<size_t>(i)];
      peak[warm] = std::max(peak[warm], run.metrics.peak_abs_theta_deg);
    }
  }
  const double attitude_rms[2] = {std::sqrt(attitude_sq[0] / (3 * kSeeds)), std::sqrt(attitude_sq[1] / (3 * kSeeds))};
  const double velocity_rms[2] = {std::sqrt(velocity_sq[0] / (3 * kSeeds)), std::sqrt(velocity_sq[1] / (3 * kSeeds))};
  MESSAGE("estimate error at t = 0, without / with a 5 s warm-up: attitude ", attitude_rms[0], " / ", attitude_rms[1], " rad, velocity ",
          velocity_rms[0], " / ", velocity_rms[1], " m/s; peak |theta| in 2 s ", peak[0], " / ", peak[1], " deg");
  // Without the warm-up the error is the first reading's (σ = 0.0087 rad, 0.02 m/s, within the
  // sampling spread of 60 draws); with it, about the filter's steady-state std (0.0018 rad, the
  // generator's print for this filter), so at most half the first.
  CHECK(std::abs(attitude_rms[0] / (0.5 * kDegree) - 1.0) < 0.3);
  CHECK(std::abs(velocity_rms[0] / 0.02 - 1.0) < 0.3);
  CHECK(attitude_rms[1] < 0.5 * attitude_rms[0]);
  CHECK(velocity_rms[1] < 0.5 * velocity_rms[0]);
  CHECK(peak[1] < 0.8);

  // Without noise the held vehicle stays at rest and the warm-up changes no run (the estimator
  // controllers' only to rounding: their filter ran meanwhile): the whole 40 s pitch run, whose
  // ramp comes at 5-10 s (a preview time shifted by the warm-up would move it), for a raw, a
  // PILIM, an offset-free estimator and a computation-delay estimator controller, and the arm
  // scenario with its pre-roll for the BlueROV2 estimator controller.
  struct Quiet {
    std::string scenario, label, controller;
  };
  for (const Quiet& q : {Quiet{"pitch", "mpc", ""}, Quiet{"pitch", "pilim", ""}, Quiet{"pitch", "mpc", "koch2017_offset_free_estimator"},
                         Quiet{"pitch", "mpc", "koch2017_estimator_delayed"}, Quiet{"arm_bluerov2", "mpc", "bluerov2_heavy_estimator"}}) {
    RunSpec quiet = LabelSpec(LoadScenario(q.scenario), q.label, 1.0, 1000);
    if (!q.controller.empty()) quiet.controller = {q.controller, q.controller};
    const RunMetrics before = RunClosedLoop(quiet).metrics;
    quiet.scenario.estimator_warmup = 5.0;
    const RunMetrics after = RunClosedLoop(quiet).metrics;
    CAPTURE(q.scenario);
    CAPTURE(quiet.controller.name);
    CHECK(before.peak_abs_theta_deg > 1e-3);  // the run moves: a shifted ramp would show
    CHECK(after.peak_abs_theta_deg == doctest::Approx(before.peak_abs_theta_deg).epsilon(1e-6));
    CHECK(std::abs(after.peak_abs_z_m - before.peak_abs_z_m) < 1e-9);  // within a nanometre
    CHECK(after.settle_time_s == before.settle_time_s);
  }
}

TEST_CASE("estimator_warmup in a scenario and a campaign file: seconds, a whole number of 0.2 s") {
  CHECK(ParseScenarioText("name = \"w\"\nestimator_warmup = 5.0\ncontrollers = [\"pilim\"]\n", "w.toml").estimator_warmup == 5.0);
  try {
    ParseScenarioText("name = \"w\"\nestimator_warmup = 0.3\ncontrollers = [\"pilim\"]\n", "w.toml");
    FAIL("0.3 s accepted");
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    CHECK(what.find("estimator_warmup") != std::string::npos);
    CHECK(what.find("multiple of 0.2 s") != std::string::npos);
  }
  // The warm-up holds the vehicle: a start with a velocity, or a w(0) the trim thrust does not
  // balance, is refused by name.
  const auto run_error = [](const RunSpec& spec) -> std::string {
    try {
      RunClosedLoop(spec);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  Scenario moving = LoadScenario("pitch");
  moving.duration = 0.4;
  moving.estimator_warmup = 1.0;
  moving.initial_state(0) = 0.1;
  const std::string velocity = run_error(LabelSpec(moving, "mpc", 1.0));
  CHECK(velocity.find("estimator_warmup") != std::string::npos);
  CHECK(velocity.find("velocity") != std::string::npos);
  moving.initial_state(0) = 0.0;
  moving.disturbance.front().start = -1.0;  // the ramp already under way at t = 0
  moving.disturbance.front().end = 1.0;
  const std::string unbalanced = run_error(LabelSpec(moving, "mpc", 1.0));
  CHECK(unbalanced.find("w(0) is not zero") != std::string::npos);
  CHECK(unbalanced.find("initial_thrust = \"balance\"") != std::string::npos);
  moving.balance_initial_thrust = true;
  CHECK(run_error(LabelSpec(moving, "mpc", 1.0)).empty());

  // A campaign run's seed of 2^63 or more, as runs.csv prints it, in quotes.
  const Scenario s = ParseScenarioText(std::string(kBase) + "seed = \"11649611428052835349\"\nnoise_period = 0.2\n", "nav.toml");
  CHECK(s.faults.seed == 11649611428052835349ULL);
  CHECK(FaultsError("seed = \"1e5\"").find("[faults].seed") != std::string::npos);
  CHECK(FaultsError("seed = -3").find("negative") != std::string::npos);
  CHECK(FaultsError("seed = \"18446744073709551616\"").find("not a decimal integer") != std::string::npos);
}

}  // namespace holdfast::validation
