// holdfast-validate: closed-loop validation of generated controllers against the nonlinear
// plant of their vehicle, on scenario files (docs/scenarios.md): the thesis's experiments
// (section 4.2, docs/validation.md), the BlueROV2 Heavy with its arm (docs/vehicles.md §6), or
// any scenario for any controller registered with the tool (CMake holdfast_add_validation_tool);
// the step timing on the runs' own samples (--bench); robustness campaigns (docs/reliability.md).
#include <algorithm>
#include <cmath>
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

#include "campaign.hpp"
#include "closed_loop.hpp"
#include "registry.hpp"
#include "report.hpp"

#ifndef HOLDFAST_SCENARIOS_DIR
#error "HOLDFAST_SCENARIOS_DIR: the folder of the named scenarios (set by holdfast_add_validation_tool)"
#endif
#ifndef HOLDFAST_PLOT_SCRIPT
#error "HOLDFAST_PLOT_SCRIPT: scripts/plot_validation.py (set by holdfast_add_validation_tool)"
#endif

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
  const Campaign campaign = ParseCampaignFile(file, HOLDFAST_SCENARIOS_DIR);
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

/// --bench: times every generated controller's Step on its runs' recorded samples.
void BenchCommand(const std::vector<RunResult>& runs, int repetitions, const std::string& out) {
  const std::string path = out + "/bench.csv";
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error(fmt::format("--bench: cannot write {}. Fix: check --out", path));
  std::fprintf(f, "id,controller,variables,sample_time_s,steps,repetitions,matvec_us,cold_median_us,cold_max_us,"
                  "sequence_median_us,sequence_max_us,cold_median_mv,cold_max_mv,sequence_median_mv,sequence_max_mv,"
                  "sequence_max_percent_of_sample,capped_steps,capped_max_us,forced_caps_median_us,forced_caps_max_us,"
                  "forced_caps_max_mv,forced_caps_max_percent_of_sample\n");
  fmt::print("\nStep timing on the runs' own samples (median of {} timings per step; mv = one Nz x Nz double mat-vec, same run)\n",
             repetitions);
  fmt::print("{:<40} {:>5} {:>6} | {:>9} {:>9} | {:>9} {:>9} | {:>8} {:>8} {:>8} {:>8} | {:>7} | {:>10} {:>8} {:>7} | {}\n", "run",
             "Nz", "steps", "cold med", "cold max", "seq med", "seq max", "cold mv", "max mv", "seq mv", "max mv", "% Ts",
             "at caps", "caps mv", "% Ts", "capped");
  for (const RunResult& run : runs) {
    if (!run.spec.Generated()) continue;
    const RegisteredController& c = FindController(run.spec.controller.name);
    const BenchFigures b = c.bench(run, repetitions);
    const double mv = b.matvec_us > 0.0 ? b.matvec_us : 1.0;
    const double percent = 100.0 * b.sequence_max_us * 1e-6 / c.sample_time;
    const double caps_percent = 100.0 * b.forced_caps_max_us * 1e-6 / c.sample_time;
    fmt::print("{:<40} {:>5} {:>6} | {:>7.2f}µs {:>7.2f}µs | {:>7.2f}µs {:>7.2f}µs | {:>8.1f} {:>8.1f} {:>8.1f} {:>8.1f} | {:>6.3f}% | "
               "{:>8.1f}µs {:>8.0f} {:>6.2f}% | {}{}\n",
               run.spec.Id(), c.num_decision_variables, b.steps, b.cold_median_us, b.cold_max_us, b.sequence_median_us,
               b.sequence_max_us, b.cold_median_us / mv, b.cold_max_us / mv, b.sequence_median_us / mv, b.sequence_max_us / mv,
               percent, b.forced_caps_max_us, b.forced_caps_max_us / mv, caps_percent, b.capped_steps,
               b.capped_steps > 0 ? fmt::format(" (slowest {:.1f} µs)", b.capped_max_us) : "");
    std::fprintf(f, "%s\n",
                 fmt::format("{},{},{},{},{},{},{:.4g},{:.4g},{:.4g},{:.4g},{:.4g},{:.4g},{:.4g},{:.4g},{:.4g},{:.4g},{},{:.4g},{:.4g},{:.4g},{:.4g},{:.4g}",
                             run.spec.Id(), c.name, c.num_decision_variables, c.sample_time, b.steps, b.repetitions,
                             b.matvec_us, b.cold_median_us, b.cold_max_us, b.sequence_median_us, b.sequence_max_us,
                             b.cold_median_us / mv, b.cold_max_us / mv, b.sequence_median_us / mv, b.sequence_max_us / mv,
                             percent, b.capped_steps, b.capped_max_us, b.forced_caps_median_us, b.forced_caps_max_us,
                             b.forced_caps_max_us / mv, caps_percent)
                     .c_str());
  }
  std::fclose(f);
  fmt::print("bench: {}\n", path);
}

