// The robustness campaign: its file's errors, the run numbering and seeds, the faults acting on
// the loop, shards that merge into the unsharded campaign, and the merge's checks.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <unistd.h>

#include "campaign.hpp"

namespace holdfast::validation {
namespace {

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
    ParseCampaignText(text, "bad.toml");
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
  CHECK(ParseError(Replace(kSmall, "\"F3\"", "\"F9\"")).find("[[case]] #2.failed_thruster: unknown thruster \"F9\"") != std::string::npos);
  CHECK(ParseError(Replace(kSmall, "\"pilim\"", "\"lqr\"")).find("[campaign].controllers: unknown name \"lqr\"") != std::string::npos);
  CHECK(ParseError(Replace(kSmall, "name = \"mixed\"", "name = \"nominal\"")).find("\"nominal\" names two cases") != std::string::npos);
  CHECK(ParseError(Replace(kSmall, "measurement_delay = 0.2", "measurement_delay = 0.0005"))
            .find("0.0005 s is not a multiple of the 1 ms plant step") != std::string::npos);
  CHECK(ParseError(Replace(kSmall, "[campaign]", "[campaing]")).find("[campaing]: unknown table") != std::string::npos);
  CHECK(ParseError(Replace(kSmall, "measurement_delay = 0.2", "noise = { position = 0.1 }"))
            .find("[[case]] #2.noise.position: unknown key") != std::string::npos);
  CHECK_THROWS_WITH_AS(ParseCampaignFile("/nonexistent/c.toml"), doctest::Contains("cannot read campaign file \"/nonexistent/c.toml\""),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(ParseShard("3/3"), doctest::Contains("is not i/n with 0 <= i < n"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(ParseShard("1-3"), doctest::Contains("is not i/n"), std::invalid_argument);
  CHECK(ParseShard("2/5").index == 2);
  CHECK(ParseShard("2/5").count == 5);
}

TEST_CASE("Campaign runs: numbered case, scenario, controller, seed; the controllers share each seed's draws") {
  const Campaign c = ParseCampaignText(kSmall, "small.toml");
  REQUIRE(c.TotalRuns() == 2 * 1 * 2 * 2);
  const CampaignRun mpc = MakeCampaignRun(c, 4 + 1), pilim = MakeCampaignRun(c, 4 + 2 + 1);  // case "mixed", seed index 1
  CHECK(mpc.case_index == 1);
  CHECK(mpc.controller_index == 0);
  CHECK(pilim.controller_index == 1);
  CHECK(mpc.seed_index == 1);
  CHECK(mpc.seed == pilim.seed);
  CHECK(mpc.spec.faults.plant.inertia == pilim.spec.faults.plant.inertia);
  CHECK(mpc.spec.faults.failed_thruster == 2);
  CHECK(mpc.spec.faults.measurement_delay == 0.2);
  CHECK(mpc.seed != MakeCampaignRun(c, 4).seed);
  for (double k : mpc.spec.faults.plant.damping) CHECK(std::abs(k - 1.0) <= 0.2);
  CHECK(mpc.spec.faults.plant.damping != std::array<double, 6>{1, 1, 1, 1, 1, 1});
  // The nominal case is the appendix exactly, and its draws do not depend on the other cases.
  CHECK(MakeCampaignRun(c, 0).spec.faults.plant.inertia == std::array<double, 6>{1, 1, 1, 1, 1, 1});
  CHECK(MakeCampaignRun(c, 0).spec.faults.failed_thruster == -1);
}

TEST_CASE("Campaign faults: a one-sample delay and a failed heave thruster degrade the loop; zero noise changes nothing") {
  RunSpec nominal{PitchScenario(), ControllerKind::kMpc, 1.0, 1000};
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
  noisy.faults.noise_sigma(Model::kPitch) = 0.5 * 3.14159265358979323846 / 180.0;
  noisy.faults.noise_seed = 1;
  const double a = RunClosedLoop(noisy).metrics.peak_abs_theta_deg;
  CHECK(RunClosedLoop(noisy).metrics.peak_abs_theta_deg == a);  // seeded: reproducible
  noisy.faults.noise_seed = 2;
  CHECK(RunClosedLoop(noisy).metrics.peak_abs_theta_deg != a);
  CHECK(a > base.peak_abs_theta_deg);
}

TEST_CASE("Campaign shards: two shards on one thread each merge into the unsharded two-thread campaign") {
  const Campaign c = ParseCampaignText(kSmall, "small.toml");
  const auto all = RunCampaign(c, Shard{0, 1}, 2, nullptr);
  auto a = RunCampaign(c, Shard{0, 2}, 1, nullptr);
  const auto b = RunCampaign(c, Shard{1, 2}, 1, nullptr);
  CHECK(a.size() == 4);
  CHECK(b.size() == 4);
  const auto dir = std::filesystem::temp_directory_path() / ("holdfast_campaign_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  WriteCampaignCsv((dir / "runs-0-of-2.csv").string(), a);
  WriteCampaignCsv((dir / "runs-1-of-2.csv").string(), b);
  auto rows = ReadCampaignCsv((dir / "runs-0-of-2.csv").string());
  const auto second = ReadCampaignCsv((dir / "runs-1-of-2.csv").string());
  rows.insert(rows.end(), second.begin(), second.end());
  const auto merged = MergeCampaignRows(rows);
  REQUIRE(merged.size() == all.size());
  for (size_t i = 0; i < all.size(); ++i) {
    CAPTURE(i);
    CHECK(merged[i].run_index == all[i].run_index);
    CHECK(merged[i].seed == all[i].seed);
    CHECK(merged[i].success == all[i].success);
    CHECK(merged[i].peak_angle_deg == all[i].peak_angle_deg);  // shortest round-trip text: exact
    CHECK(merged[i].peak_position_m == all[i].peak_position_m);
    CHECK(merged[i].damping == all[i].damping);
  }
  // The nominal case holds station within the default bounds; the mixed case has drawn faults.
  CHECK(all[0].success);
  CHECK(all[4].failed_thruster == 2);

  // A missing shard and a repeated one are errors that say which runs.
  CHECK_THROWS_WITH_AS(MergeCampaignRows(a), doctest::Contains("4 of 8 runs are missing (runs 1, 3, 5, 7)"), std::invalid_argument);
  a.push_back(a.front());
  a.insert(a.end(), b.begin(), b.end());
  CHECK_THROWS_WITH_AS(MergeCampaignRows(a), doctest::Contains("1 run(s) appear twice (runs 0)"), std::invalid_argument);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace holdfast::validation
