// The robustness campaign: its file's errors, the run numbering and seeds, the faults acting on
// the loop, shards that merge into the unsharded campaign, and the merge's checks.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unistd.h>
#include <vector>

#include "campaign.hpp"
#include "scenario_runs.hpp"

namespace holdfast::validation {
namespace {

const std::string kScenarios = HOLDFAST_SOURCE_DIR "/scenarios";

const char* kSmall = R"(
[campaign]
name = "small"
seed = 7
runs = 2
duration = 12.0
scenarios = ["pitch"]
controllers = ["mpc", "pilim"]
[[case]]
name = "nominal"
[[case]]
name = "mixed"
parameter_spread = 0.2
failed_thruster = "F3"
measurement_delay = 0.2
)";

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  REQUIRE_MESSAGE(at != std::string::npos, from);
  return text.replace(at, from.size(), to);
}

std::string ParseError(const std::string& text) {
  try {
    ParseCampaignText(text, "bad.toml", kScenarios);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST_CASE("Campaign file: errors name the file, the field, the value and the fix") {
  CHECK(ParseError(kSmall).empty());
  CHECK(ParseError(Replace(kSmall, "runs = 2", "runs = 2\nrun = 3")).find("bad.toml: [campaign].run: unknown key") == 0);
  CHECK(ParseError(Replace(kSmall, "parameter_spread = 0.2", "parameter_spread = 1.5"))
            .find("[[case]] #2.parameter_spread: 1.5 is outside [0, 0.9]. Fix: give the relative spread") != std::string::npos);
  // Thruster names belong to the vehicle: checked when the run knows it.
  CHECK_THROWS_WITH_AS(MakeCampaignRun(ParseCampaignText(Replace(kSmall, "\"F3\"", "\"F9\""), "bad.toml", kScenarios), 4),
                       doctest::Contains("failed_thruster: the vehicle has no thruster \"F9\". Fix: use \"random\" or one of F1, F2"),
                       std::invalid_argument);
  CHECK(ParseError(Replace(kSmall, "\"pilim\"", "\"lqr\"")).find("[campaign].controllers: scenario \"pitch\" has no controller \"lqr\"") != std::string::npos);
  CHECK(ParseError(Replace(kSmall, "[\"pitch\"]", "[\"pitchh\"]")).find("[campaign].scenarios: scenario \"pitchh\": ") != std::string::npos);
  CHECK(ParseError(Replace(kSmall, "name = \"mixed\"", "name = \"nominal\"")).find("\"nominal\" names two cases") != std::string::npos);
  CHECK(ParseError(Replace(kSmall, "measurement_delay = 0.2", "measurement_delay = 0.0005"))
            .find("0.0005 s is not a multiple of the 1 ms plant step") != std::string::npos);
  CHECK(ParseError(Replace(kSmall, "[campaign]", "[campaing]")).find("[campaing]: unknown table") != std::string::npos);
  CHECK(ParseError(Replace(kSmall, "measurement_delay = 0.2", "noise = { position = 0.1 }"))
            .find("[[case]] #2.noise.position: unknown key") != std::string::npos);
  CHECK_THROWS_WITH_AS(ParseCampaignFile("/nonexistent/c.toml", kScenarios), doctest::Contains("cannot read campaign file \"/nonexistent/c.toml\""),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(ParseShard("3/3"), doctest::Contains("is not i/n with 0 <= i < n"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(ParseShard("1-3"), doctest::Contains("is not i/n"), std::invalid_argument);
  CHECK(ParseShard("2/5").index == 2);
  CHECK(ParseShard("2/5").count == 5);
}

TEST_CASE("Campaign runs: numbered case, scenario, controller, seed, and the controllers share each seed's draws") {
  const Campaign c = ParseCampaignText(kSmall, "small.toml", kScenarios);
  REQUIRE(c.TotalRuns() == 2 * 1 * 2 * 2);
  const CampaignRun mpc = MakeCampaignRun(c, 4 + 1), pilim = MakeCampaignRun(c, 4 + 2 + 1);  // case "mixed", seed index 1
  CHECK(mpc.case_index == 1);
  CHECK(mpc.controller_index == 0);
  CHECK(pilim.controller_index == 1);
  CHECK(mpc.seed_index == 1);
  CHECK(mpc.seed == pilim.seed);
  CHECK(mpc.spec.faults.perturbed);
  CHECK(mpc.spec.faults.mass == pilim.spec.faults.mass);
  CHECK(mpc.spec.faults.added_mass == pilim.spec.faults.added_mass);
  CHECK(mpc.spec.faults.failed_thruster == 2);
  CHECK(mpc.spec.faults.measurement_delay == 0.2);
  CHECK(mpc.seed != MakeCampaignRun(c, 4).seed);
  for (double k : mpc.spec.faults.damping) CHECK(std::abs(k - 1.0) <= 0.2);
  CHECK(mpc.spec.faults.damping != std::array<double, 6>{1, 1, 1, 1, 1, 1});
  // Common random numbers: seed index 1 of the nominal case has the same seed, so a case with a
  // spread would draw the same vehicle; and the draws do not depend on the cases' order.
  CHECK(MakeCampaignRun(c, 1).seed == mpc.seed);
  // The same cases in the other order: case "mixed" first (runs 0-3), "nominal" second.
  const std::string nominal_block = "[[case]]\nname = \"nominal\"\n";
  const std::string reordered = Replace(kSmall, nominal_block, "") + nominal_block;
  const Campaign swapped = ParseCampaignText(reordered, "swapped.toml", kScenarios);
  const CampaignRun moved = MakeCampaignRun(swapped, 1);  // case "mixed", mpc, seed index 1
  REQUIRE(swapped.cases[0].name == "mixed");
  CHECK(moved.seed == mpc.seed);
  CHECK(moved.spec.faults.mass == mpc.spec.faults.mass);
  CHECK(moved.spec.faults.damping == mpc.spec.faults.damping);
  CHECK(moved.spec.faults.noise_seed == mpc.spec.faults.noise_seed);
  // Each scenario its own streams, whatever the scenarios' order.
  const Campaign two = ParseCampaignText(Replace(kSmall, "[\"pitch\"]", "[\"surge\", \"pitch\"]"), "two.toml", kScenarios);
  const CampaignRun pitch_run = MakeCampaignRun(two, 4 * 2 + 4 + 1), surge_run = MakeCampaignRun(two, 4 * 2 + 1);
  REQUIRE(two.scenarios[static_cast<size_t>(pitch_run.scenario_index)] == "pitch");
  CHECK(pitch_run.seed == mpc.seed);
  CHECK(surge_run.seed != mpc.seed);
  // The nominal case is the appendix exactly, and its draws do not depend on the other cases.
  CHECK(!MakeCampaignRun(c, 0).spec.faults.perturbed);
  CHECK(MakeCampaignRun(c, 0).spec.faults.added_mass == std::array<double, 6>{1, 1, 1, 1, 1, 1});
  CHECK(MakeCampaignRun(c, 0).spec.faults.failed_thruster == -1);
}

TEST_CASE("Campaign faults: a one-sample delay and a failed heave thruster degrade the loop, zero noise changes nothing") {
  RunSpec nominal = LabelSpec(LoadScenario("pitch"), "mpc", 1.0, 1000);
  nominal.scenario.duration = 12.0;
  const RunMetrics base = RunClosedLoop(nominal).metrics;
  RunSpec zero_noise = nominal;
  zero_noise.faults.noise_seed = 99;
  CHECK(RunClosedLoop(zero_noise).metrics.peak_abs_theta_deg == base.peak_abs_theta_deg);

  RunSpec delayed = nominal;
  delayed.faults.measurement_delay = 0.2;
  CHECK(RunClosedLoop(delayed).metrics.peak_abs_theta_deg > 10.0 * base.peak_abs_theta_deg);

  // Without F6 the bow heave thruster alone cannot hold the 58.8 N of net buoyancy (50 N limit):
  // the vehicle rises and pitches.
  RunSpec failed = nominal;
  failed.faults.failed_thruster = 5;
  const RunMetrics m = RunClosedLoop(failed).metrics;
  CHECK(m.peak_abs_z_m > 0.1);
  CHECK(m.invalid_samples == 0);

  RunSpec noisy = nominal;
  noisy.faults.noise_sigma(10) = 0.5 * 3.14159265358979323846 / 180.0;
  noisy.faults.noise_seed = 1;
  const double a = RunClosedLoop(noisy).metrics.peak_abs_theta_deg;
  CHECK(RunClosedLoop(noisy).metrics.peak_abs_theta_deg == a);  // seeded: reproducible
  noisy.faults.noise_seed = 2;
  CHECK(RunClosedLoop(noisy).metrics.peak_abs_theta_deg != a);
  CHECK(a > base.peak_abs_theta_deg);
}

// kSmall plus a case with every random draw: parameter spread, sensor noise, a thruster drawn per
// run and the delay.
const std::string kDrawn = std::string(kSmall) + R"(
[[case]]
name = "drawn"
parameter_spread = 0.2
noise = { position_m = 0.02, depth_m = 0.02, angle_deg = 0.5, velocity_mps = 0.02, rate_radps = 0.002 }
failed_thruster = "random"
measurement_delay = 0.2
)";

// The lines of a campaign CSV, split into fields.
std::vector<std::vector<std::string>> CsvFields(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> lines;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> fields;
    std::stringstream text(line);
    for (std::string field; std::getline(text, field, ',');) fields.push_back(field);
    lines.push_back(fields);
  }
  return lines;
}

TEST_CASE("Campaign shards: three shards on one or two threads merge into the unsharded campaign, every field equal but CPU time") {
  const Campaign c = ParseCampaignText(kDrawn, "drawn.toml", kScenarios);
  REQUIRE(c.TotalRuns() == 3 * 1 * 2 * 2);
  const auto all = RunCampaign(c, Shard{0, 1}, 2, nullptr);
  std::vector<std::vector<CampaignRow>> shards;
  for (long i = 0; i < 3; ++i) shards.push_back(RunCampaign(c, Shard{i, 3}, i == 1 ? 2 : 1, nullptr));
  for (const auto& shard : shards) CHECK(shard.size() == 4);
  const auto dir = std::filesystem::temp_directory_path() / ("holdfast_campaign_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::vector<CampaignRow> rows;
  for (size_t i = 0; i < shards.size(); ++i) {
    const std::string path = (dir / ("runs-" + std::to_string(i) + "-of-3.csv")).string();
    WriteCampaignCsv(path, shards[i]);
    const auto read = ReadCampaignCsv(path);
    rows.insert(rows.end(), read.begin(), read.end());
  }
  const auto merged = MergeCampaignRows(rows);
  REQUIRE(merged.size() == all.size());
  // Every column of runs.csv, as the CSV carries it (shortest round-trip numbers: exact), through
  // the shards' write, read and merge against the unsharded rows written directly.
  WriteCampaignCsv((dir / "merged.csv").string(), merged);
  WriteCampaignCsv((dir / "all.csv").string(), all);
  const auto merged_csv = CsvFields(dir / "merged.csv"), all_csv = CsvFields(dir / "all.csv");
  REQUIRE(all_csv.size() == all.size() + 1);
  REQUIRE(merged_csv.size() == all_csv.size());
  const std::vector<std::string>& header = all_csv.front();
  REQUIRE(header.size() == 43);
  size_t compared = 0;
  for (size_t line = 1; line < all_csv.size(); ++line) {
    REQUIRE(all_csv[line].size() == header.size());
    REQUIRE(merged_csv[line].size() == header.size());
    for (size_t column = 0; column < header.size(); ++column) {
      if (header[column] == "step_cpu_us_max") continue;  // thread CPU time: not deterministic
      CAPTURE(line);
      CAPTURE(header[column]);
      CHECK(merged_csv[line][column] == all_csv[line][column]);
      ++compared;
    }
  }
  CHECK(compared == all.size() * (header.size() - 1));
  // The drawn case has noise, a drawn thruster and drawn parameters, and its draws differ between
  // the seed indices (runs 8, 9: mpc, seeds 0 and 1), so the comparison above covers the streams.
  CHECK(all[8].noise);
  CHECK(all[8].failed_thruster >= 0);
  CHECK(all[8].seed != all[9].seed);
  CHECK(all[8].damping != all[9].damping);
  CHECK(all[8].peak_angle_deg != all[9].peak_angle_deg);
  // The nominal case holds station within the default bounds; the mixed case has drawn faults.
  CHECK(all[0].success);
  CHECK(all[4].failed_thruster == 2);

  // A missing shard and a repeated one are errors that say which runs.
  auto a = shards[0];
  CHECK_THROWS_WITH_AS(MergeCampaignRows(a), doctest::Contains("8 of 12 runs are missing (runs 1, 2, 4, 5, 7, 8, 10, 11)"),
                       std::invalid_argument);
  a.push_back(a.front());
  a.insert(a.end(), shards[1].begin(), shards[1].end());
  a.insert(a.end(), shards[2].begin(), shards[2].end());
  CHECK_THROWS_WITH_AS(MergeCampaignRows(a), doctest::Contains("1 run(s) appear twice (runs 0)"), std::invalid_argument);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace holdfast::validation