/// --target-vectors FILE: the first generated run's recorded steps (arguments, the host's thrust
/// and bound) as a header for the target image tests/targets/scenario_steps.cpp.
void WriteTargetVectors(const std::vector<RunResult>& runs, const std::string& path, int max_steps) {
  const auto run = std::find_if(runs.begin(), runs.end(), [](const RunResult& r) { return r.spec.Generated(); });
  if (run == runs.end()) throw std::invalid_argument("--target-vectors: no generated controller ran. Fix: give --controller <name>");
  const RegisteredController& c = FindController(run->spec.controller.name);
  std::vector<const SampleRecord*> steps;
  for (const SampleRecord& r : run->samples) {
    if (!r.inputs.empty() && static_cast<int>(steps.size()) < max_steps) steps.push_back(&r);
  }
  if (steps.empty()) throw std::invalid_argument("--target-vectors: the run recorded no steps. Fix: lengthen the scenario");
  const auto number = [](double v) {
    if (!std::isfinite(v)) throw std::invalid_argument("--target-vectors: a recorded value is not finite");
    std::string text = fmt::format("{}", v);
    if (text.find_first_of(".e") == std::string::npos) text += ".0";
    return text;
  };
  const int preview_size = c.num_previewed * c.horizon;
  std::string out = fmt::format(
      "// Generated by holdfast-validate --target-vectors from run {} (controller {}). DO NOT EDIT.\n"
      "// The steps of a closed-loop run, for the target image tests/targets/scenario_steps.cpp.\n#pragma once\n\n"
      "namespace holdfast::scenario_vectors {{\n\n"
      "inline constexpr const char* kController = \"{}\";\ninline constexpr int kNumSteps = {};\n"
      "inline constexpr int kNumStates = {};\ninline constexpr int kNumInputs = {};\ninline constexpr int kPreviewSize = {};\n"
      "inline constexpr double kSampleTime = {};  // [s]\n\n"
      "/// Per step: x (kNumStates), x_ref (kNumStates), then the preview column by column (kPreviewSize).\n"
      "inline constexpr double kArguments[kNumSteps][2 * kNumStates + kPreviewSize + 1] = {{\n",
      run->spec.Id(), c.name, c.name, steps.size(), c.num_states, c.num_inputs, preview_size, number(c.sample_time));
  for (const SampleRecord* r : steps) {
    out += "    {";
    for (double v : r->inputs) out += number(v) + ", ";
    out += "0.0},\n";  // (+1: no zero-length rows without preview)
  }
  out += "};\n\n/// The host's thrust per step [input units].\ninline constexpr double kThrust[kNumSteps][kNumInputs] = {\n";
  for (const SampleRecord* r : steps) {
    out += "    {";
    for (size_t i = 0; i < r->thrust.size(); ++i) out += number(r->thrust[i]) + (i + 1 < r->thrust.size() ? ", " : "");
    out += "},\n";
  }
  out += "};\n\n/// The host's certified bound on |U - U*| per step [input units].\ninline constexpr double kBound[kNumSteps] = {\n";
  for (const SampleRecord* r : steps) out += "    " + number(r->optimality) + ",\n";
  out += "};\n\n}  // namespace holdfast::scenario_vectors\n";
  const std::filesystem::path file(path);
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f || std::fputs(out.c_str(), f) < 0 || std::fclose(f) != 0) {
    throw std::runtime_error(fmt::format("--target-vectors: cannot write {}. Fix: check the path", path));
  }
  fmt::print("target vectors: {} steps of {} -> {}\n", steps.size(), run->spec.Id(), path);
}

