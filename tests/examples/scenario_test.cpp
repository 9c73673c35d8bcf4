// Scenario files (docs/scenarios.md): the wrench pieces evaluate as documented, every error names
// the file, the field and the fix, and the initial state, the plant's scaling and the faults of a
// file reach the simulation.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <unistd.h>

#include "closed_loop.hpp"
#include "scenario_runs.hpp"

namespace holdfast::validation {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// A scratch folder with a two-channel CSV series (w1, w5) for the pieces below, removed with it.
struct ScratchWithSeries {
  std::filesystem::path dir = std::filesystem::temp_directory_path() / ("holdfast_scenario_test_" + std::to_string(::getpid()));
  ScratchWithSeries() {
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "w.csv") << "time,w5,w1\n0.0,0.0,1.0\n2.0,4.0,3.0\n4.0,-2.0,3.0\n";
  }
  ~ScratchWithSeries() {
    std::error_code ignored;
    std::filesystem::remove_all(dir, ignored);
  }
  ScratchWithSeries(const ScratchWithSeries&) = delete;
  ScratchWithSeries& operator=(const ScratchWithSeries&) = delete;
};

const char* kPieces = R"(
name = "pieces"
controllers = ["koch2017"]
[[disturbance]]
type = "constant"
channels = ["w2"]
value = 1.5
[[disturbance]]
type = "step"
channels = ["w3", "w4"]
value = -2.0
time = 1.0
[[disturbance]]
type = "ramp"
channels = ["w6"]
value = 10.0
start = 1.0
end = 3.0
[[disturbance]]
type = "sine"
channels = ["w2"]
amplitude = 2.0
period = 4.0
phase_deg = 90.0
start = 0.5
[[disturbance]]
type = "csv"
file = "w.csv"
)";

