// Reading a scenario file (docs/scenarios.md): strict TOML, every error names the file, the
// field, the bad value and the fix.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "toml_reader.hpp"

namespace holdfast::validation {
namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;
constexpr const char* kChannels[6] = {"w1", "w2", "w3", "w4", "w5", "w6"};
constexpr const char* kVehicleStates[12] = {"u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi"};
constexpr const char* kArmTask = "reach_alpha5_stow_reach_grasp_stow";

std::string ReadText(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(fmt::format("cannot read {} \"{}\". Fix: check the path", what, path));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

int ChannelIndex(const Reader& r, const std::string& field, const std::string& name) {
  for (int i = 0; i < 6; ++i) {
    if (name == kChannels[i]) return i;
  }
  r.Fail(field, fmt::format("unknown disturbance channel \"{}\"", name), "use w1 … w6 (surge, sway, heave force [N]; roll, pitch, yaw moment [N m])");
}

Vector6 ChannelMask(const Reader& r, const toml::table& table, const std::string& where) {
  const toml::node* node = table.get("channels");
  const std::string field = where + ".channels";
  if (node == nullptr) r.Fail(field, "missing field", "name the channels the piece acts on, e.g. channels = [\"w1\", \"w5\"]");
  Vector6 mask = Vector6::Zero();
  for (const std::string& name : r.Strings(*node, field, "give an array of channel names w1 … w6")) mask(ChannelIndex(r, field, name)) = 1.0;
  return mask;
}

/// A CSV wrench series: a header "time,<channel>,…" (channels w1 … w6, any subset, any order),
/// then one row of numbers per sample, times strictly increasing.
void ReadSeries(const Reader& r, const std::string& field, const std::string& path, DisturbancePiece& piece) {
  std::istringstream in(ReadText(path, "disturbance series"));
  std::string line;
  const auto fail = [&](long line_number, const std::string& problem, const char* fix) {
    r.Fail(field, fmt::format("{} line {}: {}", path, line_number, problem), fix);
  };
  if (!std::getline(in, line)) fail(1, "empty file", "write a header time,w1,… and one row per sample");
  std::vector<int> columns;
  {
    std::istringstream header(line);
    std::string cell;
    bool first = true;
    while (std::getline(header, cell, ',')) {
      while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
      while (!cell.empty() && cell.front() == ' ') cell.erase(cell.begin());
      if (first) {
        if (cell != "time" && cell != "time_s") fail(1, fmt::format("first column \"{}\"", cell), "name the first column time (seconds)");
        first = false;
        continue;
      }
      const int c = ChannelIndex(r, field, cell);
      if (std::find(columns.begin(), columns.end(), c) != columns.end()) fail(1, fmt::format("channel {} twice", cell), "give each channel one column");
      columns.push_back(c);
    }
  }
  if (columns.empty()) fail(1, "no channel columns", "add columns named w1 … w6 after time");
  piece.channels = Vector6::Zero();
  for (int c : columns) piece.channels(c) = 1.0;
  long number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line == "\r") continue;
    std::istringstream row(line);
    std::string cell;
    std::vector<double> cells;
    while (std::getline(row, cell, ',')) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      while (end && (*end == ' ' || *end == '\r')) ++end;
      if (cell.empty() || end == nullptr || *end != '\0' || !std::isfinite(v)) fail(number, fmt::format("\"{}\" is not a number", cell), "write finite numbers");
      cells.push_back(v);
    }
    if (cells.size() != columns.size() + 1) {
      fail(number, fmt::format("{} fields where the header has {}", cells.size(), columns.size() + 1), "give every row a time and one value per channel");
    }
    if (!piece.times.empty() && !(cells[0] > piece.times.back())) fail(number, fmt::format("time {} does not increase", cells[0]), "sort the rows by time, without repeats");
    Vector6 w = Vector6::Zero();
    for (size_t k = 0; k < columns.size(); ++k) w(columns[k]) = cells[k + 1];
    piece.times.push_back(cells[0]);
    piece.values.push_back(w);
  }
  if (piece.times.empty()) fail(number, "no samples", "add at least one row after the header");
}

