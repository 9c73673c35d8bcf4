// Running the robustness campaign: the runs' draws, the closed loop with its faults, the score,
// and the threads (docs/reliability.md §3).
#include "campaign.hpp"
#include "registry.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <string>
#include <thread>

namespace holdfast::validation {
namespace {

// SplitMix64 (Steele, Lea, Flood 2014): a well-mixed 64-bit hash for deriving seeds.
std::uint64_t Mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// FNV-1a (64 bit) of a name: a stable number for a scenario, whatever its place in the file.
std::uint64_t Fnv1a(const std::string& name) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : name) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
  return h;
}

}  // namespace

CampaignRun MakeCampaignRun(const Campaign& campaign, long index) {
  const long per_controller = campaign.runs;
  const long per_scenario = per_controller * static_cast<long>(campaign.controllers.size());
  const long per_case = per_scenario * static_cast<long>(campaign.scenarios.size());
  CampaignRun run;
  run.index = index;
  run.case_index = static_cast<int>(index / per_case);
  run.scenario_index = static_cast<int>(index % per_case / per_scenario);
  run.controller_index = static_cast<int>(index % per_scenario / per_controller);
  run.seed_index = static_cast<int>(index % per_controller);
  // Common random numbers: run i of every case draws the same vehicle, thruster and noise streams
  // (DrawFaults() always draws all of them, in one order), so two cases differ by their settings
  // alone, not by their draws. Each scenario has its own streams (from its name, so reordering
  // cases or scenarios changes nothing): pitch and surge are not the same noise twice.
  run.seed = Mix(Mix(campaign.seed ^ Fnv1a(campaign.scenarios[static_cast<size_t>(run.scenario_index)])) ^
                 static_cast<std::uint64_t>(run.seed_index));

  const CampaignCase& k = campaign.cases[static_cast<size_t>(run.case_index)];
  const Scenario& scenario = campaign.scenario_data[static_cast<size_t>(run.scenario_index)];
  RunSpec& spec = run.spec;
  spec = ScenarioRuns(scenario, {campaign.controllers[static_cast<size_t>(run.controller_index)]}, 1000).front();
  spec.certainty = spec.Generated() ? campaign.certainty : 0.0;
  spec.log_every = 1000;  // the campaign keeps figures, not trajectories
  spec.faults = DrawFaults(k, run.seed, FindController(spec.vehicle).input_names);
  return run;
}

CampaignRow RunCampaignRun(const Campaign& campaign, long index) {
  const CampaignRun run = MakeCampaignRun(campaign, index);
  const RunResult result = RunClosedLoop(run.spec);
  const RunMetrics& m = result.metrics;
  CampaignRow row;
  row.campaign = campaign.name;
  row.digest = campaign.digest;
  row.run_index = index;
  row.run_total = campaign.TotalRuns();
  row.case_name = campaign.cases[static_cast<size_t>(run.case_index)].name;
  row.scenario = campaign.scenarios[static_cast<size_t>(run.scenario_index)];
  row.controller = campaign.controllers[static_cast<size_t>(run.controller_index)];
  row.seed_index = run.seed_index;
  row.seed = run.seed;
  const Faults& f = run.spec.faults;
  row.failed_thruster = f.failed_thruster;
  row.measurement_delay = f.measurement_delay;
  row.noise = f.noise_sigma.cwiseAbs().maxCoeff() > 0.0;
  row.mass = f.mass;
  row.added_mass = f.added_mass;
  row.damping = f.damping;
  row.buoyancy = f.buoyancy;
  row.righting = f.righting;
  row.peak_x_m = m.peak_abs_x_m;
  row.peak_y_m = m.peak_abs_y_m;
  row.peak_z_m = m.peak_abs_z_m;
  row.peak_phi_deg = m.peak_abs_phi_deg;
  row.peak_theta_deg = m.peak_abs_theta_deg;
  row.peak_psi_deg = m.peak_abs_psi_deg;
  row.peak_position_m = std::max({m.peak_abs_x_m, m.peak_abs_y_m, m.peak_abs_z_m});
  row.peak_angle_deg = std::max({m.peak_abs_phi_deg, m.peak_abs_theta_deg, m.peak_abs_psi_deg});
  row.max_abs_thrust_n = m.max_abs_thrust_n;
  row.final_pose_error = m.final_pose_error;
  row.invalid_samples = m.invalid_samples;
  row.capped_samples = m.capped_samples;
  row.solve_us_max = m.solve_cpu_us_max.value_or(0.0);
  row.max_newton_iterations = m.max_newton_iterations;
  row.max_gradient_iterations = m.max_gradient_iterations;
  // A run whose state stopped being finite is a failure whatever its peaks say.
  row.success = std::isfinite(row.peak_position_m) && std::isfinite(row.peak_angle_deg) && std::isfinite(row.final_pose_error) &&
                row.peak_position_m <= campaign.success.max_position_m && row.peak_angle_deg <= campaign.success.max_angle_deg &&
                row.invalid_samples == 0;
  return row;
}

std::vector<CampaignRow> RunCampaign(const Campaign& campaign, const Shard& shard, int jobs,
                                     const std::function<void(const CampaignRow&, long, long)>& progress) {
  std::vector<long> indices;
  for (long i = shard.index; i < campaign.TotalRuns(); i += shard.count) indices.push_back(i);
  std::vector<CampaignRow> rows(indices.size());
  std::atomic<size_t> next{0};
  std::mutex report;
  long done = 0;
  std::exception_ptr failure;
  const auto worker = [&]() {
    // Runs are independent (each controller owns its workspace); errors travel to the caller.
    try {
      for (size_t j = next++; j < indices.size(); j = next++) {
        rows[j] = RunCampaignRun(campaign, indices[j]);
        const std::lock_guard<std::mutex> lock(report);
        if (progress) progress(rows[j], ++done, static_cast<long>(indices.size()));
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(report);
      if (!failure) failure = std::current_exception();
      next = indices.size();
    }
  };
  const int threads = std::max(1, std::min<int>(jobs, static_cast<int>(indices.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  return rows;
}

}  // namespace holdfast::validation