std::string ParseError(const std::string& text, const std::filesystem::path& dir) {
  try {
    ParseScenarioText(text, (dir / "bad.toml").string());
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  REQUIRE_MESSAGE(at != std::string::npos, from);
  return text.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("Scenario: the wrench is the sum of its pieces, each as documented") {
  const ScratchWithSeries scratch;
  const std::filesystem::path& dir = scratch.dir;
  const Scenario s = ParseScenarioText(kPieces, (dir / "pieces.toml").string());
  REQUIRE(s.disturbance.size() == 5);
  // t = 0.25: constant 1.5 on w2, the sine not started, the step and ramp off, the CSV between
  // its first two rows (w1 1 → 3, w5 0 → 4 over 2 s).
  Vector6 w = s.Disturbance(0.25);
  CHECK(w(0) == doctest::Approx(1.25));
  CHECK(w(1) == doctest::Approx(1.5));
  CHECK(w(2) == 0.0);
  CHECK(w(4) == doctest::Approx(0.5));
  CHECK(w(5) == 0.0);
  // t = 2.5: the step on w3 and w4, the ramp at 3/4 of 10, the sine at 2 sin(2π·2/4 + π/2) = −2,
  // the CSV between rows 2 and 3 (w5 4 → −2: 2.5; w1 held at 3).
  w = s.Disturbance(2.5);
  CHECK(w(0) == doctest::Approx(3.0));
  CHECK(w(1) == doctest::Approx(1.5 + 2.0 * std::sin(2.0 * kPi * 2.0 / 4.0 + kPi / 2.0)));
  CHECK(w(2) == -2.0);
  CHECK(w(3) == -2.0);
  CHECK(w(4) == doctest::Approx(2.5));
  CHECK(w(5) == doctest::Approx(7.5));
  // After the series' last row it is held; the ramp stays at its level.
  w = s.Disturbance(100.0);
  CHECK(w(0) == 3.0);
  CHECK(w(4) == -2.0);
  CHECK(w(5) == 10.0);
}

TEST_CASE("Scenario file: errors name the file, the field, the value and the fix") {
  const ScratchWithSeries scratch;
  const std::filesystem::path& dir = scratch.dir;
  CHECK(ParseError(kPieces, dir).empty());
  CHECK(ParseError(Replace(kPieces, "name = \"pieces\"", "name = \"pieces\"\nduraton = 3.0"), dir).find("bad.toml: duraton: unknown key (line 3)") != std::string::npos);
  CHECK(ParseError(Replace(kPieces, "[\"w2\"]", "[\"w7\"]"), dir)
            .find("[[disturbance]] #1.channels: unknown disturbance channel \"w7\". Fix: use w1 … w6") != std::string::npos);
  CHECK(ParseError(Replace(kPieces, "end = 3.0", "end = 0.5"), dir).find("[[disturbance]] #3.end: 0.5 is not after start = 1") != std::string::npos);
  CHECK(ParseError(Replace(kPieces, "type = \"sine\"", "type = \"sinus\""), dir).find("[[disturbance]] #4.type: unknown piece type \"sinus\"") != std::string::npos);
  CHECK(ParseError(Replace(kPieces, "\"w.csv\"", "\"missing.csv\""), dir).find("cannot read disturbance series") != std::string::npos);
  std::ofstream(dir / "unsorted.csv") << "time,w1\n0.0,1.0\n0.0,2.0\n";
  CHECK(ParseError(Replace(kPieces, "\"w.csv\"", "\"unsorted.csv\""), dir).find("unsorted.csv line 3: time 0 does not increase") != std::string::npos);
  CHECK(ParseError(std::string(kPieces) + "[initial]\nthetaa = 0.1\n", dir).find("[initial].thetaa: unknown key") != std::string::npos);
  CHECK(ParseError(Replace(kPieces, "name = \"pieces\"", "name = \"pieces\"\nlabels = { pilim = \"p\" }"), dir).find("labels.pilim: not in controllers") != std::string::npos);
  CHECK(ParseError(Replace(kPieces, "name = \"pieces\"", "name = \"pieces\"\nduration = 0.0105"), dir)
            .find("duration: 0.0105 s is not a whole number of plant steps") != std::string::npos);
  CHECK(ParseError(std::string(kPieces) + "[pilim]\npose_p = [1, 1, 1, 1, 1, 1]\n", dir).find("[pilim]: some gains given, not all") != std::string::npos);
  CHECK_THROWS_WITH_AS(ParseScenarioFile("/nonexistent/s.toml"), doctest::Contains("cannot read scenario file \"/nonexistent/s.toml\""),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(ScenarioRuns(ParseScenarioText(kPieces, (dir / "p.toml").string()), {"no_such_controller"}, 10),
                       doctest::Contains("no generated controller \"no_such_controller\" in this tool. Fix: use one of"),
                       std::invalid_argument);
}

TEST_CASE("Scenario: the initial state, the plant's scaling and the faults reach the simulation") {
  const std::string base = "name = \"offset\"\nduration = 6.0\ncontrollers = [\"koch2017\"]\ncertainty = 0.0\n";
  // The vehicle starts 20 cm north and 3° nose up, and the MPC brings it back.
  const Scenario offset = ParseScenarioText(base + "[initial]\nx = 0.2\ntheta = 0.0523598776\n[settle]\nposition_m = 0.01\nangle_deg = 0.5\n", "o.toml");
  const RunResult run = RunLabel(offset, "koch2017", 0.0);
  CHECK(run.rows.front().state(6) == 0.2);
  CHECK(run.metrics.peak_abs_x_m == doctest::Approx(0.2));
  CHECK(run.metrics.peak_abs_theta_deg == doctest::Approx(3.0).epsilon(1e-6));
  CHECK(run.metrics.settle_time_s > 0.1);
  CHECK(run.metrics.settle_time_s < 6.0);  // settled in the band before the end
  CHECK(run.metrics.final_pose_error < 0.01);
  // The same with a 50 % heavier plant: the controller does not know, the trajectory differs.
  const RunResult heavy = RunLabel(ParseScenarioText(base + "[initial]\nx = 0.2\n[plant]\nscale = { mass = 1.5 }\n", "h.toml"), "koch2017", 0.0);
  const RunResult nominal = RunLabel(ParseScenarioText(base + "[initial]\nx = 0.2\n", "n.toml"), "koch2017", 0.0);
  CHECK(heavy.metrics.settle_time_s != nominal.metrics.settle_time_s);
  // A named failed thruster in [faults]: without F6 the vehicle cannot hold its net buoyancy.
  const RunResult failed = RunLabel(ParseScenarioText(base + "[faults]\nfailed_thruster = \"F6\"\n", "f.toml"), "koch2017", 0.0);
  CHECK(failed.metrics.peak_abs_z_m > 0.05);
  CHECK(nominal.metrics.peak_abs_z_m < 1e-3);
  CHECK_THROWS_WITH_AS(ScenarioRuns(ParseScenarioText(base + "[faults]\nfailed_thruster = \"T9\"\n", "t.toml"), {}, 10),
                       doctest::Contains("the vehicle has no thruster \"T9\""), std::invalid_argument);
}

}  // namespace holdfast::validation
