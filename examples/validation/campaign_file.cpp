// Reading a campaign file (docs/reliability.md §3): strict TOML, every error names the file, the
// field, the bad value and the fix.
#include <filesystem>
#include <fstream>
#include <sstream>

#include "campaign.hpp"
#include "registry.hpp"
#include "holdfast/gen/sha256.hpp"
#include "toml_reader.hpp"

namespace holdfast::validation {

Campaign ParseCampaignText(const std::string& text, const std::string& path, const std::string& scenarios_dir) {
  const Reader r(path);
  const toml::table root = r.Parse(text);
  r.RejectUnknown(root, "", {"campaign", "success", "case"});
  Campaign c;
  c.path = path;
  c.digest = gen::Sha256Hex(text).substr(0, 16);
  const toml::table* top = root["campaign"].as_table();
  if (top == nullptr) r.Fail("[campaign]", "missing table", "add a [campaign] table with name, runs, scenarios and controllers");
  r.RejectUnknown(*top, "[campaign]", {"name", "seed", "runs", "duration", "certainty", "estimator_warmup", "scenarios", "controllers"});
  c.name = r.String(*top, "[campaign]", "name", "add name = \"…\" (lower-case letters, digits, _)");
  if (!IsIdentifier(c.name)) r.Fail("[campaign].name", fmt::format("\"{}\" is not a plain name", c.name), "use lower-case letters, digits and _");
  c.seed = r.Seed(*top, "[campaign]", "seed", 1);
  c.runs = static_cast<int>(r.Integer(*top, "[campaign]", "runs", 1, 1, 100000, "use between 1 and 100000 seeded runs per case"));
  c.duration = r.Number(*top, "[campaign]", "duration", 40.0, 10.5, 3600.0,
                        "give the simulated time in seconds, longer than the disturbance ramp (10 s)");
  c.certainty = r.Number(*top, "[campaign]", "certainty", 1.0, 0.0, 1.0, "give the MPC preview certainty c as a fraction in [0, 1]");
  const double estimator_warmup = r.SampleMultiple(
      *top, "[campaign]", "estimator_warmup", 600.0,
      "give the estimator's run-in before the controllers engage in seconds (a multiple of 0.2 s)", "5.0");
  const char* scenarios_fix = "give scenario names (files in scenarios/, e.g. \"pitch\") or scenario files";
  if (top->get("scenarios") == nullptr) r.Fail("[campaign].scenarios", "missing field", scenarios_fix);
  c.scenarios = r.Strings(*top->get("scenarios"), "[campaign].scenarios", scenarios_fix);
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  for (const std::string& name : c.scenarios) {
    std::string file = ResolveScenarioPath(name, scenarios_dir);
    if (file == name && !std::filesystem::path(name).is_absolute()) file = (folder / name).string();  // relative to the campaign
    try {
      c.scenario_data.push_back(ParseScenarioFile(file));
    } catch (const std::invalid_argument& e) {
      r.Fail("[campaign].scenarios", fmt::format("scenario \"{}\": {}", name, e.what()), scenarios_fix);
    }
    c.scenario_data.back().duration = c.duration;  // the campaign's duration for every scenario
    if (top->get("estimator_warmup") != nullptr) c.scenario_data.back().estimator_warmup = estimator_warmup;
  }
  const char* controllers_fix =
      "give the labels or names of controllers every scenario lists (e.g. mpc, mpc_offset_free, pilim), or of controllers "
      "registered with the tool (holdfast-validate --list)";
  if (top->get("controllers") == nullptr) r.Fail("[campaign].controllers", "missing field", controllers_fix);
  c.controllers = r.Strings(*top->get("controllers"), "[campaign].controllers", controllers_fix);
  for (const std::string& name : c.controllers) {
    for (size_t i = 0; i < c.scenario_data.size(); ++i) {
      const auto& list = c.scenario_data[i].controllers;
      const bool registered = std::any_of(RegisteredControllers().begin(), RegisteredControllers().end(),
                                          [&](const RegisteredController& k) { return k.name == name; });
      if (!registered && name != "pilim" && name != "open_loop" &&
          std::none_of(list.begin(), list.end(), [&](const ScenarioController& k) { return k.name == name || k.label == name; })) {
        r.Fail("[campaign].controllers", fmt::format("scenario \"{}\" has no controller \"{}\"", c.scenarios[i], name), controllers_fix);
      }
    }
  }

  if (const toml::node* node = root.get("success")) {
    const toml::table* success = node->as_table();
    if (success == nullptr) r.Fail("[success]", "expected a table", "write it as a [success] section");
    r.RejectUnknown(*success, "[success]", {"max_position_m", "max_angle_deg"});
    c.success.max_position_m = r.Number(*success, "[success]", "max_position_m", c.success.max_position_m, 1e-6, 1e3,
                                        "give the largest acceptable peak |x|, |y|, |z| in metres (> 0)");
    c.success.max_angle_deg = r.Number(*success, "[success]", "max_angle_deg", c.success.max_angle_deg, 1e-6, 180.0,
                                       "give the largest acceptable peak |phi|, |theta|, |psi| in degrees (> 0)");
  }

  const toml::array* cases = root["case"].as_array();
  if (cases == nullptr || cases->empty()) r.Fail("[[case]]", "no cases", "add at least one [[case]] with a name (e.g. name = \"nominal\")");
  for (size_t i = 0; i < cases->size(); ++i) {
    const std::string where = fmt::format("[[case]] #{}", i + 1);
    const toml::table* table = cases->get(i)->as_table();
    if (table == nullptr) r.Fail(where, "expected a table", "write each case as a [[case]] section");
    CampaignCase k = ReadFaultKeys(r, *table, where, {"name"});
    k.name = r.String(*table, where, "name", "add name = \"…\" (lower-case letters, digits, _)");
    if (!IsIdentifier(k.name)) r.Fail(where + ".name", fmt::format("\"{}\" is not a plain name", k.name), "use lower-case letters, digits and _");
    for (const CampaignCase& other : c.cases) {
      if (other.name == k.name) r.Fail(where + ".name", fmt::format("\"{}\" names two cases", k.name), "give every case its own name");
    }
    c.cases.push_back(k);
  }
  return c;
}

Campaign ParseCampaignFile(const std::string& path, const std::string& scenarios_dir) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(fmt::format("ParseCampaignFile(): cannot read campaign file \"{}\". Fix: check the path", path));
  std::ostringstream text;
  text << in.rdbuf();
  return ParseCampaignText(text.str(), path, scenarios_dir);
}

Shard ParseShard(const std::string& text) {
  Shard s;
  char slash = 0;
  std::istringstream in(text);
  if (!(in >> s.index >> slash >> s.count) || slash != '/' || !in.eof() || s.count < 1 || s.index < 0 || s.index >= s.count) {
    throw std::invalid_argument(fmt::format("--shard: \"{}\" is not i/n with 0 <= i < n. Fix: e.g. --shard 0/4 … --shard 3/4 "
                                            "(with a Slurm array: --shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT)",
                                            text));
  }
  return s;
}

}  // namespace holdfast::validation
