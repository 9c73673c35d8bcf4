// Campaign outputs: the per-run CSV (written by every shard, read back by the merge), the merge
// checks, and the per-case table (docs/reliability.md §3).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include <fmt/format.h>

#include "campaign.hpp"

namespace holdfast::validation {
namespace {

constexpr const char* kHeader =
    "campaign,digest,run_index,run_total,case,scenario,controller,seed_index,seed,failed_thruster,measurement_delay_s,"
    "noise,mass,added_mass_u,added_mass_v,added_mass_w,added_mass_p,added_mass_q,added_mass_r,damping_u,damping_v,"
    "damping_w,damping_p,damping_q,damping_r,buoyancy,righting,success,peak_position_m,peak_angle_deg,peak_x_m,peak_y_m,"
    "peak_z_m,peak_phi_deg,peak_theta_deg,peak_psi_deg,max_abs_thrust_n,final_pose_error,invalid_samples,capped_samples,"
    "step_cpu_us_max,max_active_set_iterations,max_gradient_iterations";

/// Writes beside `path` and renames, so a killed shard leaves either its whole CSV or none.
void WriteTextAtomically(const std::string& path, const std::string& text) {
  const std::filesystem::path target(path);
  if (target.has_parent_path()) std::filesystem::create_directories(target.parent_path());
  const std::string temporary = path + ".partial";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) {
      std::filesystem::remove(temporary);
      throw std::runtime_error(fmt::format("WriteTextAtomically(): cannot write \"{}\". Fix: check that the folder is writable "
                                           "and the disk not full",
                                           temporary));
    }
  }
  std::filesystem::rename(temporary, target);
}

std::string ThrusterName(int i) { return i < 0 ? "none" : fmt::format("F{}", i + 1); }

std::string Line(const CampaignRow& r) {
  std::string line = fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{}", r.campaign, r.digest, r.run_index, r.run_total,
                                 r.case_name, r.scenario, r.controller, r.seed_index, r.seed, ThrusterName(r.failed_thruster),
                                 r.measurement_delay, r.noise ? 1 : 0, r.mass);
  for (double a : r.added_mass) line += fmt::format(",{}", a);
  for (double d : r.damping) line += fmt::format(",{}", d);
  line += fmt::format(",{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}", r.buoyancy, r.righting, r.success ? 1 : 0,
                      r.peak_position_m, r.peak_angle_deg, r.peak_x_m, r.peak_y_m, r.peak_z_m, r.peak_phi_deg, r.peak_theta_deg,
                      r.peak_psi_deg, r.max_abs_thrust_n, r.final_pose_error, r.invalid_samples, r.capped_samples, r.solve_us_max);
  line += fmt::format(",{},{}", r.max_newton_iterations, r.max_gradient_iterations);
  return line;
}