DisturbancePiece ReadPiece(const Reader& r, const toml::table& table, const std::string& where, const std::filesystem::path& folder) {
  DisturbancePiece p;
  const std::string type = r.String(table, where, "type", "give type = \"constant\" | \"step\" | \"ramp\" | \"sine\" | \"csv\" | \"arm\"");
  const char* level_fix = "give the level in N (forces) or N m (moments)";
  if (type == "constant") {
    r.RejectUnknown(table, where, {"type", "channels", "value"});
    p.kind = DisturbancePiece::Kind::kConstant;
    p.channels = ChannelMask(r, table, where);
    p.value = r.Number(table, where, "value", 0.0, -1e6, 1e6, level_fix);
  } else if (type == "step") {
    r.RejectUnknown(table, where, {"type", "channels", "value", "time"});
    p.kind = DisturbancePiece::Kind::kStep;
    p.channels = ChannelMask(r, table, where);
    p.value = r.Number(table, where, "value", 0.0, -1e6, 1e6, level_fix);
    p.start = r.Number(table, where, "time", 0.0, -1e6, 1e6, "give the switch time in seconds");
  } else if (type == "ramp") {
    r.RejectUnknown(table, where, {"type", "channels", "value", "start", "end"});
    p.kind = DisturbancePiece::Kind::kRamp;
    p.channels = ChannelMask(r, table, where);
    p.value = r.Number(table, where, "value", 0.0, -1e6, 1e6, level_fix);
    p.start = r.Number(table, where, "start", 0.0, -1e6, 1e6, "give the ramp's start in seconds");
    p.end = r.Number(table, where, "end", p.start, -1e6, 1e6, "give the time the level is reached in seconds");
    if (!(p.end > p.start)) r.Fail(where + ".end", fmt::format("{} is not after start = {}", p.end, p.start), "give end > start (a step: type = \"step\")");
  } else if (type == "sine") {
    r.RejectUnknown(table, where, {"type", "channels", "amplitude", "period", "phase_deg", "start"});
    p.kind = DisturbancePiece::Kind::kSine;
    p.channels = ChannelMask(r, table, where);
    p.value = r.Number(table, where, "amplitude", 0.0, -1e6, 1e6, level_fix);
    p.period = r.Number(table, where, "period", 0.0, 1e-3, 1e6, "give the period in seconds (> 0)");
    if (table.get("period") == nullptr) r.Fail(where + ".period", "missing field", "give the period in seconds, e.g. period = 8.0");
    p.phase = r.Number(table, where, "phase_deg", 0.0, -360.0, 360.0, "give the phase in degrees") * kDegree;
    p.start = r.Number(table, where, "start", 0.0, -1e6, 1e6, "give the start time in seconds");
  } else if (type == "csv") {
    r.RejectUnknown(table, where, {"type", "file"});
    p.kind = DisturbancePiece::Kind::kSeries;
    const std::string file = r.String(table, where, "file", "give the CSV file (relative to the scenario file)");
    const std::filesystem::path path = std::filesystem::path(file).is_absolute() ? std::filesystem::path(file) : folder / file;
    ReadSeries(r, where + ".file", path.string(), p);
  } else if (type == "arm") {
    r.RejectUnknown(table, where, {"type", "task", "start"});
    p.kind = DisturbancePiece::Kind::kArm;
    const std::string task = r.String(table, where, "task", "give task = \"reach_alpha5_stow_reach_grasp_stow\"");
    if (task != kArmTask) r.Fail(where + ".task", fmt::format("unknown task \"{}\"", task), fmt::format("use \"{}\" (docs/vehicles.md §6)", kArmTask));
    p.start = r.Number(table, where, "start", 5.0, 0.0, 1e6, "give the task's start time in seconds");
    p.channels = Vector6::Ones();
    p.arm = std::make_shared<const models::ArmTask>(models::MakeReachAlpha5(), models::AlphaStowReachGraspStow(p.start));
  } else {
    r.Fail(where + ".type", fmt::format("unknown piece type \"{}\"", type), "use constant, step, ramp, sine, csv or arm");
  }
  return p;
}

/// A whole number of plant milliseconds, for sensor periods and latencies.
bool WholeMilliseconds(double t) { return std::abs(t * 1000.0 - std::round(t * 1000.0)) <= 1e-6; }