int Run(int argc, char** argv) {
  CLI::App app{"holdfast-validate: closed-loop validation of generated controllers on scenario files (docs/scenarios.md, "
               "docs/validation.md)."};
  std::string out = "out/validation";
  std::vector<std::string> scenarios{"pitch", "surge", "pitch_thruster_lag", "surge_thruster_lag", "arm_bluerov2"};
  std::vector<std::string> controllers;
  std::vector<double> certainties;
  bool no_plots = false, thesis_only = false, list = false;
  int log_every = 10, bench = 0;
  app.add_option("--out", out, "output folder")->capture_default_str();
  app.add_option("--scenario", scenarios, "scenario files, or names of files in " HOLDFAST_SCENARIOS_DIR)->capture_default_str();
  app.add_option("--controller", controllers,
                 "run only these controllers: labels or names from the scenario, open_loop, pilim, or any registered "
                 "generated controller (--list)");
  app.add_option("--certainty", certainties, "preview certainty factors c [%] for every scenario (default: each scenario's)")
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--log-every", log_every, "plant steps between logged rows")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_flag("--no-plots", no_plots, "write CSVs only");
  app.add_flag("--thesis-only", thesis_only, "the default scenarios without the thruster-lag and arm runs (pitch, surge)");
  app.add_option("--bench", bench, "then time each generated controller's Step on its runs' samples, N timings per step")
      ->expected(0, 1)->default_str("50")->check(CLI::Range(1, 100000));
  app.add_flag("--list", list, "list the registered generated controllers and exit");
  bool capacity = false;
  app.add_flag("--capacity", capacity,
               "instead of running: for each scenario, which single thruster failures leave its static demand out of reach "
               "(docs/reliability.md, capacity argument)");
  std::string target_vectors;
  int target_steps = 100;
  app.add_option("--target-vectors", target_vectors,
                 "write the first generated run's steps as a header for the target images (targets.py count)");
  app.add_option("--target-steps", target_steps, "with --target-vectors: at most this many steps")->capture_default_str()
      ->check(CLI::Range(1, 10000));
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
  if (app.count("--bench") > 0 && bench == 0) bench = 50;
  if (list) {
    for (const RegisteredController& c : RegisteredControllers()) {
      fmt::print("{:<32} {:<6} {} inputs, N = {}, Ts = {} s, {} variables  (spec {})\n", c.name, c.scalar, c.num_inputs, c.horizon,
                 c.sample_time, c.num_decision_variables, c.spec_path);
    }
    return 0;
  }
  if (!campaign_file.empty()) return RunCampaignCommand(campaign_file, shard, jobs, app.count("--out") > 0 ? out : "");
  if (!merge_files.empty()) {
    if (app.count("--out") == 0) throw std::invalid_argument("--merge: no --out folder. Fix: add --out <folder> for the merged runs and table");
    return MergeCommand(merge_files, out);
  }
  if (thesis_only) {
    if (app.count("--scenario") > 0) throw std::invalid_argument("--thesis-only: also --scenario given. Fix: use one of them");
    scenarios = {"pitch", "surge"};
  }

  if (capacity) {
    for (const std::string& name : scenarios) {
      const Scenario scenario = ParseScenarioFile(ResolveScenarioPath(name, HOLDFAST_SCENARIOS_DIR));
      const std::vector<RunSpec> runs = ScenarioRuns(scenario, controllers, log_every);
      const auto it = std::find_if(runs.begin(), runs.end(), [](const RunSpec& r) { return r.Generated(); });
      const RunSpec& spec = it != runs.end() ? *it : runs.front();
      fmt::print("{} (vehicle of {}): one thruster at 0 N, the others within their bounds, against tau(t) = g(0) - w(t):\n",
                 scenario.name, spec.Generated() ? spec.controller.name : spec.vehicle);
      for (const FailureCapacity& f : SingleFailureCapacity(spec)) {
        fmt::print("  {:<6} worst residual {:10.4g} (N, N m) at t = {:5.1f} s  {}\n", f.thruster, f.worst_residual, f.worst_time,
                   f.survivable ? "survivable (statically)" : "NOT survivable: no controller can hold station");
      }
    }
    return 0;
  }

  std::vector<RunSpec> specs;
  for (const std::string& name : scenarios) {
    Scenario scenario = ParseScenarioFile(ResolveScenarioPath(name, HOLDFAST_SCENARIOS_DIR));
    if (!certainties.empty()) {
      scenario.certainties.clear();
      for (double c : certainties) scenario.certainties.push_back(c / 100.0);
    }
    for (RunSpec& spec : ScenarioRuns(scenario, controllers, log_every)) {
      spec.keep_step_inputs = bench > 0 || !target_vectors.empty();
      specs.push_back(std::move(spec));
    }
  }
  std::filesystem::create_directories(out);
  std::vector<RunResult> runs;
  for (size_t i = 0; i < specs.size(); ++i) {
    RunResult run = RunClosedLoop(specs[i]);
    const std::string csv = fmt::format("{}/{}.csv", out, run.spec.Id());
    WriteRunCsv(csv, run);
    const RunMetrics& m = run.metrics;
    fmt::print("[{:2}/{}] {:<36} peak |theta| {:.4g} deg, |phi| {:.4g} deg, |x| {:.4g} m, |z| {:.4g} m, settled {:.4g} s -> {}\n",
               i + 1, specs.size(), run.spec.Id(), m.peak_abs_theta_deg, m.peak_abs_phi_deg, m.peak_abs_x_m, m.peak_abs_z_m,
               m.settle_time_s, csv);
    run.rows.clear();  // the CSV has them; keep memory flat
    runs.push_back(std::move(run));
  }
  WriteSummaryCsv(out + "/summary.csv", runs);
  WriteMetricsCsv(out + "/metrics.csv", runs);
  WriteConstraintsCsv(out + "/constraints.csv", runs);
  fmt::print("\n{}\nsummary: {}/summary.csv, metrics: {}/metrics.csv\n", ComparisonTable(runs), out, out);
  if (bench > 0) BenchCommand(runs, bench, out);
  if (!target_vectors.empty()) WriteTargetVectors(runs, target_vectors, target_steps);
  if (!no_plots) {
    const std::string command = fmt::format("/usr/bin/python3 '{}' '{}'", HOLDFAST_PLOT_SCRIPT, out);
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
