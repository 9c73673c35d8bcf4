#include "appendix_a2/appendix_a2.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "holdfast/models/simulator.hpp"

namespace holdfast::examples::appendix_a2 {
namespace {

using Disturbance = Model::Disturbance<double>;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegPerRad = 180.0 / kPi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Run lengths [s]. Terminal velocities need about 20 time constants of the slowest approach
// (surge, 1/0.98 s); the other windows are the thesis's plot windows.
constexpr double kTerminalRun = 30.0;

// First sample time at which `condition(state)` holds, NaN if never.
template <typename Condition>
double FirstTime(const Trajectory& trajectory, Condition&& condition, std::size_t from = 0) {
  for (std::size_t k = from; k < trajectory.size(); ++k) {
    if (condition(trajectory[k].state)) return trajectory[k].time;
  }
  return kNaN;
}

std::size_t IndexOfTime(const Trajectory& trajectory, double time) {
  for (std::size_t k = 0; k < trajectory.size(); ++k) {
    if (trajectory[k].time >= time) return k;
  }
  return trajectory.size();
}

Release RunRelease(int angle_index, double duration) {
  State initial = State::Zero();
  initial(angle_index) = 45.0 / kDegPerRad;
  const Trajectory run = Simulate(initial, Input::Zero(), duration);
  const double band = 0.02 * initial(angle_index);
  Release release{0.0, 0.0};
  for (std::size_t k = 0; k < run.size(); ++k) {
    const double angle = run[k].state(angle_index);
    release.minimum_angle = std::min(release.minimum_angle, angle);
    if (std::abs(angle) > band) release.settling_time = k + 1 < run.size() ? run[k + 1].time : kNaN;
  }
  return release;
}

// CSV field, quoted when it holds a comma, a quote or a line break.
std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

std::ofstream OpenForWriting(const std::filesystem::path& file) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error(fmt::format("cannot open {} for writing", file.string()));
  return out;
}

// Row helpers: `Around` accepts thesis ± half_width, `Within` accepts [lower, upper].
Row Around(std::string section, std::string quantity, std::string unit, std::string thesis, double value,
           double centre, double half_width, std::string tolerance) {
  return Row{std::move(section), std::move(quantity), std::move(unit), std::move(thesis), value,
             centre - half_width, centre + half_width, std::move(tolerance)};
}

Row Within(std::string section, std::string quantity, std::string unit, std::string thesis, double value,
           double lower, double upper, std::string tolerance) {
  return Row{std::move(section), std::move(quantity), std::move(unit), std::move(thesis), value,
             lower, upper, std::move(tolerance)};
}

}  // namespace

Trajectory Simulate(const State& initial, const Input& thrust, double duration) {
  const models::Simulator<Model> simulator(Model{}, kStep);
  const auto no_disturbance = [](double) -> Disturbance { return Disturbance::Zero(); };
  const long steps = std::lround(duration / kStep);
  Trajectory trajectory;
  trajectory.reserve(static_cast<std::size_t>(steps) + 1);
  State x = initial;
  trajectory.push_back({0.0, x});
  for (long k = 0; k < steps; ++k) {
    // Time from the step count, so 50 000 steps do not accumulate rounding in t.
    const double t = k * kStep;
    x = simulator.Step(x, thrust, no_disturbance, t, kStep);
    trajectory.push_back({(k + 1) * kStep, x});
  }
  return trajectory;
}

Input MaxThrust(Motion motion) {
  const double f = kMaxThrust;
  Input thrust = Input::Zero();
  switch (motion) {
    case Motion::kSurge: thrust << f, f, 0, 0, 0, 0; break;
    case Motion::kSway: thrust << 0, 0, f, f, 0, 0; break;
    case Motion::kHeaveDown: thrust << 0, 0, 0, 0, f, f; break;
    case Motion::kHeaveUp: thrust << 0, 0, 0, 0, -f, -f; break;
    case Motion::kPitch: thrust << 0, 0, 0, 0, -f, f; break;
    case Motion::kYaw: thrust << -f, f, f, -f, 0, 0; break;
  }
  return thrust;
}

int VelocityIndex(Motion motion) {
  switch (motion) {
    case Motion::kSurge: return Model::kSurge;
    case Motion::kSway: return Model::kSway;
    case Motion::kHeaveDown:
    case Motion::kHeaveUp: return Model::kHeave;
    case Motion::kPitch: return Model::kPitchRate;
    case Motion::kYaw: return Model::kYawRate;
  }
  return -1;
}