class FieldReader {
 public:
  FieldReader(const std::string& path, long line, const std::string& text) : path_(path), line_(line) {
    std::stringstream in(text);
    for (std::string field; std::getline(in, field, ',');) fields_.push_back(field);
    if (!text.empty() && text.back() == ',') fields_.emplace_back();
  }
  size_t size() const { return fields_.size(); }
  const std::string& Text(size_t i) const { return fields_[i]; }
  double Number(size_t i) const {
    size_t used = 0;
    double value = 0.0;
    try {
      value = std::stod(fields_[i], &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != fields_[i].size()) Fail(i, "a number");
    return value;
  }
  long Integer(size_t i) const {
    const double v = Number(i);
    if (v != std::floor(v)) Fail(i, "an integer");
    return static_cast<long>(v);
  }
  std::uint64_t Unsigned(size_t i) const {
    size_t used = 0;
    std::uint64_t value = 0;
    try {
      value = std::stoull(fields_[i], &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != fields_[i].size()) Fail(i, "an unsigned integer");
    return value;
  }

 private:
  [[noreturn]] void Fail(size_t i, const char* what) const {
    throw std::invalid_argument(fmt::format("ReadCampaignCsv(): {}:{}: field {} is \"{}\", not {}. Fix: use the CSV a "
                                            "campaign shard wrote, unedited",
                                            path_, line_, i + 1, fields_[i], what));
  }
  std::string path_;
  long line_;
  std::vector<std::string> fields_;
};

struct Group {
  long runs = 0, successes = 0, invalid = 0, capped = 0;
  double peak_position = 0.0, peak_angle = 0.0, solve_us = 0.0;
  int newton = 0, gradient = 0;
  bool finite = true;
};

using GroupKey = std::tuple<std::string, std::string, std::string>;

// Groups in the campaign's own order (first appearance by run index).
std::vector<std::pair<GroupKey, Group>> Groups(const std::vector<CampaignRow>& rows) {
  std::vector<const CampaignRow*> sorted;
  for (const CampaignRow& r : rows) sorted.push_back(&r);
  std::sort(sorted.begin(), sorted.end(), [](const CampaignRow* a, const CampaignRow* b) { return a->run_index < b->run_index; });
  std::vector<std::pair<GroupKey, Group>> groups;
  std::map<GroupKey, size_t> where;
  for (const CampaignRow* r : sorted) {
    const GroupKey key{r->case_name, r->scenario, r->controller};
    auto it = where.find(key);
    if (it == where.end()) {
      it = where.emplace(key, groups.size()).first;
      groups.push_back({key, Group{}});
    }
    Group& g = groups[it->second].second;
    ++g.runs;
    g.successes += r->success ? 1 : 0;
    g.invalid += r->invalid_samples;
    g.capped += r->capped_samples;
    g.finite = g.finite && std::isfinite(r->final_pose_error);
    g.peak_position = std::max(g.peak_position, r->peak_position_m);
    g.peak_angle = std::max(g.peak_angle, r->peak_angle_deg);
    g.solve_us = std::max(g.solve_us, r->solve_us_max);
    g.newton = std::max(g.newton, r->max_newton_iterations);
    g.gradient = std::max(g.gradient, r->max_gradient_iterations);
  }
  return groups;
}

}  // namespace

void WriteCampaignCsv(const std::string& path, const std::vector<CampaignRow>& rows) {
  std::string text = std::string(kHeader) + "\n";
  for (const CampaignRow& r : rows) text += Line(r) + "\n";
  WriteTextAtomically(path, text);
}

std::vector<CampaignRow> ReadCampaignCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(fmt::format("ReadCampaignCsv(): cannot read \"{}\". Fix: check the path", path));
  std::string line;
  if (!std::getline(in, line) || line != kHeader) {
    throw std::invalid_argument(fmt::format("ReadCampaignCsv(): {}: the first line is not a campaign CSV header. Fix: pass "
                                            "the runs-*.csv files that holdfast-validate --campaign wrote",
                                            path));
  }
  const size_t columns = static_cast<size_t>(std::count(line.begin(), line.end(), ',')) + 1;
  std::vector<CampaignRow> rows;
  for (long number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const FieldReader f(path, number, line);
    if (f.size() != columns) {
      throw std::invalid_argument(fmt::format("ReadCampaignCsv(): {}:{}: {} fields, expected {}. Fix: use the CSV a campaign "
                                              "shard wrote, unedited (a shard that was killed while writing leaves none)",
                                              path, number, f.size(), columns));
    }
    CampaignRow r;
    size_t i = 0;
    r.campaign = f.Text(i++);
    r.digest = f.Text(i++);
    r.run_index = f.Integer(i++);
    r.run_total = f.Integer(i++);
    r.case_name = f.Text(i++);
    r.scenario = f.Text(i++);
    r.controller = f.Text(i++);
    r.seed_index = static_cast<int>(f.Integer(i++));
    r.seed = f.Unsigned(i++);
    const std::string thruster = f.Text(i++);
    r.failed_thruster = thruster == "none" ? -1 : thruster[1] - '1';
    r.measurement_delay = f.Number(i++);
    r.noise = f.Integer(i++) != 0;
    r.mass = f.Number(i++);
    for (double& a : r.added_mass) a = f.Number(i++);
    for (double& d : r.damping) d = f.Number(i++);
    r.buoyancy = f.Number(i++);
    r.righting = f.Number(i++);
    r.success = f.Integer(i++) != 0;
    r.peak_position_m = f.Number(i++);
    r.peak_angle_deg = f.Number(i++);
    r.peak_x_m = f.Number(i++);
    r.peak_y_m = f.Number(i++);
    r.peak_z_m = f.Number(i++);
    r.peak_phi_deg = f.Number(i++);
    r.peak_theta_deg = f.Number(i++);
    r.peak_psi_deg = f.Number(i++);
    r.max_abs_thrust_n = f.Number(i++);
    r.final_pose_error = f.Number(i++);
    r.invalid_samples = static_cast<int>(f.Integer(i++));
    r.capped_samples = static_cast<int>(f.Integer(i++));
    r.solve_us_max = f.Number(i++);
    r.max_newton_iterations = static_cast<int>(f.Integer(i++));
    r.max_gradient_iterations = static_cast<int>(f.Integer(i++));
    rows.push_back(r);
  }
  return rows;
}

