// Reading a campaign file (docs/reliability.md §3): strict TOML, every error names the file, the
// field, the bad value and the fix.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <toml++/toml.h>

#include "campaign.hpp"
#include "holdfast/gen/sha256.hpp"

namespace holdfast::validation {
namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;

class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void Fail(const std::string& field, const std::string& problem, const std::string& fix) const {
    throw std::invalid_argument(fmt::format("{}: {}: {}. Fix: {}", path_, field, problem, fix));
  }

  void RejectUnknown(const toml::table& table, const std::string& where, std::initializer_list<std::string_view> allowed) const {
    for (const auto& [key, node] : table) {
      if (std::find(allowed.begin(), allowed.end(), key.str()) != allowed.end()) continue;
      Fail(where.empty() ? fmt::format("[{}]", key.str()) : fmt::format("{}.{}", where, key.str()),
           fmt::format("unknown {} (line {})", where.empty() ? "table" : "key", node.source().begin.line),
           fmt::format("remove it or use one of: {}", fmt::join(allowed, ", ")));
    }
  }

  double Number(const toml::table& table, const std::string& where, const char* key, double fallback, double lo, double hi,
                const char* fix) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) return fallback;
    const std::string field = fmt::format("{}.{}", where, key);
    if (!node->is_number()) Fail(field, "expected a number", fix);
    const double value = *node->value<double>();
    if (!std::isfinite(value) || value < lo || value > hi) Fail(field, fmt::format("{} is outside [{}, {}]", value, lo, hi), fix);
    return value;
  }

  long Integer(const toml::table& table, const std::string& where, const char* key, long fallback, long lo, long hi,
               const char* fix) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) return fallback;
    const std::string field = fmt::format("{}.{}", where, key);
    if (!node->is_integer()) Fail(field, "expected an integer", fix);
    const long value = static_cast<long>(*node->value<int64_t>());
    if (value < lo || value > hi) Fail(field, fmt::format("{} is outside [{}, {}]", value, lo, hi), fix);
    return value;
  }

  std::string String(const toml::table& table, const std::string& where, const char* key, const char* fix) const {
    const toml::node* node = table.get(key);
    const std::string field = fmt::format("{}.{}", where, key);
    if (node == nullptr) Fail(field, "missing field", fix);
    if (!node->is_string()) Fail(field, "expected a string", fix);
    return std::string(*node->value<std::string_view>());
  }

  std::vector<std::string> Names(const toml::table& table, const std::string& where, const char* key,
                                 std::initializer_list<std::string_view> allowed) const {
    const toml::node* node = table.get(key);
    const std::string field = fmt::format("{}.{}", where, key);
    const std::string fix = fmt::format("give a non-empty array of distinct names from: {}", fmt::join(allowed, ", "));
    if (node == nullptr) Fail(field, "missing field", fix);
    const toml::array* array = node->as_array();
    if (array == nullptr || array->empty()) Fail(field, "expected a non-empty array of strings", fix);
    std::vector<std::string> names;
    for (const toml::node& item : *array) {
      if (!item.is_string()) Fail(field, "expected an array of strings", fix);
      std::string name(*item.value<std::string_view>());
      if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) Fail(field, fmt::format("unknown name \"{}\"", name), fix);
      if (std::find(names.begin(), names.end(), name) != names.end()) Fail(field, fmt::format("\"{}\" is listed twice", name), fix);
      names.push_back(std::move(name));
    }
    return names;
  }

 private:
  std::string path_;
};

bool IsIdentifier(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_'; });
}

}  // namespace