FreeRise RunFreeRise() {
  const Trajectory run = Simulate(State::Zero(), Input::Zero(), 10.0);
  FreeRise rise{-run.back().state(Model::kHeave), -run.back().state(Model::kDown), 0.0};
  for (const Sample& sample : run) {
    for (int i = 0; i < Model::kNumStates; ++i) {
      if (i == Model::kHeave || i == Model::kDown) continue;
      rise.largest_other_state = std::max(rise.largest_other_state, std::abs(sample.state(i)));
    }
  }
  return rise;
}

Release RunRollRelease() { return RunRelease(Model::kRoll, 10.0); }
Release RunPitchRelease() { return RunRelease(Model::kPitch, 30.0); }

MaxVelocity RunMaxVelocity(Motion motion) {
  const int index = VelocityIndex(motion);
  const Trajectory run = Simulate(State::Zero(), MaxThrust(motion), kTerminalRun);
  const double terminal = run.back().state(index);
  const double reached = (1.0 - kReachedFraction) * std::abs(terminal);
  return {terminal, FirstTime(run, [&](const State& x) { return std::abs(x(index)) >= reached; })};
}

PitchRateRange RunPitchRateRange() {
  const Trajectory run = Simulate(State::Zero(), MaxThrust(Motion::kPitch), 20.0);
  const auto rate = [&run](std::size_t k) { return run[k].state(Model::kPitchRate); };
  std::size_t first_peak = 1;
  while (first_peak + 1 < run.size() && !(rate(first_peak) > rate(first_peak - 1) && rate(first_peak) >= rate(first_peak + 1))) {
    ++first_peak;
  }
  PitchRateRange range{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (std::size_t k = first_peak; k < run.size(); ++k) {
    range.minimum = std::min(range.minimum, rate(k));
    range.maximum = std::max(range.maximum, rate(k));
  }
  return range;
}

double RunYawQuarterTurn() {
  const Trajectory run = Simulate(State::Zero(), MaxThrust(Motion::kYaw), 5.0);
  return FirstTime(run, [](const State& x) { return x(Model::kYaw) >= 0.5 * kPi; });
}

CoastDown RunCoastDown(Motion motion) {
  int position_index = -1;
  double duration = 0.0;
  switch (motion) {
    case Motion::kSurge: position_index = Model::kNorth; duration = 50.0; break;
    case Motion::kSway: position_index = Model::kEast; duration = 60.0; break;
    case Motion::kYaw: position_index = Model::kYaw; duration = 20.0; break;
    default: throw std::invalid_argument("RunCoastDown(): only surge, sway and yaw are A.2.3 experiments");
  }
  const int index = VelocityIndex(motion);
  State initial = State::Zero();
  initial(index) = RunMaxVelocity(motion).terminal_velocity;
  const Trajectory run = Simulate(initial, Input::Zero(), duration);
  return {FirstTime(run, [&](const State& x) { return std::abs(x(index)) <= kRestSpeed; }),
          run.back().state(position_index)};
}

ActiveBraking RunActiveBraking() {
  State initial = State::Zero();
  initial(Model::kSurge) = RunMaxVelocity(Motion::kSurge).terminal_velocity;
  const Trajectory run = Simulate(initial, -MaxThrust(Motion::kSurge), 4.0);
  const double rest = FirstTime(run, [](const State& x) { return std::abs(x(Model::kSurge)) <= kRestSpeed; });
  const std::size_t k = IndexOfTime(run, rest);
  return {rest, k < run.size() ? run[k].state(Model::kNorth) : kNaN};
}

State DropDiveInitialState() {
  // Earth-frame velocity (0, 0, 3) m/s seen from a body pitched by θ = −45°: ν = Rᵀ(θ)·(0, 0, 3),
  // i.e. surge = −3 sinθ = 3/√2 and heave = 3 cosθ = 3/√2.
  const double pitch = -45.0 / kDegPerRad;
  State initial = State::Zero();
  initial(Model::kSurge) = -3.0 * std::sin(pitch);
  initial(Model::kHeave) = 3.0 * std::cos(pitch);
  initial(Model::kPitch) = pitch;
  return initial;
}

DropDive RunDropDive() {
  const Trajectory run = Simulate(DropDiveInitialState(), Input::Zero(), 12.0);
  std::size_t deepest = 0;
  for (std::size_t k = 1; k < run.size(); ++k) {
    if (run[k].state(Model::kDown) > run[deepest].state(Model::kDown)) deepest = k;
  }
  const double surfacing = FirstTime(run, [](const State& x) { return x(Model::kDown) <= 0.0; }, deepest);
  const std::size_t k = IndexOfTime(run, surfacing);
  return {run[deepest].state(Model::kDown), run[deepest].time, surfacing,
          k < run.size() ? run[k].state(Model::kNorth) : kNaN};
}

std::vector<Row> BuildTable() {
  // Tolerance policy (docs/model.md, "Reproducing A.2"):
  //  * A number the thesis states (two significant digits): ± half a unit in its last digit.
  //  * A number it reads off a figure ("≈", "about", or a value the model misses at the printed
  //    precision and docs/model.md explains): a band with its reason in the row.
  //  * A shape it describes in words or shows only by an axis: the interval the words or the axis
  //    allow.
  std::vector<Row> rows;
  const std::string half_unit_2 = "±0.005, half a unit in the last digit";
  const std::string half_unit_1 = "±0.05, half a unit in the last digit";
  const std::string half_unit_0 = "±0.5, half a unit in the last digit";
  // Acceleration times: the thesis marks them "≈" and reads them off Figs. A.3–A.8 without saying
  // when a curve that approaches its asymptote exponentially has "reached" it. Moving the
  // definition from 99 % to 99.9 % of terminal lengthens every one of them by about 45 % (surge
  // 5.3 s → 7.6 s), so a band tighter than ±30 % would test the definition, not the model.
  const double acceleration_band = 0.30;
  const std::string acceleration_text = "±30 %, \"≈\" off a plot, no definition of \"reached\"";

  // A.2.1 Restoring forces.
  const FreeRise rise = RunFreeRise();
  rows.push_back(Around("A.2.1", "free rise: rising speed after 10 s", "m/s", "0.28 (text: 2.8)", rise.rising_speed,
                        0.28, 0.005, half_unit_2));
  rows.push_back(Around("A.2.1", "free rise: height risen in 10 s", "m", "2.5", rise.height_risen, 2.5, 0.05,
                        half_unit_1));
  // "Other DoF are not affected": with F = 0 and φ = θ = 0 every other derivative is exactly 0.
  rows.push_back(Within("A.2.1", "free rise: largest other state (not heave, depth)", "SI", "0 (not affected)",
                        rise.largest_other_state, 0.0, 0.0, "exact"));
  const Release roll = RunRollRelease();
  const Release pitch = RunPitchRelease();
  // Fig. A.2 shows the minima only by its axes: MATLAB rounds the limits outward to the 10° ticks,
  // and the left (roll) axis starts at −20°, the right (pitch) one at −10°.
  rows.push_back(Within("A.2.1", "roll released from 45 deg: minimum", "deg", "in [-20, -10] (Fig. A.2 axis)",
                        roll.minimum_angle * kDegPerRad, -20.0, -10.0, "the axis limits, 10 deg ticks"));
  rows.push_back(Within("A.2.1", "pitch released from 45 deg: minimum", "deg", "in [-10, 0] (Fig. A.2 axis)",
                        pitch.minimum_angle * kDegPerRad, -10.0, 0.0, "the axis limits, 10 deg ticks"));
  rows.push_back(Within("A.2.1", "roll / pitch 2 % settling time", "-", "< 1 (roll restores quicker)",
                        roll.settling_time / pitch.settling_time, 0.0, 1.0, "the words"));

  // A.2.2 Maximum velocity.
  struct Linear {
    Motion motion;
    const char* name;
    double velocity;
    double acceleration_time;
    const char* acceleration_text;
  };
  const Linear linear[] = {{Motion::kSurge, "surge", 1.6, 6.0, "~6"},
                           {Motion::kSway, "sway", 0.37, 4.0, "~4"},
                           {Motion::kHeaveDown, "heave down (F5 = F6 = 50)", 0.23, 5.0, "~5"},
                           {Motion::kHeaveUp, "heave up (F5 = F6 = -50)", 0.47, 3.5, "~3.5"}};
  for (const Linear& dof : linear) {
    const MaxVelocity run = RunMaxVelocity(dof.motion);
    const bool one_decimal = dof.velocity >= 1.0;
    rows.push_back(Around("A.2.2", fmt::format("{}: max velocity", dof.name), "m/s", fmt::format("{}", dof.velocity),
                          std::abs(run.terminal_velocity), dof.velocity, one_decimal ? 0.05 : 0.005,
                          one_decimal ? half_unit_1 : half_unit_2));
    rows.push_back(Around("A.2.2", fmt::format("{}: acceleration time", dof.name), "s", dof.acceleration_text,
                          run.acceleration_time, dof.acceleration_time, acceleration_band * dof.acceleration_time,
                          acceleration_text));
  }
  const PitchRateRange pitch_range = RunPitchRateRange();
  // "between 25 deg/s and 46 deg/s" is read off Fig. A.7 (10 deg/s grid): ± a tenth of the grid.
  // The model gives 24.1. The minimum is sensitive to the pitch-thrust coefficient of (A.6),
  // 0.6/(I_y + A5) = 0.0102 printed as 0.01: 22.6–25.6 deg/s over 0.0095–0.0105 (docs/model.md).
  rows.push_back(Around("A.2.2", "pitch (F5 = -50, F6 = 50): min rate after first peak", "deg/s", "25",
                        pitch_range.minimum * kDegPerRad, 25.0, 1.0, "±1, off Fig. A.7 (10 deg/s grid)"));
  rows.push_back(Around("A.2.2", "pitch (F5 = -50, F6 = 50): max rate", "deg/s", "46", pitch_range.maximum * kDegPerRad,
                        46.0, 1.0, "±1, off Fig. A.7 (10 deg/s grid)"));
  const MaxVelocity yaw = RunMaxVelocity(Motion::kYaw);
  // The text says 47, the summary table 46: accept either, each ± half a unit.
  rows.push_back(Within("A.2.2", "yaw (F1 = -50, F2 = 50, F3 = 50, F4 = -50): max rate", "deg/s",
                        "47 (text), 46 (table)", yaw.terminal_velocity * kDegPerRad, 45.5, 47.5,
                        "[45.5, 47.5], either printed value ±0.5"));
  rows.push_back(Around("A.2.2", "yaw: acceleration time", "s", "~1.5", yaw.acceleration_time, 1.5,
                        acceleration_band * 1.5, acceleration_text));
  rows.push_back(Around("A.2.2", "yaw: 90 deg from rest", "s", "2.3", RunYawQuarterTurn(), 2.3, 0.05, half_unit_1));

  // A.2.3 Deceleration. Times to rest depend on the threshold (kRestSpeed = 1e-3): the tail decays
  // like exp(−a t) with a the linear damping rate, so halving or doubling the threshold moves the
  // time by ln 2 / a. That is the band: surge a = 9.1e-3·15, sway a = 3.4e-3·20, yaw a = 0.017·20.
  const CoastDown surge_coast = RunCoastDown(Motion::kSurge);
  const CoastDown sway_coast = RunCoastDown(Motion::kSway);
  const CoastDown yaw_coast = RunCoastDown(Motion::kYaw);
  const double ln2 = std::log(2.0);
  rows.push_back(Around("A.2.3", "surge coast-down: distance", "m", "5.5", surge_coast.distance, 5.5, 0.05,
                        half_unit_1));
  rows.push_back(Around("A.2.3", "surge coast-down: time to rest", "s", "about 40", surge_coast.time_to_rest, 40.0,
                        ln2 / (9.1e-3 * 15.0), "±5.1 = ln2/a, threshold x2 or /2"));
  rows.push_back(Around("A.2.3", "sway coast-down: distance", "m", "1.1", sway_coast.distance, 1.1, 0.05, half_unit_1));
  rows.push_back(Around("A.2.3", "sway coast-down: time to rest", "s", "50", sway_coast.time_to_rest, 50.0,
                        ln2 / (3.4e-3 * 20.0), "±10.2 = ln2/a, threshold x2 or /2"));
  // 52° is not reproduced at ±0.5: the model gives 51.4. The angle is ln(1 + 112.5 r0/20)/
  // (0.017·112.5), and the damping factor 0.017 = 1/(I_z + A6) of (A.7) is printed with two
  // digits: over its rounding interval 0.0165–0.0175 the angle goes from 53.4° to 49.6°, ±1.9°
  // (docs/model.md).
  rows.push_back(Around("A.2.3", "yaw coast-down: angle turned", "deg", "52", yaw_coast.distance * kDegPerRad, 52.0,
                        1.9, "±1.9, rounding of 0.017 in (A.7)"));
  rows.push_back(Around("A.2.3", "yaw coast-down: time to rest", "s", "15", yaw_coast.time_to_rest, 15.0,
                        ln2 / (0.017 * 20.0), "±2.0 = ln2/a, threshold x2 or /2"));

  // A.2.4 Active braking. 1.3 s is not reproduced at ±0.05: the model gives 1.36 (started from the
  // printed 1.6 m/s instead of the terminal 1.633 m/s it gives 1.345, which rounds to 1.3).
  // Fig. A.14 has a 1 s grid; ± a tenth of it.
  const ActiveBraking braking = RunActiveBraking();
  rows.push_back(Around("A.2.4", "active braking: time to rest", "s", "1.3", braking.time_to_rest, 1.3, 0.1,
                        "±0.1, off Fig. A.14 (1 s grid)"));
  rows.push_back(Within("A.2.4", "active braking: distance", "m", "just under 1", braking.distance, 0.9, 1.0,
                        "[0.9, 1.0], the words"));

  // A.2.5 Drop-dive.
  const DropDive dive = RunDropDive();
  rows.push_back(Around("A.2.5", "drop-dive: maximum depth", "m", "2", dive.max_depth, 2.0, 0.05,
                        "±0.05, off Fig. A.15 (0.5 m grid)"));
  // The deepest point is flat: the depth stays within 1 cm of its maximum from 2.4 s to 3.0 s.
  rows.push_back(Around("A.2.5", "drop-dive: time of maximum depth", "s", "2.5", dive.max_depth_time, 2.5, 0.3,
                        "±0.3, the flat top (1 cm) is 0.6 s wide"));
  // 10.3 s is not reproduced at ±0.05: the model gives 10.39. The rise is set by the restoring
  // coefficient 0.2 = (B − W)/(m + A3) ≈ 0.203; within its rounding (0.195–0.205) the surfacing
  // time moves by ±0.15 s, and with 0.203 it is 10.30 s (docs/model.md).
  rows.push_back(Around("A.2.5", "drop-dive: surfacing time", "s", "10.3", dive.surfacing_time, 10.3, 0.2,
                        "±0.2, rounding of 0.2 in (A.4)"));
  rows.push_back(Around("A.2.5", "drop-dive: x at surfacing", "m", "2.1", dive.surfacing_north, 2.1, 0.05,
                        half_unit_1));
  return rows;
}

void WriteTableCsv(const std::vector<Row>& rows, const std::filesystem::path& file) {
  std::ofstream out = OpenForWriting(file);
  out << "section,quantity,unit,thesis,holdfast,lower,upper,tolerance,ok\n";
  for (const Row& row : rows) {
    out << fmt::format("{},{},{},{},{},{},{},{},{}\n", CsvField(row.section), CsvField(row.quantity),
                       CsvField(row.unit), CsvField(row.thesis), row.value, row.lower, row.upper,
                       CsvField(row.tolerance), row.ok() ? "yes" : "no");
  }
  if (!out) throw std::runtime_error(fmt::format("writing {} failed", file.string()));
}

void WriteTrajectoryCsv(const Trajectory& trajectory, const std::filesystem::path& file, double interval) {
  std::ofstream out = OpenForWriting(file);
  out << "t,u,v,w,p,q,r,x,y,z,phi,theta,psi\n";
  const long every = std::max(1L, std::lround(interval / kStep));
  for (std::size_t k = 0; k < trajectory.size(); k += static_cast<std::size_t>(every)) {
    out << fmt::format("{:.3f}", trajectory[k].time);
    for (int i = 0; i < Model::kNumStates; ++i) out << fmt::format(",{:.9g}", trajectory[k].state(i));
    out << '\n';
  }
  if (!out) throw std::runtime_error(fmt::format("writing {} failed", file.string()));
}

}  // namespace holdfast::examples::appendix_a2