/// `sensors = "default"` or a table of sensors (imu, depth, dvl, fix), each a table of the keys
/// that differ from its defaults (DefaultSensor()).
std::vector<SensorSpec> ReadSensors(const Reader& r, const toml::node& node, const std::string& field) {
  const char* form = "write sensors = \"default\", or a table such as sensors = { imu = {}, dvl = { dropout = 0.2 }, fix = { sigma_m = 0.1 } }";
  if (const auto* word = node.as_string()) {
    if (word->get() != "default") r.Fail(field, fmt::format("unknown sensor set \"{}\"", word->get()), form);
    return DefaultSensors();
  }
  const toml::table* table = node.as_table();
  if (table == nullptr) r.Fail(field, "expected \"default\" or a table", form);
  r.RejectUnknown(*table, field, {"imu", "depth", "dvl", "fix"});
  std::vector<SensorSpec> sensors;
  for (const char* name : {"imu", "depth", "dvl", "fix"}) {
    const toml::node* entry = table->get(name);
    if (entry == nullptr) continue;
    const std::string where = fmt::format("{}.{}", field, name);
    const toml::table* keys = entry->as_table();
    if (keys == nullptr) r.Fail(where, "expected a table (empty for the defaults)", form);
    SensorSpec sensor = DefaultSensor(name);
    const std::string n = name;
    if (n == "imu") {
      r.RejectUnknown(*keys, where, {"angle_deg", "rate_radps", "rate_hz", "latency_s", "dropout"});
      const double angle = r.Number(*keys, where, "angle_deg", sensor.sigma[0] / kDegree, 1e-6, 90.0, "give the attitude σ in degrees, > 0");
      const double rate = r.Number(*keys, where, "rate_radps", sensor.sigma[3], 1e-9, 10.0, "give the angular rate σ in rad/s, > 0");
      sensor.sigma = {angle * kDegree, angle * kDegree, angle * kDegree, rate, rate, rate};
    } else {
      const char* key = n == "dvl" ? "sigma_mps" : "sigma_m";
      r.RejectUnknown(*keys, where, {key, "rate_hz", "latency_s", "dropout"});
      const double sigma = r.Number(*keys, where, key, sensor.sigma[0], 1e-9, 100.0,
                                    n == "dvl" ? "give the velocity σ in m/s, > 0" : "give the position σ in m, > 0");
      std::fill(sensor.sigma.begin(), sensor.sigma.end(), sigma);
    }
    sensor.rate_hz = r.Number(*keys, where, "rate_hz", sensor.rate_hz, 0.01, 1000.0, "give the reading rate in Hz, at most 1000 (the plant step)");
    sensor.latency_s = r.Number(*keys, where, "latency_s", sensor.latency_s, 0.0, 10.0, "give the latency in seconds, 0 to 10");
    sensor.dropout = r.Number(*keys, where, "dropout", sensor.dropout, 0.0, 0.99, "give the probability a reading is lost, 0 to 0.99");
    if (!WholeMilliseconds(1.0 / sensor.rate_hz)) {
      r.Fail(where + ".rate_hz", fmt::format("the period 1/{} s is not a whole number of 1 ms plant steps", sensor.rate_hz),
             "use a rate whose period is whole milliseconds, e.g. 50, 10, 5 or 1 Hz");
    }
    if (!WholeMilliseconds(sensor.latency_s)) {
      r.Fail(where + ".latency_s", fmt::format("{} s is not a multiple of the 1 ms plant step", sensor.latency_s), "round it to whole milliseconds");
    }
    sensors.push_back(sensor);
  }
  if (sensors.empty()) r.Fail(field, "no sensor listed", form);
  return sensors;
}

}  // namespace

