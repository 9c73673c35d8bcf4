// holdfast-validate: the thesis's closed-loop experiments (section 4.2) with the generated
// koch2017 controller, PILIM and open loop, against the nonlinear plant (docs/validation.md);
// and the BlueROV2 Heavy with its Reach Alpha 5 at work (docs/vehicles.md §6).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "arm_scenario.hpp"
#include "campaign.hpp"
#include "closed_loop.hpp"
#include "report.hpp"

namespace {

using namespace holdfast::validation;

void WriteCampaignOutputs(const std::string& out, const std::vector<CampaignRow>& rows) {
  WriteCampaignCsv(out + "/runs.csv", rows);
  WriteCampaignSummaryCsv(out + "/summary.csv", rows);
  WriteCampaignTable(out + "/summary.md", rows);
  fmt::print("\n{}\nruns: {}/runs.csv\nsummary: {}/summary.csv, {}/summary.md\n", CampaignTable(rows), out, out, out);
}

/// --campaign FILE [--shard i/n] [--jobs J]: runs (a slice of) a robustness campaign.
int RunCampaignCommand(const std::string& file, const std::string& shard_text, int jobs, std::string out) {
  const Campaign campaign = ParseCampaignFile(file);
  const Shard shard = ParseShard(shard_text);
  if (out.empty()) out = "out/campaign/" + campaign.name;
  std::filesystem::create_directories(out);
  fmt::print("campaign {} ({}): {} cases x {} scenarios x {} controllers x {} runs = {} runs; shard {}/{}; {} threads\n",
             campaign.name, campaign.digest, campaign.cases.size(), campaign.scenarios.size(), campaign.controllers.size(),
             campaign.runs, campaign.TotalRuns(), shard.index, shard.count, jobs);
  const auto rows = RunCampaign(campaign, shard, jobs, [](const CampaignRow& r, long done, long of) {
    fmt::print("[{:4}/{}] run {:4} {:<18} {:<6} {:<16} seed {:<3} {} peak {:.3g} m {:.3g} deg{}\n", done, of, r.run_index,
               r.case_name, r.scenario, r.controller, r.seed_index, r.success ? "ok  " : "FAIL", r.peak_position_m,
               r.peak_angle_deg, r.failed_thruster >= 0 ? fmt::format(" (F{} failed)", r.failed_thruster + 1) : "");
    std::fflush(stdout);
  });
  if (shard.count == 1) {
    WriteCampaignOutputs(out, MergeCampaignRows(rows));
  } else {
    const std::string path = fmt::format("{}/runs-{}-of-{}.csv", out, shard.index, shard.count);
    WriteCampaignCsv(path, rows);
    fmt::print("shard {}/{}: {} runs -> {}\nmerge all shards with: holdfast-validate --merge {}/runs-*-of-{}.csv --out {}\n",
               shard.index, shard.count, rows.size(), path, out, shard.count, out);
  }
  return 0;
}

/// --merge CSV… --out DIR: combines the shards' CSVs of one campaign and writes its table.
int MergeCommand(const std::vector<std::string>& files, const std::string& out) {
  std::vector<CampaignRow> rows;
  for (const std::string& f : files) {
    auto part = ReadCampaignCsv(f);
    rows.insert(rows.end(), part.begin(), part.end());
  }
  const auto merged = MergeCampaignRows(std::move(rows));
  std::filesystem::create_directories(out);
  fmt::print("merged {} files: {} runs of campaign {} ({})\n", files.size(), merged.size(), merged.front().campaign,
             merged.front().digest);
  WriteCampaignOutputs(out, merged);
  return 0;
}

int Run(int argc, char** argv) {
  CLI::App app{"holdfast-validate: closed-loop validation of the generated koch2017 and bluerov2_heavy controllers "
               "(docs/validation.md, docs/vehicles.md)."};
  std::string out = "out/validation";
  std::vector<std::string> scenarios{"pitch", "surge", "arm_bluerov2"};
  std::vector<std::string> controllers{"open_loop", "pilim", "mpc", "mpc_offset_free"};
  std::vector<double> certainties{100, 99, 95, 90, 80, 70, 50, 0};
  bool no_plots = false;
  bool no_extensions = false;
  double rate_limit = kGeneratedRateLimit, thruster_lag = 0.1;
  int log_every = 10;
  app.add_option("--out", out, "output folder")->capture_default_str();
  app.add_option("--scenario", scenarios, "scenarios to run: pitch, surge, arm_bluerov2")->capture_default_str()
      ->check(CLI::IsMember({"pitch", "surge", "arm_bluerov2"}));
  app.add_option("--controller", controllers, "controllers: open_loop, pilim, mpc, mpc_offset_free")->capture_default_str()
      ->check(CLI::IsMember({"open_loop", "pilim", "mpc", "mpc_offset_free"}));
  app.add_option("--certainty", certainties, "MPC certainty factors c [%] (arm_bluerov2 default: 100 50 0)")
      ->capture_default_str()->check(CLI::Range(0.0, 100.0));
  app.add_option("--log-every", log_every, "plant steps (1 ms) between logged rows")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_flag("--no-plots", no_plots, "write CSVs only");
  app.add_flag("--thesis-only", no_extensions, "skip the rate-limit / thruster-lag runs");
  app.add_option("--rate-limit", rate_limit, "rate limit of the extension runs [N per 0.2 s]")->capture_default_str();
  app.add_option("--thruster-lag", thruster_lag, "thruster time constant of the extension runs [s]")->capture_default_str()
      ->check(CLI::PositiveNumber);
  std::string campaign_file, shard = "0/1";
  std::vector<std::string> merge_files;
  int jobs = static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  auto* campaign_option = app.add_option("--campaign", campaign_file,
                                         "run a robustness campaign file instead (docs/reliability.md; e.g. "
                                         "examples/validation/campaigns/default.toml); --out defaults to out/campaign/<name>")
                              ->check(CLI::ExistingFile);
  app.add_option("--shard", shard, "with --campaign: run the runs whose index is i modulo n")->capture_default_str()->needs(campaign_option);
  app.add_option("--jobs", jobs, "with --campaign: threads (default: the cores)")->capture_default_str()->check(CLI::Range(1, 256));
  app.add_option("--merge", merge_files, "combine campaign shard CSVs (runs-*-of-n.csv) into --out")->check(CLI::ExistingFile)
      ->excludes(campaign_option);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (!campaign_file.empty()) return RunCampaignCommand(campaign_file, shard, jobs, app.count("--out") > 0 ? out : "");
  if (!merge_files.empty()) {
    if (app.count("--out") == 0) throw std::invalid_argument("--merge: no --out folder. Fix: add --out <folder> for the merged runs and table");
    return MergeCommand(merge_files, out);
  }

  const auto add_runs = [&](const Scenario& scenario, const std::vector<double>& percentages, std::vector<RunSpec>& to) {
    for (const std::string& c : controllers) {
      if (c == "mpc" || c == "mpc_offset_free") {
        const ControllerKind kind = c == "mpc" ? ControllerKind::kMpc : ControllerKind::kMpcOffsetFree;
        for (double certainty : percentages) to.push_back({scenario, kind, certainty / 100.0, log_every, 0.0, 0.0});
      } else {
        to.push_back({scenario, c == "pilim" ? ControllerKind::kPilim : ControllerKind::kOpenLoop, 0.0, log_every, 0.0, 0.0});
      }
    }
  };
  std::vector<RunSpec> specs;
  for (const std::string& name : scenarios) {
    if (name == "pitch" || name == "surge") add_runs(name == "pitch" ? PitchScenario() : SurgeScenario(), certainties, specs);
  }
  // Beyond the thesis: a thruster rate limit in the controllers and a first-order thruster lag in
  // the plant, for MPC and offset-free MPC at full and no preview, and PILIM (same lag, slew-limited).
  if (!no_extensions) {
    for (const std::string& name : scenarios) {
      if (name != "pitch" && name != "surge") continue;  // no thruster-aware BlueROV2 controller
      const Scenario scenario = name == "pitch" ? PitchScenario() : SurgeScenario();
      for (const std::string& c : controllers) {
        if (c == "pilim") specs.push_back({scenario, ControllerKind::kPilim, 0.0, log_every, rate_limit, thruster_lag});
        if (c != "mpc" && c != "mpc_offset_free") continue;
        const ControllerKind kind = c == "mpc" ? ControllerKind::kMpc : ControllerKind::kMpcOffsetFree;
        for (double certainty : {1.0, 0.0}) specs.push_back({scenario, kind, certainty, log_every, rate_limit, thruster_lag});
      }
    }
  }
  // Beyond the thesis, after its runs: the BlueROV2 Heavy with the Reach Alpha 5 (docs/vehicles.md),
  // at c = 100, 50, 0 % unless --certainty is given.
  if (std::find(scenarios.begin(), scenarios.end(), "arm_bluerov2") != scenarios.end()) {
    add_runs(ArmBlueRov2Scenario(), app.count("--certainty") > 0 ? certainties : std::vector<double>{100, 50, 0}, specs);
  }
  std::filesystem::create_directories(out);
  std::vector<RunResult> runs;
  for (size_t i = 0; i < specs.size(); ++i) {
    RunResult run = RunClosedLoop(specs[i]);
    const std::string csv = fmt::format("{}/{}.csv", out, run.spec.Id());
    WriteRunCsv(csv, run);
    if (run.spec.scenario.arm) {
      fmt::print("[{:2}/{}] {:<36} peak |theta| {:.4g} deg, |phi| {:.4g} deg, |x| {:.4g} m, |z| {:.4g} m -> {}\n", i + 1,
                 specs.size(), run.spec.Id(), run.metrics.peak_abs_theta_deg, run.metrics.peak_abs_phi_deg,
                 run.metrics.peak_abs_x_m, run.metrics.peak_abs_z_m, csv);
    } else {
      fmt::print("[{:2}/{}] {:<36} peak |theta| {:.4g} deg, |x| {:.4g} m, |z| {:.4g} m -> {}\n", i + 1, specs.size(),
                 run.spec.Id(), run.metrics.peak_abs_theta_deg, run.metrics.peak_abs_x_m, run.metrics.peak_abs_z_m, csv);
    }
    run.rows.clear();  // the CSV has them; keep memory flat
    runs.push_back(std::move(run));
  }
  WriteSummaryCsv(out + "/summary.csv", runs);
  fmt::print("\n{}\nsummary: {}/summary.csv\n", ComparisonTable(runs), out);
  if (!no_plots) {
    const std::string script = HOLDFAST_SOURCE_DIR "/scripts/plot_validation.py";
    const std::string command = fmt::format("/usr/bin/python3 '{}' '{}'", script, out);
    if (std::system(command.c_str()) != 0) {
      fmt::print(stderr, "holdfast-validate: warning: plotting failed ({}); the CSVs are complete\n", command);
    } else {
      fmt::print("plots: {}/*.png\n", out);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const std::exception& e) {
    fmt::print(stderr, "holdfast-validate: error: {}\n", e.what());
    return 1;
  }
}
