#pragma once
/// @file
/// The closed-loop robustness campaign (docs/reliability.md §3): a campaign file names cases
/// (plant perturbation, sensor noise, a failed thruster, a measurement delay, or a mix), the
/// scenarios and the controllers; every case runs N seeded times per scenario and controller.
///
/// Runs are numbered in a fixed order (case, scenario, controller, seed index), so any slice of
/// them can run anywhere: `--shard i/n` takes the runs whose index is i modulo n, and the merge
/// step checks that the shards' CSVs make up the whole campaign exactly once. A run's random
/// draws depend on the campaign seed, its case, scenario and seed index — not on the shard, the
/// thread or the controller — so all controllers face the same perturbed vehicles, noise
/// sequences and failed thrusters (common random numbers).

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "closed_loop.hpp"

namespace holdfast::validation {

/// A case: the fault keys of scenario.hpp (FaultSpec) with its name.
using CampaignCase = FaultSpec;

struct SuccessBounds {
  double max_position_m = 0.05;  ///< peak |x|, |y|, |z| of the true pose
  double max_angle_deg = 1.0;    ///< peak |φ|, |θ|, |ψ| of the true pose
};

struct Campaign {
  std::string path;    ///< the file it came from
  std::string name;
  std::string digest;  ///< of the file's bytes: shards of one campaign carry the same digest
  std::uint64_t seed = 1;
  int runs = 1;        ///< seeded runs per case, scenario and controller
  double duration = 40.0;
  double certainty = 1.0;  ///< MPC preview certainty c
  std::vector<std::string> scenarios;    ///< as given: scenario names (scenarios/<name>.toml) or files
  std::vector<Scenario> scenario_data;   ///< the scenarios read, with the campaign's duration
  std::vector<std::string> controllers;  ///< labels (or names) of each scenario's controllers, e.g. mpc, pilim
  SuccessBounds success;
  std::vector<CampaignCase> cases;

  long TotalRuns() const {
    return static_cast<long>(cases.size() * scenarios.size() * controllers.size()) * runs;
  }
};

/// Reads and validates a campaign file (TOML, format in docs/reliability.md); throws
/// std::invalid_argument naming the file, the field, the bad value and the fix. Scenario names
/// are looked up in `scenarios_dir`, paths relative to the campaign file's folder.
Campaign ParseCampaignFile(const std::string& path, const std::string& scenarios_dir);
Campaign ParseCampaignText(const std::string& text, const std::string& path, const std::string& scenarios_dir);

/// "i/n" with 0 ≤ i < n.
struct Shard {
  long index = 0, count = 1;
};
Shard ParseShard(const std::string& text);

/// One run of the campaign, fully determined by the campaign and its index.
struct CampaignRun {
  long index = 0;
  int case_index = 0, scenario_index = 0, controller_index = 0, seed_index = 0;
  std::uint64_t seed = 0;  ///< of the case/scenario/seed index (shared by the controllers)
  RunSpec spec;            ///< with the drawn faults
};
CampaignRun MakeCampaignRun(const Campaign& campaign, long index);

/// One line of a campaign CSV: the run's identity, its draws and its figures.
struct CampaignRow {
  std::string campaign, digest;
  long run_index = 0, run_total = 0;
  std::string case_name, scenario, controller;
  int seed_index = 0;
  std::uint64_t seed = 0;
  int failed_thruster = -1;  ///< −1: none
  double measurement_delay = 0.0;
  bool noise = false;
  double mass = 1.0, buoyancy = 1.0, righting = 1.0;
  std::array<double, 6> added_mass{}, damping{};
  bool success = false;
  double peak_position_m = 0.0, peak_angle_deg = 0.0;
  double peak_x_m = 0.0, peak_y_m = 0.0, peak_z_m = 0.0, peak_phi_deg = 0.0, peak_theta_deg = 0.0, peak_psi_deg = 0.0;
  double max_abs_thrust_n = 0.0, final_pose_error = 0.0;
  int invalid_samples = 0, capped_samples = 0;
  double solve_us_max = 0.0;  ///< largest thread CPU time of one controller step [µs]; 0 for PILIM (no solver)
  int max_newton_iterations = 0, max_gradient_iterations = 0;  ///< of the run's worst steps
};

/// Simulates run `index` and scores it against the campaign's success bounds.
CampaignRow RunCampaignRun(const Campaign& campaign, long index);

/// Runs the shard's runs on `jobs` threads; `progress` is called (serialised) after each run.
std::vector<CampaignRow> RunCampaign(const Campaign& campaign, const Shard& shard, int jobs,
                                     const std::function<void(const CampaignRow&, long done, long of)>& progress);

/// CSV with a header line; ReadCampaignCsv checks the header and every field.
void WriteCampaignCsv(const std::string& path, const std::vector<CampaignRow>& rows);
std::vector<CampaignRow> ReadCampaignCsv(const std::string& path);

/// Combines shards: all rows must come from one campaign (name, digest, total) and together
/// hold every run index exactly once; throws naming the missing or repeated runs otherwise.
std::vector<CampaignRow> MergeCampaignRows(std::vector<CampaignRow> rows);

/// Per case, scenario and controller: runs, success rate, worst peaks, worst solve time.
std::string CampaignTable(const std::vector<CampaignRow>& rows);
void WriteCampaignSummaryCsv(const std::string& path, const std::vector<CampaignRow>& rows);
/// CampaignTable(rows) into a file, atomically like the CSVs.
void WriteCampaignTable(const std::string& path, const std::vector<CampaignRow>& rows);

}  // namespace holdfast::validation