FaultSpec ReadFaultKeys(const Reader& r, const toml::table& table, const std::string& where,
                        std::initializer_list<std::string_view> extra) {
  std::vector<std::string_view> allowed{"parameter_spread", "noise",   "noise_period",      "failed_thruster",
                                        "failure_known",    "sensors", "measurement_delay", "computation_delay"};
  allowed.insert(allowed.end(), extra.begin(), extra.end());
  for (const auto& [key, node] : table) {
    if (std::find(allowed.begin(), allowed.end(), key.str()) != allowed.end()) continue;
    r.Fail(fmt::format("{}.{}", where, key.str()), fmt::format("unknown key (line {})", node.source().begin.line),
           fmt::format("remove it or use one of: {}", fmt::join(allowed, ", ")));
  }
  FaultSpec k;
  k.parameter_spread = r.Number(table, where, "parameter_spread", 0.0, 0.0, 0.9,
                                "give the relative spread s of the parameter factors, 0 ≤ s ≤ 0.9 (0.2 for ±20 %)");
  if (const toml::node* node = table.get("noise")) {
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
  k.noise_period = r.Number(table, where, "noise_period", 0.2, 1e-3, 10.0, "give the period of the noisy measurement in seconds (a multiple of 1 ms)");
  if (table.get("failed_thruster") != nullptr) {
    const std::string name = r.String(table, where, "failed_thruster", "use \"random\" or a thruster (input) name of the vehicle, e.g. F1");
    k.fail_thruster = true;
    if (name != "random") {
      if (name.empty()) r.Fail(where + ".failed_thruster", "empty name", "use \"random\" or a thruster (input) name of the vehicle, e.g. F1");
      k.failed_thruster_name = name;
    }
  }
  k.failure_known = r.Bool(table, where, "failure_known", false, "write failure_known = true");
  if (table.get("failure_known") != nullptr) {
    if (k.failure_known && !k.fail_thruster) {
      r.Fail(where + ".failure_known", "no failed thruster to know of", "add failed_thruster = \"random\" (or a name), or drop failure_known");
    }
  }
  k.computation_delay = r.Bool(table, where, "computation_delay", false,
                               "write computation_delay = true to apply every generated controller's thrust one sample late");
  if (const toml::node* node = table.get("sensors")) {
    k.sensors = ReadSensors(r, *node, where + ".sensors");
    if (table.get("noise") != nullptr || table.get("noise_period") != nullptr) {
      r.Fail(where + ".noise", "the measured-state noise does not apply with sensors (each sensor has its own σ)",
             "drop noise and noise_period, or drop sensors");
    }
  }
  k.measurement_delay = r.Number(table, where, "measurement_delay", 0.0, 0.0, 10.0,
                                 "give the measurement's age in seconds (0.2 = one MPC sample; a multiple of 1 ms)");
  for (const double t : {k.noise_period, k.measurement_delay}) {
    if (std::abs(t * 1000.0 - std::round(t * 1000.0)) > 1e-6) {
      r.Fail(where, fmt::format("{} s is not a multiple of the 1 ms plant step", t), "round noise_period and measurement_delay to whole milliseconds");
    }
  }
  return k;
}

Scenario ParseScenarioText(const std::string& text, const std::string& path) {
  const Reader r(path);
  const toml::table root = r.Parse(text);
  r.RejectUnknown(root, "", {"name", "description", "duration", "plant_step", "pre_roll", "estimator_warmup", "initial_thrust", "rate_limit", "certainty", "controllers",
                             "labels", "initial", "disturbance", "plant", "pilim", "faults", "settle"});
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  Scenario s;
  s.path = path;
  s.name = r.String(root, "", "name", "add name = \"…\" (lower-case letters, digits, _): it names the runs");
  if (!IsIdentifier(s.name)) r.Fail("name", fmt::format("\"{}\" is not a plain name", s.name), "use lower-case letters, digits and _");
  s.description = r.OptionalString(root, "", "description", "", "give a one-line description");
  s.duration = r.Number(root, "", "duration", 40.0, 0.01, 1e5, "give the recorded time in seconds");
  s.plant_step = r.Number(root, "", "plant_step", 1e-3, 1e-5, 0.01, "give the RK4 step of the plant in seconds (1e-3 is the thesis's)");
  const double steps = s.duration / s.plant_step;
  if (std::abs(steps - std::round(steps)) > 1e-6 * steps) {
    r.Fail("duration", fmt::format("{} s is not a whole number of plant steps of {} s", s.duration, s.plant_step), "round the duration");
  }
  s.pre_roll = r.SampleMultiple(root, "", "pre_roll", 1e4, "give the unrecorded run-in in seconds (a multiple of 0.2 s)", "20.0");
  s.estimator_warmup = r.SampleMultiple(root, "", "estimator_warmup", 600.0,
                                        "give the estimator's run-in before the controller engages in seconds (a multiple of 0.2 s)",
                                        "5.0");
  const std::string initial_thrust = r.OptionalString(root, "", "initial_thrust", "trim", "use \"trim\" or \"balance\"");
  if (initial_thrust != "trim" && initial_thrust != "balance") {
    r.Fail("initial_thrust", fmt::format("unknown value \"{}\"", initial_thrust),
           "use \"trim\" (the controller's trim thrust) or \"balance\" (the thrust that balances w(0) at rest)");
  }
  s.balance_initial_thrust = initial_thrust == "balance";
  s.rate_limit = r.Number(root, "", "rate_limit", 0.0, 0.0, 1e6, "give the thruster rate limit in N per 0.2 s (0: none)");
  if (const toml::node* node = root.get("certainty")) {
    s.certainties = r.Numbers(*node, "certainty", 0.0, 1.0, "give the preview certainty c as a fraction in [0, 1], or an array of them");
  }
  if (const toml::node* node = root.get("controllers")) {
    for (const std::string& name : r.Strings(*node, "controllers", "list open_loop, pilim and generated controller names")) {
      if (!IsIdentifier(name)) r.Fail("controllers", fmt::format("\"{}\" is not a controller name", name), "use open_loop, pilim or a generated controller's name");
      s.controllers.push_back({name, name});
    }
  }
  if (const toml::node* node = root.get("labels")) {
    const toml::table* labels = node->as_table();
    if (labels == nullptr) r.Fail("labels", "expected an inline table", "write labels = { koch2017 = \"mpc\" }");
    for (const auto& [key, value] : *labels) {
      auto it = std::find_if(s.controllers.begin(), s.controllers.end(), [&](const ScenarioController& c) { return c.name == key.str(); });
      if (it == s.controllers.end()) r.Fail(fmt::format("labels.{}", key.str()), "not in controllers", "label only the controllers listed in controllers");
      if (!value.is_string() || !IsIdentifier(std::string(*value.value<std::string_view>()))) {
        r.Fail(fmt::format("labels.{}", key.str()), "expected a plain name", "use lower-case letters, digits and _");
      }
      it->label = std::string(*value.value<std::string_view>());
    }
  }
  if (const toml::node* node = root.get("initial")) {
    const toml::table* initial = node->as_table();
    if (initial == nullptr) r.Fail("[initial]", "expected a table", "write the initial state as [initial] with keys u … psi");
    r.RejectUnknown(*initial, "[initial]", {"u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi"});
    for (int i = 0; i < 12; ++i) {
      s.initial_state(i) = r.Number(*initial, "[initial]", kVehicleStates[i], 0.0, -1e3, 1e3,
                                    "give the state in model units (m/s, rad/s, m, rad)");
    }
  }
  if (const toml::node* node = root.get("disturbance")) {
    const toml::array* pieces = node->as_array();
    if (pieces == nullptr) r.Fail("[[disturbance]]", "expected an array of tables", "write each piece as a [[disturbance]] section");
    for (size_t i = 0; i < pieces->size(); ++i) {
      const std::string where = fmt::format("[[disturbance]] #{}", i + 1);
      const toml::table* table = pieces->get(i)->as_table();
      if (table == nullptr) r.Fail(where, "expected a table", "write each piece as a [[disturbance]] section");
      s.disturbance.push_back(ReadPiece(r, *table, where, folder));
    }
  }
  if (const toml::node* node = root.get("plant")) {
    const toml::table* plant = node->as_table();
    if (plant == nullptr) r.Fail("[plant]", "expected a table", "write [plant] with vehicle, thruster_lag, scale");
    r.RejectUnknown(*plant, "[plant]", {"vehicle", "thruster_lag", "scale"});
    if (plant->get("vehicle")) {
      const std::string file = r.String(*plant, "[plant]", "vehicle", "give a vehicle file (relative to the scenario file)");
      s.plant_vehicle = std::filesystem::path(file).is_absolute() ? file : (folder / file).string();
    }
    s.thruster_lag = r.Number(*plant, "[plant]", "thruster_lag", 0.0, 0.0, 10.0, "give the thruster time constant in seconds (0: none)");
    if (const toml::node* scale_node = plant->get("scale")) {
      const toml::table* scale = scale_node->as_table();
      if (scale == nullptr) r.Fail("[plant].scale", "expected an inline table", "write scale = { mass = 1.1, damping = 0.8 }");
      r.RejectUnknown(*scale, "[plant].scale", {"mass", "added_mass", "damping", "buoyancy"});
      const char* fix = "give a factor in [0.1, 10] on the controller model's value";
      s.plant_scaling.mass = r.Number(*scale, "[plant].scale", "mass", 1.0, 0.1, 10.0, fix);
      s.plant_scaling.added_mass = r.Number(*scale, "[plant].scale", "added_mass", 1.0, 0.1, 10.0, fix);
      s.plant_scaling.damping = r.Number(*scale, "[plant].scale", "damping", 1.0, 0.1, 10.0, fix);
      s.plant_scaling.buoyancy = r.Number(*scale, "[plant].scale", "buoyancy", 1.0, 0.1, 10.0, fix);
    }
  }
  if (const toml::node* node = root.get("pilim")) {
    const toml::table* pilim = node->as_table();
    if (pilim == nullptr) r.Fail("[pilim]", "expected a table", "write [pilim] with all of its gains");
    r.RejectUnknown(*pilim, "[pilim]", {"pose_p", "velocity_p", "velocity_i", "speed_limit", "thrust_limit"});
    const std::vector<const char*> gains{"pose_p", "velocity_p", "velocity_i", "speed_limit", "thrust_limit"};
    const long given = std::count_if(gains.begin(), gains.end(), [&](const char* k) { return pilim->get(k) != nullptr; });
    if (given > 0 && given < 5) {
      r.Fail("[pilim]", "some gains given, not all", "give pose_p, velocity_p, velocity_i, speed_limit (6 each: surge … yaw) and thrust_limit, or none (derived)");
    }
    if (given == 5) {
      PilimGains g;
      const auto six = [&](const char* key, Vector6& out) {
        const std::vector<double> v = r.Numbers(*pilim->get(key), fmt::format("[pilim].{}", key), 0.0, 1e9, "give 6 non-negative numbers, surge … yaw");
        if (v.size() != 6) r.Fail(fmt::format("[pilim].{}", key), fmt::format("{} values", v.size()), "give 6 numbers, surge … yaw");
        for (int i = 0; i < 6; ++i) out(i) = v[static_cast<size_t>(i)];
      };
      six("pose_p", g.pose_p);
      six("velocity_p", g.velocity_p);
      six("velocity_i", g.velocity_i);
      six("speed_limit", g.speed_limit);
      g.thrust_limit = r.Number(*pilim, "[pilim]", "thrust_limit", 0.0, 1e-6, 1e9, "give the thrust saturation per thruster in N");
      s.pilim = g;
    }
  }
  if (const toml::node* node = root.get("faults")) {
    const toml::table* faults = node->as_table();
    if (faults == nullptr) r.Fail("[faults]", "expected a table", "write [faults] with the campaign's case keys");
    s.faults = ReadFaultKeys(r, *faults, "[faults]", {"seed"});
    s.faults.seed = r.Seed(*faults, "[faults]", "seed", 1);
  }
  if (const toml::node* node = root.get("settle")) {
    const toml::table* settle = node->as_table();
    if (settle == nullptr) r.Fail("[settle]", "expected a table", "write [settle] with position_m and angle_deg");
    r.RejectUnknown(*settle, "[settle]", {"position_m", "angle_deg"});
    s.settle_position = r.Number(*settle, "[settle]", "position_m", s.settle_position, 1e-9, 1e3, "give the band on |x|, |y|, |z| in metres");
    s.settle_angle_deg = r.Number(*settle, "[settle]", "angle_deg", s.settle_angle_deg, 1e-9, 180.0, "give the band on |phi|, |theta|, |psi| in degrees");
  }
  return s;
}

Scenario ParseScenarioFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::invalid_argument(fmt::format("ParseScenarioFile(): cannot read scenario file \"{}\". Fix: check the path (or "
                                            "give the name of a file in scenarios/)",
                                            path));
  }
  std::ostringstream text;
  text << in.rdbuf();
  return ParseScenarioText(text.str(), path);
}

}  // namespace holdfast::validation