Campaign ParseCampaignText(const std::string& text, const std::string& path) {
  const Reader r(path);
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    r.Fail(fmt::format("line {}", e.source().begin.line), fmt::format("TOML syntax error: {}", e.description()),
           "correct the syntax (https://toml.io)");
  }
  r.RejectUnknown(root, "", {"campaign", "success", "case"});
  Campaign c;
  c.path = path;
  c.digest = gen::Sha256Hex(text).substr(0, 16);
  const toml::table* top = root["campaign"].as_table();
  if (top == nullptr) r.Fail("[campaign]", "missing table", "add a [campaign] table with name, runs, scenarios and controllers");
  r.RejectUnknown(*top, "[campaign]", {"name", "seed", "runs", "duration", "certainty", "scenarios", "controllers"});
  c.name = r.String(*top, "[campaign]", "name", "add name = \"…\" (lower-case letters, digits, _)");
  if (!IsIdentifier(c.name)) r.Fail("[campaign].name", fmt::format("\"{}\" is not a plain name", c.name), "use lower-case letters, digits and _");
  c.seed = static_cast<std::uint64_t>(r.Integer(*top, "[campaign]", "seed", 1, 0, std::numeric_limits<int64_t>::max(), "use a non-negative integer"));
  c.runs = static_cast<int>(r.Integer(*top, "[campaign]", "runs", 1, 1, 100000, "use between 1 and 100000 seeded runs per case"));
  c.duration = r.Number(*top, "[campaign]", "duration", 40.0, 10.5, 3600.0,
                        "give the simulated time in seconds, longer than the disturbance ramp (10 s)");
  c.certainty = r.Number(*top, "[campaign]", "certainty", 1.0, 0.0, 1.0, "give the MPC preview certainty c as a fraction in [0, 1]");
  c.scenarios = r.Names(*top, "[campaign]", "scenarios", {"pitch", "surge"});
  c.controllers = r.Names(*top, "[campaign]", "controllers", {"mpc", "mpc_offset_free", "pilim"});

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
    r.RejectUnknown(*table, where, {"name", "parameter_spread", "noise", "noise_period", "failed_thruster", "measurement_delay"});
    CampaignCase k;
    k.name = r.String(*table, where, "name", "add name = \"…\" (lower-case letters, digits, _)");
    if (!IsIdentifier(k.name)) r.Fail(where + ".name", fmt::format("\"{}\" is not a plain name", k.name), "use lower-case letters, digits and _");
    for (const CampaignCase& other : c.cases) {
      if (other.name == k.name) r.Fail(where + ".name", fmt::format("\"{}\" names two cases", k.name), "give every case its own name");
    }
    k.parameter_spread = r.Number(*table, where, "parameter_spread", 0.0, 0.0, 0.9,
                                  "give the relative spread s of the parameter factors, 0 ≤ s ≤ 0.9 (0.2 for ±20 %)");
    if (const toml::node* node = table->get("noise")) {
      const toml::table* noise = node->as_table();
      const std::string field = where + ".noise";
      if (noise == nullptr) r.Fail(field, "expected an inline table", "write noise = { position_m = 0.02, depth_m = 0.02, angle_deg = 0.5, velocity_mps = 0.02, rate_radps = 0.002 }");
      r.RejectUnknown(*noise, field, {"position_m", "depth_m", "angle_deg", "velocity_mps", "rate_radps"});
      const char* fix = "give a standard deviation ≥ 0 in the unit the key names";
      const double position = r.Number(*noise, field, "position_m", 0.0, 0.0, 100.0, fix);
      const double depth = r.Number(*noise, field, "depth_m", 0.0, 0.0, 100.0, fix);
      const double angle = r.Number(*noise, field, "angle_deg", 0.0, 0.0, 90.0, fix) * kDegree;
      const double velocity = r.Number(*noise, field, "velocity_mps", 0.0, 0.0, 10.0, fix);
      const double rate = r.Number(*noise, field, "rate_radps", 0.0, 0.0, 10.0, fix);
      k.noise_sigma << velocity, velocity, velocity, rate, rate, rate, position, position, depth, angle, angle, angle;
    }
    k.noise_period = r.Number(*table, where, "noise_period", 0.2, 1e-3, 10.0, "give the period of the noisy measurement in seconds (a multiple of 1 ms)");
    if (table->get("failed_thruster") != nullptr) {
      const std::string name = r.String(*table, where, "failed_thruster", "use \"random\" or a thruster name F1 … F6");
      k.fail_thruster = true;
      if (name != "random") {
        if (name.size() != 2 || name[0] != 'F' || name[1] < '1' || name[1] > '6') {
          r.Fail(where + ".failed_thruster", fmt::format("unknown thruster \"{}\"", name), "use \"random\" or a thruster name F1 … F6");
        }
        k.failed_thruster = name[1] - '1';
      }
    }
    k.measurement_delay = r.Number(*table, where, "measurement_delay", 0.0, 0.0, 10.0,
                                   "give the measurement's age in seconds (0.2 = one MPC sample; a multiple of 1 ms)");
    for (const double t : {k.noise_period, k.measurement_delay}) {
      if (std::abs(t * 1000.0 - std::round(t * 1000.0)) > 1e-6) {
        r.Fail(where, fmt::format("{} s is not a multiple of the 1 ms plant step", t), "round noise_period and measurement_delay to whole milliseconds");
      }
    }
    c.cases.push_back(k);
  }
  return c;
}

Campaign ParseCampaignFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(fmt::format("ParseCampaignFile(): cannot read campaign file \"{}\". Fix: check the path", path));
  std::ostringstream text;
  text << in.rdbuf();
  return ParseCampaignText(text.str(), path);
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