std::vector<CampaignRow> MergeCampaignRows(std::vector<CampaignRow> rows) {
  if (rows.empty()) throw std::invalid_argument("MergeCampaignRows(): no runs in the given CSVs. Fix: pass the shards' runs-*.csv files");
  const CampaignRow& first = rows.front();
  for (const CampaignRow& r : rows) {
    if (r.campaign != first.campaign || r.digest != first.digest || r.run_total != first.run_total) {
      throw std::invalid_argument(fmt::format("MergeCampaignRows(): run {} comes from campaign {} ({}, {} runs), run {} from {} ({}, "
                                              "{} runs). Fix: merge the shards of one campaign file only",
                                              first.run_index, first.campaign, first.digest, first.run_total, r.run_index,
                                              r.campaign, r.digest, r.run_total));
    }
  }
  std::sort(rows.begin(), rows.end(), [](const CampaignRow& a, const CampaignRow& b) { return a.run_index < b.run_index; });
  std::vector<long> missing, repeated;
  long expected = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    const long index = rows[i].run_index;
    if (index < 0 || index >= first.run_total) {
      throw std::invalid_argument(fmt::format("MergeCampaignRows(): run index {} is outside 0…{}. Fix: use the shards' CSVs unedited",
                                              index, first.run_total - 1));
    }
    if (i > 0 && index == rows[i - 1].run_index) {
      repeated.push_back(index);
      continue;
    }
    for (; expected < index; ++expected) missing.push_back(expected);
    expected = index + 1;
  }
  for (; expected < first.run_total; ++expected) missing.push_back(expected);
  const auto list = [](const std::vector<long>& v) {
    std::string text;
    for (size_t i = 0; i < v.size() && i < 10; ++i) text += fmt::format("{}{}", i ? ", " : "", v[i]);
    return v.size() > 10 ? text + fmt::format(" and {} more", v.size() - 10) : text;
  };
  if (!repeated.empty()) {
    throw std::invalid_argument(fmt::format("MergeCampaignRows(): {} run(s) appear twice (runs {}). Fix: pass each shard's CSV once "
                                            "and do not mix two --shard counts",
                                            repeated.size(), list(repeated)));
  }
  if (!missing.empty()) {
    throw std::invalid_argument(fmt::format("MergeCampaignRows(): {} of {} runs are missing (runs {}). Fix: rerun the shards "
                                            "that hold them (run r belongs to shard r mod n) and merge again",
                                            missing.size(), first.run_total, list(missing)));
  }
  return rows;
}

std::string CampaignTable(const std::vector<CampaignRow>& rows) {
  std::string out = fmt::format("| case | scenario | controller | runs | success | worst peak position [m] | worst peak angle [deg] | "
                                "invalid samples | capped samples | most iterations (active set / gradient) | worst step CPU [us] |\n"
                                "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const auto& [key, g] : Groups(rows)) {
    const auto& [case_name, scenario, controller] = key;
    out += fmt::format("| {} | {} | {} | {} | {}/{} ({:.0f} %) | {} | {} | {} | {} | {} | {} |\n", case_name, scenario, controller, g.runs,
                       g.successes, g.runs, 100.0 * static_cast<double>(g.successes) / static_cast<double>(g.runs),
                       g.finite ? fmt::format("{:.4g}", g.peak_position) : "diverged",
                       g.finite ? fmt::format("{:.4g}", g.peak_angle) : "diverged", g.invalid, g.capped,
                       controller == "pilim" ? std::string("–") : fmt::format("{} / {}", g.newton, g.gradient),
                       controller == "pilim" ? std::string("–") : fmt::format("{:.1f}", g.solve_us));
  }
  return out;
}

void WriteCampaignSummaryCsv(const std::string& path, const std::vector<CampaignRow>& rows) {
  std::string text =
      "case,scenario,controller,runs,successes,success_rate,worst_peak_position_m,worst_peak_angle_deg,invalid_samples,"
      "capped_samples,max_active_set_iterations,max_gradient_iterations,worst_step_cpu_us\n";
  for (const auto& [key, g] : Groups(rows)) {
    const auto& [case_name, scenario, controller] = key;
    text += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{}\n", case_name, scenario, controller, g.runs, g.successes,
                        static_cast<double>(g.successes) / static_cast<double>(g.runs), g.peak_position, g.peak_angle, g.invalid,
                        g.capped, g.newton, g.gradient, g.solve_us);
  }
  WriteTextAtomically(path, text);
}

void WriteCampaignTable(const std::string& path, const std::vector<CampaignRow>& rows) {
  WriteTextAtomically(path, CampaignTable(rows));
}

}  // namespace holdfast::validation
